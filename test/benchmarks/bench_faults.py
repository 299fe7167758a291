"""Benchmark: the fault campaign ``epc-faults`` on this machine (issue 23).

Prints:

1. **Per scenario, in this process** (kernels warm, one core): the closed loop with the ECU on
   the campaign's first group, the nominal run and each fault case: wall and CPU ms per
   scenario, CPU us per step; then the ECU's own cost per sample: the same scenarios with the
   flow monitors on, off, and without the ECU (the plain loop), CPU us per sample.
2. **The whole campaign** (default ``launch_scripts/campaigns/faults.yaml``: 2040 scenarios of
   0.8 s on M1) through ``epc-faults`` as a user starts it, on the embedded cluster of
   ``--workers`` (default 2): wall time of the process (interpreter, cluster, results file,
   report included), scenarios/s, the load average before and after. Target: 2000 scenarios in
   <= 60 s on 2 workers.
3. **Compute phase on the embedded cluster** in this process: wall time and each worker's CPU
   seconds (``time.process_time`` on the worker before and after). The CPU figures do not
   depend on what else the machine runs: the largest is the compute wall time on two idle cores.

Run: ``python test/benchmarks/bench_faults.py [--spec YAML] [--workers 2]``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from epc_ros.campaign import load_spec, run_campaign
from epc_ros.campaign.run import run_case
from epc_ros.sweep import local_client

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "launch_scripts/campaigns/faults.yaml"
TARGET_WALL, TARGET_SCENARIOS = 60.0, 2000  # [s] for this many scenarios on 2 workers (issue 23)


def per_scenario(spec_path: Path) -> None:
    spec = load_spec(spec_path)
    group = spec.groups()[0]
    steps = round(spec.duration / spec.dt) + 1
    run_case(spec, group, spec.case(0))  # warm: kernels, fault model variants
    times = []
    for i in range(1 + len(spec.faults)):
        case = spec.case(i)
        run_case(spec, group, case)  # first call of a fault's model variant
        start, cpu = time.perf_counter(), time.process_time()
        run_case(spec, group, case)
        times.append((f"{case.kind} {case.target} {case.severity}".strip(), time.perf_counter() - start,
                      time.process_time() - cpu))
    for name, wall, cpu in times:
        print(f"  {name:<40} wall {1e3 * wall:7.1f} ms, CPU {1e3 * cpu:7.1f} ms = {1e6 * cpu / steps:6.1f} us/step")
    mean = sum(c for *_, c in times) / len(times)
    print(f"per scenario ({spec.duration:g} s, {steps} steps, {spec.model}): mean CPU {1e3 * mean:.1f} ms, "
          f"{1e6 * mean / steps:.1f} us/step; {len(spec)} scenarios: {mean * len(spec):.0f} s of CPU")


def ecu_cost(spec_path: Path, repeats: int = 3) -> None:
    """CPU us per sample of the first group's scenarios (but the set-point loss) with the ECU (flow monitors
    on, off) and without it; the difference is the ECU's."""
    spec = load_spec(spec_path)
    group = spec.groups()[0]
    cases = [c for c in (spec.case(i) for i in range(1 + len(spec.faults))) if not c.setpoint_lost]
    variants = {"flow monitors on": replace(spec, ecu=replace(spec.ecu, flow_monitors="on")),
                "flow monitors off": replace(spec, ecu=replace(spec.ecu, flow_monitors="off")),
                "no ECU": replace(spec, ecu=None)}
    for s in variants.values():  # warm
        run_case(s, group, cases[0])
    cpu, samples = dict.fromkeys(variants, 0.0), 0
    for _ in range(repeats):
        for name, s in variants.items():  # interleaved: the same machine load for each
            start = time.process_time()
            n = sum(run_case(s, group, case).t.size for case in cases)
            cpu[name] += time.process_time() - start
        samples += n
    plain = cpu["no ECU"] / samples
    print(f"per sample ({len(cases)} scenarios x {repeats}):")
    for name, total in cpu.items():
        extra = "" if name == "no ECU" else f", the ECU {1e6 * (total / samples - plain):.1f} us"
        print(f"  {name:<18} {1e6 * total / samples:6.1f} us/sample{extra}")


def campaign(spec_path: Path, workers: int) -> None:
    n = len(load_spec(spec_path))
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "faults.csv"
        load_before = os.getloadavg()[0]
        start = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "epc_ros.cli.faults", str(spec_path), "--out", str(out),
                               "--workers", str(workers)], capture_output=True, text=True)
        wall = time.perf_counter() - start
        load_after = os.getloadavg()[0]
    if proc.returncode != 0:
        raise SystemExit(f"epc-faults failed ({proc.returncode}): {proc.stderr.strip()}")
    print(proc.stdout.strip())
    scaled = wall * TARGET_SCENARIOS / n
    verdict = "met" if scaled <= TARGET_WALL else "NOT met"
    print(f"campaign: {n} scenarios on {workers} workers in {wall:.1f} s (whole process), {n / wall:.1f} scenarios/s; "
          f"{TARGET_SCENARIOS} scenarios: {scaled:.1f} s, target <= {TARGET_WALL:g} s {verdict}; load average "
          f"{load_before:.1f} before, {load_after:.1f} after (2 cores)")


def compute_phase(spec_path: Path, workers: int) -> None:
    spec = load_spec(spec_path)
    with local_client(workers) as client:
        client.wait_for_workers(workers)
        cpu0 = client.run(time.process_time)
        start = time.perf_counter()
        res = run_campaign(spec, client)
        wall = time.perf_counter() - start
        cpu = {w: t - cpu0[w] for w, t in client.run(time.process_time).items()}
    busiest = max(cpu.values())
    print(f"compute phase: {res.computed} scenarios in {wall:.1f} s wall; worker CPU "
          f"{', '.join(f'{t:.1f}' for t in sorted(cpu.values()))} s: {busiest:.1f} s on {workers} idle cores "
          f"({1e3 * sum(cpu.values()) / res.computed:.1f} ms CPU per scenario)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", type=Path, default=SPEC)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    per_scenario(args.spec)
    ecu_cost(args.spec)
    campaign(args.spec, args.workers)
    compute_phase(args.spec, args.workers)


if __name__ == "__main__":
    main()
