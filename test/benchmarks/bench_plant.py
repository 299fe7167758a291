#!/usr/bin/env python3
"""Benchmark (not a pytest test): the plant node at 1 kHz per model against an idle rclpy
timer node at 1 kHz, each in its own process, measured in the same run.

The plant is driven through the reference clutch cycle (repeated), so M0's valve
transients are included. Prints per case: achieved step rate [Hz], tick lateness p50/p99/max [ms] (tick time minus
the first timer period due after the previous tick, so a stall shows in full) and CPU
share [% of one core] (process CPU time / wall time).

    python test/benchmarks/bench_plant.py [--seconds 10] [--models M0 M1 M2]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import time

import numpy as np

RATE_HZ = 1000.0


def worker(case: str, seconds: float) -> dict[str, float]:
    """Run one case in this process; return its figures."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    rclpy.init()
    ticks: list[float] = []
    if case == "idle":
        node = Node("bench_idle")
        node.create_timer(1.0 / RATE_HZ, lambda: ticks.append(time.monotonic()))
    else:
        from epc_ros.nodes.plant import PlantNode
        from rclpy.parameter import Parameter

        node = PlantNode(parameter_overrides=[Parameter("model", value=case), Parameter("rate_hz", value=RATE_HZ)])
        from epc_ros.simulation import reference_clutch_cycle

        tick, schedule = node._tick_node, reference_clutch_cycle()
        t_start = time.monotonic()

        def timed_tick() -> None:  # drive the reference clutch cycle (2 s, repeated)
            now = time.monotonic()
            ticks.append(now)
            for j, value in enumerate(schedule.at((now - t_start) % schedule.t_end)):
                node._on_duty(j, float(value))
            tick()

        node._tick_node = timed_tick
        # the step timer is created on start (no subscribers awaited: immediately)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    end = time.monotonic() + 1.0  # warm-up
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.01)
    ticks.clear()
    wall0, cpu0 = time.monotonic(), time.process_time()
    end = wall0 + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.01)
    wall, cpu = time.monotonic() - wall0, time.process_time() - cpu0
    t = np.asarray(ticks)
    period = 1.0 / RATE_HZ
    # the timer's grid is anchored at the first tick; the next due time after tick i-1
    grid = t[0] + np.floor((t[:-1] - t[0]) / period + 1.0) * period
    late = np.maximum(t[1:] - grid, 0.0) * 1e3
    out = {"rate_hz": (t.size - 1) / (t[-1] - t[0]), "late_p50_ms": float(np.percentile(late, 50)),
           "late_p99_ms": float(np.percentile(late, 99)), "late_max_ms": float(late.max()),
           "cpu_pct": 100.0 * cpu / wall}
    if case != "idle":
        out["solver_steps_per_tick"] = node.stepper.n_steps / max(1, node.n_steps)
    node.destroy_node()
    rclpy.shutdown()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--models", nargs="+", default=["M0", "M1", "M2"])
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        print(json.dumps(worker(args.worker, args.seconds)))
        return
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
           "ROS_DOMAIN_ID": str(random.randint(100, 230))}
    print(f"plant node at {RATE_HZ:g} Hz, {args.seconds:g} s per case, domain {env['ROS_DOMAIN_ID']}, "
          f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(f"{'case':<6} {'rate [Hz]':>10} {'late p50':>9} {'p99':>7} {'max [ms]':>9} {'CPU [%]':>8}  solver steps/tick")
    for case in ["idle", *args.models]:
        res = subprocess.run([sys.executable, __file__, "--worker", case, "--seconds", str(args.seconds)],
                             env=env, capture_output=True, text=True, check=True)
        r = json.loads(res.stdout.strip().splitlines()[-1])
        extra = f"  {r['solver_steps_per_tick']:.2f}" if "solver_steps_per_tick" in r else ""
        print(f"{case:<6} {r['rate_hz']:>10.1f} {r['late_p50_ms']:>9.3f} {r['late_p99_ms']:>7.3f} "
              f"{r['late_max_ms']:>9.3f} {r['cpu_pct']:>8.1f}{extra}")


if __name__ == "__main__":
    main()
