#!/usr/bin/env python3
"""The wall-clock tests, again and again, with busy loops beside them: how many runs pass.

Runs ``pytest test/nodes/test_realtime.py`` ``--runs`` times in a row (default 20), each with
``--busy`` processes ``python3 -c 'while True: pass'`` (default 1) on the normal scheduler
beside it, started before and killed after each run. Prints one line per run (passed,
failed, the figures the tests print: hold offsets, ramp RMS against offline; the failed tests
with their reason) and at the end
the number of runs in which every test passed.

    python test/benchmarks/realtime_repeat.py [--runs 20] [--busy 1] [-k EXPR]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FIGURES = re.compile(r"^[.FE]*(M\d .*(?:hold|ramps).*)$", re.MULTILINE)  # after pytest's progress dots


def busy_loops(n: int) -> list[subprocess.Popen]:
    """``n`` busy processes on the normal scheduler."""
    return [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(n)]


def one_run(busy: int, select: str | None) -> tuple[bool, str, list[str]]:
    """(all passed, pytest's summary line, the tests' printed figures and pytest's FAILED lines) of one run."""
    loops = busy_loops(busy)
    try:
        cmd = [sys.executable, "-m", "pytest", "-q", "-s", "-p", "no:cacheprovider", "test/nodes/test_realtime.py"]
        if select:
            cmd += ["-k", select]
        out = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env=os.environ).stdout
    finally:
        for p in loops:
            p.kill()
            p.wait()
    summary = next((line for line in reversed(out.splitlines()) if " passed" in line or " failed" in line), "?")
    failed = [line[:300] for line in out.splitlines() if line.startswith(("FAILED ", "ERROR "))]
    return ("failed" not in summary and "error" not in summary and "passed" in summary, summary,
            FIGURES.findall(out) + failed)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--busy", type=int, default=1, help="busy loops beside each run")
    ap.add_argument("-k", dest="select", default=None, help="pytest -k expression")
    args = ap.parse_args()
    passed = 0
    for i in range(1, args.runs + 1):
        t0 = time.monotonic()
        ok, summary, figures = one_run(args.busy, args.select)
        passed += ok
        print(f"run {i}: {'PASS' if ok else 'FAIL'} ({summary.strip('= ')}, {time.monotonic() - t0:.0f} s)", flush=True)
        for line in figures:
            print(f"    {line}", flush=True)
    print(f"{passed} of {args.runs} consecutive runs passed with {args.busy} busy loop(s) beside")
    sys.exit(0 if passed == args.runs else 1)


if __name__ == "__main__":
    main()
