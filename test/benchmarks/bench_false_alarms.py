#!/usr/bin/env python3
"""Benchmark (not a pytest test): false alarms of the ECU's monitors on the wall clock (issue 23).

The M0 plant (1 kHz, wall clock) and the controller run as processes with their defaults, the
set-point comes from the replay in its own process (a seeded random clutch profile of
``--minutes``, ramps 2-100 mm/s, steps and holds in 0-16 mm, re-sent every 10 ms when
unchanged, as a transmission controller's 100 Hz stream), and ``--busy`` busy loops run beside
them. The trouble-code list ``/epc/dtc`` is recorded throughout. Printed: every code that was
ever failing (level 2) or counted an occurrence after the start-up clear, with its first and
last failure, and the verdict (target: none). Watched from the clear to 1 s before the profile ends
(the end of the stream is a set-point timeout by design).

The codes are cleared once (``~/clear_dtc``) when the stream has run for 2 s: before that, DDS is
still matching the replay's writer to the controller, and what it delivers then is no
measurement of the ECU (docs/ecu.md).

    python test/benchmarks/bench_false_alarms.py [--minutes 10] [--busy 1] [--model M0] [--seed 0]
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_realtime_load import BUSY
from std_srvs.srv import Trigger

from epc_ros import topics
from epc_ros.control.profiles import random_profile
from epc_ros.testing import EpcGraph

SETTLE_S = 2.0
END_MARGIN_S = 1.0


def clear(graph: EpcGraph, client) -> None:
    """Clear the controller's codes and wait for the answer."""
    future = client.call_async(Trigger.Request())
    assert graph.wait_for(future.done, timeout=10), "no answer from ~/clear_dtc"
    assert future.result().success, future.result().message


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--busy", type=int, default=1, help="busy loops beside the loop")
    ap.add_argument("--model", default="M0", choices=("M0", "M1", "M2"))
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    duration = 60.0 * args.minutes
    profile = random_profile(args.seed, duration)
    busy = [subprocess.Popen(BUSY) for _ in range(args.busy)]
    try:
        with tempfile.TemporaryDirectory() as tmp, EpcGraph() as g:
            csv = Path(tmp) / "x_ref.csv"
            profile.to_csv(csv)
            codes = g.trouble_codes()
            probe = g.probe(record=[topics.X_PST])
            nodes = {"controller": g.spawn("controller", {}),
                     "plant": g.spawn("plant", {"model": args.model, "wait_for_subscribers": 2})}
            replay = g.spawn("replay", {"file": str(csv), "wait_for_plant": True})
            assert g.wait_for(lambda: probe.count(topics.X_PST) > 0, timeout=90), "the plant never started"
            client = probe.create_client(Trigger, "/epc_controller/clear_dtc")
            assert client.wait_for_service(timeout_sec=10), "no ~/clear_dtc service"
            time.sleep(SETTLE_S)
            clear(g, client)
            n_clear, n_start = len(codes.items), probe.count(topics.X_PST)
            t0 = time.monotonic()
            watch = duration - SETTLE_S - END_MARGIN_S  # the stream's end is no false alarm: stop before it
            while replay.poll() is None and time.monotonic() - t0 < watch:
                time.sleep(0.2)
            after = codes.items[n_clear:]
            elapsed = time.monotonic() - t0
            n_steps = probe.count(topics.X_PST) - n_start
            assert replay.poll() is None, "the replay ended before the profile did"
            logs = {}
            for name, proc in nodes.items():
                g.stop(proc)
                logs[name] = [line for line in proc.stdout.read().splitlines() if line.strip()][-4:]
    finally:
        for p in busy:
            p.kill()
            p.wait()
    raised: dict[str, dict[str, str]] = {}
    for listing in after:
        for name, code in listing.items():
            if code["level"] == 2 or int(code["values"].get("occurrences", "0")) > 0:
                raised[name] = code["values"]  # the newest list's view of it
    print(f"false alarms: {args.model} plant + controller on the wall clock, {elapsed / 60:.1f} min of a "
          f"random profile (seed {args.seed}), {args.busy} busy loop(s) beside, {n_steps} samples seen "
          f"({n_steps / max(elapsed, 1e-9):.0f}/s), {len(after)} code lists after the clear, load average "
          f"{os.getloadavg()[0]:.1f}")
    for name, values in sorted(raised.items()):
        at = [float(values[k]) - t0 if values.get(k) else math.nan for k in ("first_failed", "last_failed")]
        print(f"  {name}: {values.get('occurrences')} occurrence(s), first failed {at[0]:.3f} s, last {at[1]:.3f} s "
              f"after the clear")
    for name, lines in logs.items():
        print(f"  {name} log: " + "\n    ".join(lines))
    print(f"  codes raised: {len(raised)} (target 0) {'ok' if not raised else 'MISSED'}")
    sys.exit(0 if not raised else 1)


if __name__ == "__main__":
    main()
