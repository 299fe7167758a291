#!/usr/bin/env python3
"""Benchmark (not a pytest test): ``epc-sim``'s output path against the bare kernel.

The schedule: the reference clutch cycle repeated to ``--seconds`` (default 200 s), as a
duty CSV. For each model and output interval (1 ms, 10 ms), in one process after a
warm-up (process start and numba compilation excluded), the best of ``--repeat`` of:

- **kernel**: the stepping loop alone (wall: ``Trace.wall_time`` of :func:`simulate`; CPU: the
  whole call);
- **csv**: ``epc-sim --model M --duty D.csv --dt-out DT --out O.csv`` run in-process
  (``epc_ros.cli.sim.run``): reading the schedule, simulating, writing the CSV;
- **bag**: the same simulation written by ``write_trace_bag`` (the path of
  ``epc-make-bags``): reading the schedule, simulating, writing the bag.

Printed: x real time of each (seconds simulated / wall seconds, and / CPU seconds of the
process: on a shared machine the CPU figure is what an idle one would show), the SHA-256 of each
output (the CSV; the bag's MCAP file), so the outputs of two revisions can be compared
byte for byte. ``--base REV`` runs the same measurement on the package of commit REV
(``git archive`` into a temporary directory, a fresh process on its PYTHONPATH) in the same
run and prints whether the outputs are identical.

    python test/benchmarks/bench_sim_output.py [--seconds 200] [--models M1 M2 M0]
        [--dt-out 1e-3 1e-2] [--repeat 1] [--base REV] [--json OUT.json]

Targets (issue 21): M1 >= 1000x and M0 >= 200x real time end to end with 1 ms output.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import hashlib
import json
import subprocess
import sys
import tarfile
import tempfile
import time
from io import BytesIO
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TARGETS = {"M0": 200.0, "M1": 1000.0}


def long_schedule(seconds: float):
    """The reference clutch cycle repeated to ``seconds`` (each cycle's rows shifted)."""
    from epc_ros.simulation import DutySchedule, reference_clutch_cycle

    one = reference_clutch_cycle()
    period = one.t_end
    cycles = max(1, round(seconds / period))
    rows = [(t + c * period, *d) for c in range(cycles) for t, d in zip(one.t, one.duty) if t < period]
    rows.append((cycles * period, *one.duty[-1]))
    return DutySchedule.from_rows(rows)


def _sha(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()[:16]


def measure(seconds: float, models: list[str], dts: list[float], repeat: int) -> list[dict]:
    """The figures of this process's epc_ros (see the module docstring)."""
    from epc_ros.cli import sim
    from epc_ros.io.trace_bag import write_trace_bag
    from epc_ros.models import make_model
    from epc_ros.simulation import DutySchedule, simulate

    rows = []
    with tempfile.TemporaryDirectory(prefix="bench_sim_output_") as tmp:
        duty = Path(tmp) / "duty.csv"
        schedule = long_schedule(seconds)
        schedule.to_csv(duty)
        t_end = schedule.t_end
        for model in models:
            simulate(make_model(model), schedule, 0.05)  # warm-up: numba cache, imports
            for dt in dts:
                row = {"model": model, "dt_out": dt, "t_end": t_end}
                for what in ("kernel", "csv", "bag"):
                    best = best_cpu = float("inf")
                    for _ in range(repeat):
                        out = Path(tmp) / f"{model}_{dt:g}.{what}"
                        start, start_cpu = time.perf_counter(), time.process_time()
                        if what == "kernel":
                            wall = simulate(make_model(model), schedule, t_end, dt_out=dt).wall_time
                            cpu = time.process_time() - start_cpu
                        elif what == "csv":
                            status = sim.run(["--model", model, "--duty", str(duty), "--dt-out", repr(dt),
                                              "--out", str(out)])
                            if status != 0:
                                raise SystemExit(f"epc-sim exited with {status}")
                            wall, cpu = time.perf_counter() - start, time.process_time() - start_cpu
                        else:
                            trace = simulate(make_model(model), DutySchedule.from_csv(duty), t_end, dt_out=dt)
                            write_trace_bag(out, trace, overwrite=True)
                            wall, cpu = time.perf_counter() - start, time.process_time() - start_cpu
                        best, best_cpu = min(best, wall), min(best_cpu, cpu)
                    row[what], row[f"{what}_cpu"] = t_end / best, t_end / best_cpu
                    if what == "csv":
                        row["csv_sha"] = _sha(out)
                    elif what == "bag":
                        row["bag_sha"] = _sha(out / f"{out.name}.mcap")
                rows.append(row)
                print(f"  {model} dt_out={dt:g} s: kernel {row['kernel']:.0f}x, csv {row['csv']:.0f}x,"
                      f" bag {row['bag']:.0f}x (wall)", file=sys.stderr, flush=True)
    return rows


def measure_base(rev: str, args: argparse.Namespace) -> list[dict]:
    """:func:`measure` on the package of commit ``rev``, in a fresh process."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "epc_ros"], check=True,
                             capture_output=True).stdout
    with tempfile.TemporaryDirectory(prefix="bench_sim_output_base_") as tmp:
        with tarfile.open(fileobj=BytesIO(archive)) as tar:
            tar.extractall(tmp, filter="data")
        env = {**os.environ, "PYTHONPATH": tmp}
        cmd = [sys.executable, __file__, "--measure-only", "--seconds", repr(args.seconds), "--repeat",
               str(args.repeat), "--models", *args.models, "--dt-out", *map(repr, args.dt_out)]
        out = subprocess.run(cmd, check=True, env=env, cwd=tmp, stdout=subprocess.PIPE, text=True).stdout
    return json.loads(out)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=200.0)
    ap.add_argument("--models", nargs="+", default=["M1", "M2", "M0"])
    ap.add_argument("--dt-out", nargs="+", type=float, default=[1e-3, 1e-2])
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--base", default=None, help="also measure this git revision, in the same run")
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--measure-only", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.measure_only:
        print(json.dumps(measure(args.seconds, args.models, args.dt_out, args.repeat)))
        return
    base = None
    if args.base:
        print(f"base {args.base}:", file=sys.stderr)
        base = measure_base(args.base, args)
    print("working tree:", file=sys.stderr)
    rows = measure(args.seconds, args.models, args.dt_out, args.repeat)
    load = os.getloadavg()[0]
    print(f"\nepc-sim output path, {rows[0]['t_end']:g} s schedule, x real time (process start excluded),"
          f" wall time / CPU time of the process; load average {load:.1f}")
    print(f"{'model':5} {'dt_out':>7} {'kernel':>11} {'csv':>11} {'bag':>11}  target   outputs")

    def figures(r: dict) -> str:
        return " ".join(f"{r[w]:5.0f}/{r[w + '_cpu']:<5.0f}" for w in ("kernel", "csv", "bag"))

    for k, r in enumerate(rows):
        target = TARGETS.get(r["model"]) if r["dt_out"] == 1e-3 else None
        verdict = "" if target is None else ("ok" if r["csv"] >= target else "MISSED") + f" {target:g}x"
        same = ""
        if base is not None:
            b = base[k]
            same = "identical" if (b["csv_sha"], b["bag_sha"]) == (r["csv_sha"], r["bag_sha"]) else "DIFFER"
            print(f"{'':5} {'base':>7} {figures(b)}")
        print(f"{r['model']:5} {r['dt_out']:7g} {figures(r)}  {verdict:8} {same}"
              f" csv {r['csv_sha']} bag {r['bag_sha']}")
    if args.json is not None:
        args.json.write_text(json.dumps({"rows": rows, "base": base}, indent=1))


if __name__ == "__main__":
    main()
