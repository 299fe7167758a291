"""Wall cost of one ``PositionController.update`` in a closed loop with jittered sample times.

The real-time controller node runs one update per received plant sample at about 1 kHz, time
stamped on receipt, so consecutive intervals all differ. This runs the offline closed loop
(plant offline, the ``clutch_engagement`` profile repeated for ``n`` samples at dt = 1 ms,
receipt latency U[0, jitter], 2 ms loop delay) and times every update call, after a short
warm-up run (the first calls load compiled model code, as the node does at start-up). Two
discretisations of the controller's LTI parts in the same run:

- ``expm``: the baseline before issue 8, ``scipy.linalg.expm`` of the augmented matrix for
  each new dt, cached per dt rounded to 1 us (256 entries; jitter defeats the cache);
- ``closed form``: the nilpotent closed form (``epc_ros.control.lti``), constant cost.

``--against REV`` also times the controller of a git revision (its ``epc_ros`` extracted to a
temporary directory, run in a subprocess), interleaved with this tree's, twice each: a before /
after comparison on the same machine load.

Run: ``python test/benchmarks/bench_controller.py [--model M1] [--n 5000] [--jitter 5e-4] [--against REV]``.
Other benchmarks: ``from bench_controller import update_cost``.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.linalg import expm

from epc_ros.control import PositionController, clutch_engagement, run_closed_loop
from epc_ros.models import make_model

DT = 1e-3
DELAY = 2e-3


class ExpmLti:
    """The discretisation the controller had before issue 8 (same ``step`` interface)."""

    def __init__(self, A: np.ndarray, B: np.ndarray, cache_size: int = 256) -> None:
        self.A, self.B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
        self._cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._cache_size = cache_size

    def step(self, q, w, dt: float) -> list[float]:
        key = int(round(dt * 1e6))
        hit = self._cache.get(key)
        if hit is None:
            n, m = self.B.shape
            M = np.zeros((n + m, n + m))
            M[:n, :n], M[:n, n:] = self.A, self.B
            E = expm(M * (key * 1e-6))
            hit = (E[:n, :n], E[:n, n:])
            if len(self._cache) >= self._cache_size:
                self._cache.clear()
            self._cache[key] = hit
        return (hit[0] @ np.asarray(q, dtype=float) + hit[1] @ np.asarray(w, dtype=float)).tolist()


def use_expm(controller: PositionController) -> PositionController:
    """Replace every closed-form LTI part of ``controller`` by :class:`ExpmLti` (the baseline)."""
    for part in controller.lti_parts():
        part._lti = ExpmLti(part._lti.A, part._lti.B)
    return controller


def update_cost(model: str = "M1", n: int = 5000, jitter: float = 5e-4, *, baseline: bool = False,
                seed: int = 0) -> dict:
    """p50, p99 and max wall time [us] of ``PositionController.update`` over ``n`` closed-loop samples.

    ``jitter`` [s] (< 1 ms): receipt latency U[0, jitter] of each sample; ``baseline=True`` times
    the expm discretisation instead of the closed form. Returns ``{"p50_us", "p99_us", "max_us"}``.
    """
    prof = clutch_engagement()
    # warm-up: first calls load compiled model code and fill caches (the node does this at start-up)
    run_closed_loop(make_model(model), PositionController(), prof, 0.05, DT, delay=DELAY, jitter=jitter, seed=seed)
    controller = PositionController()
    if baseline:
        use_expm(controller)
    inner = controller.update
    costs: list[int] = []

    def timed(t, p_ch, x_pst, x_ref):
        t0 = time.perf_counter_ns()
        out = inner(t, p_ch, x_pst, x_ref)
        costs.append(time.perf_counter_ns() - t0)
        return out

    controller.update = timed
    run_closed_loop(make_model(model), controller, lambda t: prof(t % prof.t_end), (n - 1) * DT, DT,
                    delay=DELAY, jitter=jitter, seed=seed)
    us = np.asarray(costs) * 1e-3
    return {"p50_us": float(np.percentile(us, 50)), "p99_us": float(np.percentile(us, 99)),
            "max_us": float(us.max())}


REPO = Path(__file__).resolve().parents[2]


def _extract(rev: str, into: Path) -> Path:
    """``epc_ros`` of git revision ``rev`` below ``into``; returns ``into``."""
    archive = subprocess.run(["git", "-C", str(REPO), "archive", rev, "epc_ros"], capture_output=True, check=False)
    if archive.returncode:
        raise SystemExit(f"bench_controller: --against {rev}: {archive.stderr.decode().strip()}")
    with tarfile.open(fileobj=io.BytesIO(archive.stdout)) as tar:
        tar.extractall(into, filter="data")
    return into


def _cost_in(tree: Path | None, args: argparse.Namespace) -> dict:
    """:func:`update_cost` of the closed form in a subprocess on the ``epc_ros`` below ``tree`` (None: this one)."""
    env = dict(os.environ, PYTHONPATH=str(tree if tree is not None else REPO))
    cmd = [sys.executable, __file__, "--json", "--model", args.model, "--n", str(args.n), "--jitter", str(args.jitter)]
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def _row(name: str, c: dict) -> str:
    return f"| {name} | {c['p50_us']:.1f} | {c['p99_us']:.1f} | {c['max_us']:.0f} |"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="M1")
    ap.add_argument("--n", type=int, default=5000)
    ap.add_argument("--jitter", type=float, default=5e-4)
    ap.add_argument("--against", metavar="REV", help="also time the controller of this git revision")
    ap.add_argument("--json", action="store_true", help=argparse.SUPPRESS)  # one closed-form figure (subprocess)
    args = ap.parse_args()
    if not 0.0 <= args.jitter < DT or args.n < 2:
        raise SystemExit(f"bench_controller: need 0 <= --jitter < {DT:g} and --n >= 2")
    if args.json:
        print(json.dumps(update_cost(args.model, args.n, args.jitter)))
        return
    print(f"PositionController.update on {args.model}, {args.n} samples, dt 1 ms, jitter "
          f"{args.jitter * 1e3:g} ms, delay {DELAY * 1e3:g} ms")
    print("| controller | p50 [us] | p99 [us] | max [us] |")
    print("|---|---|---|---|")
    for name, baseline in (("expm, cached per 1 us (before issue 8)", True), ("closed form (this tree)", False)):
        print(_row(name, update_cost(args.model, args.n, args.jitter, baseline=baseline)), flush=True)
    if args.against:
        with tempfile.TemporaryDirectory() as tmp:
            tree = _extract(args.against, Path(tmp))
            for _ in range(2):  # interleaved: both see the same load
                print(_row(f"{args.against} (subprocess)", _cost_in(tree, args)), flush=True)
                print(_row("this tree (subprocess)", _cost_in(None, args)), flush=True)


if __name__ == "__main__":
    main()
