"""Benchmark: ``epc-sweep`` throughput on this machine (issue 10).

Prints, in one run:

1. **1000 M1 scenarios** of the reference clutch cycle (2.0 s, outputs every 1 ms; a grid of
   ``p_sup`` x ``T_amb``) through ``epc-sweep`` as a user starts it: wall time of the whole
   process (interpreter, Dask cluster, kernel loading, results file included) with the
   embedded cluster of 1 and of 2 workers, scenarios/s of each, the 1 -> 2 worker speed-up,
   and the CPU seconds of the whole process tree (client, forkserver, workers). Target:
   <= 15 s wall with the default (one worker per core).
2. **1000 M0 scenarios** the same way (reported, no target).
3. **Compute phase** on the embedded cluster in this process (kernels loaded): wall time and
   the CPU seconds of every worker and of the client: the CPU figures do not depend on what
   else the machine runs, so they show the scaling even when the wall times cannot.
4. **Baseline**, measured in the same run: today's way without the sweep, one ``epc-sim``
   process per scenario (``--baseline-runs`` of them, extrapolated to 1000), and the same
   scenarios in a plain in-process loop on one core (``evaluate`` one after the other, no
   Dask, kernels warm): what the engine costs and gains against both.

Run: ``python test/benchmarks/bench_sweep.py [--n 1000] [--n-m0 1000] [--baseline-runs 10]``.
"""

from __future__ import annotations

import argparse
import csv
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import psutil

from epc_ros.simulation import reference_clutch_cycle
from epc_ros.sweep import SweepSpec, evaluate, evaluate_many, load_grid, local_client, prepare_workers, warm_kernels

ROOT = Path(__file__).resolve().parents[2]
DUTY = ROOT / "launch_scripts/manoeuvres/reference_clutch_cycle.csv"
TARGET_M1_WALL = 15.0  # [s], 1000 M1 scenarios, start-up included (issue 10)


def write_grid(path: Path, n: int) -> None:
    """``n`` scenarios: p_sup 6-10 bar x T_amb 263-313 K, as close to square as n allows."""
    n_p = int(np.ceil(np.sqrt(n)))
    n_t = int(np.ceil(n / n_p))
    rows = [(p, t) for p in np.linspace(6e5, 1e6, n_p) for t in np.linspace(263.0, 313.0, n_t)][:n]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["p_sup", "T_amb"])
        w.writerows((repr(float(p)), repr(float(t))) for p, t in rows)


def sweep_wall(model: str, grid: Path, out: Path, workers: int | None) -> tuple[float, float, str]:
    """Wall time [s] of one ``epc-sweep`` process, the CPU seconds of it and every process it
    started (sampled every 0.1 s with psutil: a lower bound, short of at most the last 0.1 s
    of each process), and its summary line (fresh results file)."""
    for f in (out, out.with_name(out.name + ".sweep.json")):
        f.unlink(missing_ok=True)
    cmd = [sys.executable, "-m", "epc_ros.cli.sweep", "--model", model, "--duty", str(DUTY), "--grid", str(grid),
           "--out", str(out), *(["--workers", str(workers)] if workers else [])]
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    root, cpu = psutil.Process(p.pid), {}
    while p.poll() is None:
        try:
            procs = [root, *root.children(recursive=True)]
        except psutil.Error:
            procs = []
        for q in procs:
            try:
                t = q.cpu_times()
                cpu[q.pid] = t.user + t.system
            except psutil.Error:
                pass
        time.sleep(0.1)
    stdout, stderr = p.communicate()
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"epc-sweep failed ({p.returncode}): {stderr.strip()}")
    return wall, sum(cpu.values()), stdout.strip()


def epc_sim_wall(model: str, grid: Path, runs: int, tmp: Path) -> float:
    """Mean wall time [s] of one ``epc-sim`` process per scenario (the first ``runs`` rows)."""
    g = load_grid(grid)
    t0 = time.perf_counter()
    for k in range(runs):
        sets = [f"--set={n}={v!r}" for n, v in g.overrides(k).items()]
        subprocess.run([sys.executable, "-m", "epc_ros.cli.sim", "--model", model, "--duty", str(DUTY), *sets,
                        "--out", str(tmp / "sim.csv")], check=True, capture_output=True, cwd=ROOT)
    return (time.perf_counter() - t0) / runs


def loop_wall(model: str, grid: Path, runs: int) -> float:
    """Mean time [s] per scenario of ``evaluate`` in a loop in this process (kernels warm)."""
    g = load_grid(grid)
    spec = SweepSpec(model, schedule=reference_clutch_cycle())
    warm_kernels(model)
    t0 = time.perf_counter()
    for k in range(runs):
        assert evaluate(spec, g.overrides(k))["status"] == "ok"
    return (time.perf_counter() - t0) / runs


def _cpu() -> float:
    """CPU seconds (user + system) of the calling process."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def engine_cpu(model: str, grid: Path, workers: int) -> tuple[float, float, list[float]]:
    """The compute phase on an embedded cluster of ``workers``, in this process: wall [s],
    CPU [s] of this (client + scheduler) process and of each worker: what the machine's
    other users cannot change, unlike the wall time."""
    g = load_grid(grid)
    spec = SweepSpec(model, schedule=reference_clutch_cycle())
    sets = [g.overrides(k) for k in range(len(g))]
    with local_client(workers) as client:
        prepare_workers(client, model)
        before, c0, t0 = client.run(_cpu), _cpu(), time.perf_counter()
        rows = evaluate_many(spec, sets, client)
        wall, main_cpu, after = time.perf_counter() - t0, _cpu() - c0, client.run(_cpu)
    assert all(r["status"] == "ok" for r in rows)
    return wall, main_cpu, [after[a] - before[a] for a in sorted(before)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000, help="M1 scenarios (default 1000)")
    ap.add_argument("--n-m0", type=int, default=1000, help="M0 scenarios (default 1000; 0 skips)")
    ap.add_argument("--baseline-runs", type=int, default=10, help="epc-sim processes timed per model")
    args = ap.parse_args()
    cores = len(os.sched_getaffinity(0))
    print(f"bench_sweep: {cores} cores, load average {os.getloadavg()[0]:.1f} at start")
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as d:
        tmp = Path(d)
        for model, n in (("M1", args.n), ("M0", args.n_m0)):
            if n <= 0:
                continue
            grid = tmp / f"grid_{model}.csv"
            write_grid(grid, n)
            print(f"\n{model}: {n} scenarios of the reference clutch cycle (2.0 s, outputs every 1 ms)")
            walls, rates = {}, {}
            for workers in (1, 2):
                walls[workers], cpu, summary = sweep_wall(model, grid, tmp / f"r_{model}.csv", workers)
                m = re.search(r"start-up ([0-9.]+) s\), [0-9.]+ scenarios/s \(([0-9.]+)/s computing", summary)
                up, rates[workers] = (float(m.group(1)), float(m.group(2))) if m else (float("nan"), float("nan"))
                print(f"  epc-sweep --workers {workers}: wall {walls[workers]:6.2f} s incl. start-up, "
                      f"{n / walls[workers]:7.1f} scenarios/s; cluster start-up {up:.2f} s, "
                      f"{rates[workers]:.1f} scenarios/s while computing; CPU of all its processes >= {cpu:.1f} s "
                      f"(load average {os.getloadavg()[0]:.1f})")
            print(f"  1 -> 2 workers: speed-up {walls[1] / walls[2]:.2f}x whole process, "
                  f"{rates[2] / rates[1]:.2f}x while computing")
            for workers in (1, 2):
                wall, main_cpu, cpus = engine_cpu(model, grid, workers)
                print(f"  compute phase, {workers} worker(s): wall {wall:.2f} s; CPU per worker "
                      f"{', '.join(f'{c:.2f}' for c in cpus)} s ({sum(cpus) / n * 1e3:.2f} ms per scenario), "
                      f"client + scheduler {main_cpu:.2f} s; on an idle machine about {max(cpus):.2f} s")
            runs = min(args.baseline_runs, n)
            sim = epc_sim_wall(model, grid, runs, tmp)
            loop = loop_wall(model, grid, max(runs, min(n, 50)))
            print(f"  baseline, one epc-sim process per scenario: {sim * 1e3:7.1f} ms each "
                  f"-> {sim * n:7.1f} s for {n} ({sim * n / walls[2]:.1f}x the 2-worker sweep)")
            print(f"  baseline, in-process loop on one core:      {loop * 1e3:7.1f} ms each "
                  f"-> {loop * n:7.1f} s for {n} ({loop * n / walls[2]:.2f}x the 2-worker sweep)")
            if model == "M1":
                best = min(walls.values())
                verdict = "meets" if walls[min(cores, 2)] <= TARGET_M1_WALL else "MISSES"
                print(f"  target: {n} M1 scenarios <= {TARGET_M1_WALL:.0f} s wall with one worker per core: "
                      f"{walls[min(cores, 2)]:.2f} s ({verdict}; best {best:.2f} s)")
    print(f"\nload average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    main()
