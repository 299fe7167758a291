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

Run: ``python test/benchmarks/bench_controller.py [--model M1] [--n 5000] [--jitter 5e-4]``.
Other benchmarks: ``from bench_controller import update_cost``.
"""

from __future__ import annotations

import argparse
import time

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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="M1")
    ap.add_argument("--n", type=int, default=5000)
    ap.add_argument("--jitter", type=float, default=5e-4)
    args = ap.parse_args()
    print(f"PositionController.update on {args.model}, {args.n} samples, dt 1 ms, jitter "
          f"{args.jitter * 1e3:g} ms, delay {DELAY * 1e3:g} ms")
    print("| discretisation | p50 [us] | p99 [us] | max [us] |")
    print("|---|---|---|---|")
    for name, baseline in (("expm, cached per 1 us (before)", True), ("closed form (now)", False)):
        c = update_cost(args.model, args.n, args.jitter, baseline=baseline)
        print(f"| {name} | {c['p50_us']:.1f} | {c['p99_us']:.1f} | {c['max_us']:.0f} |", flush=True)


if __name__ == "__main__":
    main()
