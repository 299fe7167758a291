#!/usr/bin/env python3
"""Benchmark (not a pytest test): memory of the real-time loop over a long run (issue 13).

Plant (M1 at 1 kHz on the wall clock) and controller run as subprocesses for ``--minutes``
(default 10) while an outside rclpy client publishes a set-point that moves every second
(0 -> 12 mm and back, so the controller and the valves keep working). Every 10 s the
resident set size (RSS) of both processes is sampled; printed: RSS after the first minute
(the baseline, once every allocation the run needs has happened), at the end, the largest,
and the growth end against baseline in % (the target: within 1 %; measured before the
issue's work: within 0.2 % over 10 minutes).

    python test/benchmarks/bench_soak.py [--minutes 10] [--model M1]
"""

from __future__ import annotations

import argparse
import time

import psutil

from epc_ros import topics
from epc_ros.testing import EpcGraph

SAMPLE_S = 10.0
BASELINE_S = 60.0
TARGET_GROWTH = 0.01


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--model", default="M1", choices=("M0", "M1", "M2"))
    args = ap.parse_args()
    duration = 60.0 * args.minutes
    with EpcGraph() as g:
        probe = g.probe()
        procs = {"controller": g.spawn("controller", {}),
                 "plant": g.spawn("plant", {"model": args.model, "wait_for_subscribers": 1})}
        assert g.wait_for(lambda: probe.count(topics.X_PST) > 0, timeout=60), "the plant never started"
        mem = {name: psutil.Process(p.pid) for name, p in procs.items()}
        rss: dict[str, list[tuple[float, int]]] = {name: [] for name in procs}
        t0 = time.monotonic()
        next_sample = t0
        while (now := time.monotonic()) - t0 < duration:
            probe.publish_x_ref(12e-3 if int(now - t0) % 2 else 0.0)
            if now >= next_sample:
                for name, proc in mem.items():
                    rss[name].append((now - t0, proc.memory_info().rss))
                next_sample += SAMPLE_S
            time.sleep(0.05)
        n_steps = probe.count(topics.X_PST)
        for p in procs.values():
            g.stop(p)
    print(f"soak: {args.model} plant + controller on the wall clock for {args.minutes:g} min,"
          f" {n_steps} steps seen outside ({n_steps / duration:.0f}/s)")
    for name, series in rss.items():
        base = next((r for t, r in series if t >= BASELINE_S), series[0][1])
        end, peak = series[-1][1], max(r for _, r in series)
        growth = (end - base) / base
        verdict = "meets" if growth <= TARGET_GROWTH else "MISSES"
        print(f"  {name:10s} RSS at 1 min {base / 2**20:7.1f} MiB, end {end / 2**20:7.1f} MiB,"
              f" max {peak / 2**20:7.1f} MiB: growth {100 * growth:+.2f} % ({verdict} <= {100 * TARGET_GROWTH:g} %)")


if __name__ == "__main__":
    main()
