"""The start scripts a user runs: closed_loop.sh in lockstep (composed epc-loop) and on the
wall clock (-w), end to end on an isolated loopback domain."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from epc_ros import topics
from epc_ros.cli.closed_loop import run as closed_loop_run
from epc_ros.plotting import DPI
from epc_ros.testing import free_domain_id

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "launch_scripts" / "closed_loop.sh"
PROFILE = ROOT / "launch_scripts" / "manoeuvres" / "clutch_ramps.csv"


@pytest.mark.parametrize("wall", [False, pytest.param(True, marks=pytest.mark.realtime)])
def test_closed_loop_script_records_and_reports(tmp_path, wall, png_size):
    """closed_loop.sh (lockstep, and -w real time) records every plant step and reports tracking;
    lockstep with a reference (the main job's way) also draws the PNG and prints its path."""
    out = tmp_path / "run"
    env = {**os.environ, "ROS_DOMAIN_ID": str(free_domain_id()), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    args = [str(SCRIPT), "-m", "M1", "-p", str(PROFILE), "-t", "1.0", "-o", str(out), *(["-w"] if wall else [])]
    if not wall:
        reference = tmp_path / "offline.csv"
        assert closed_loop_run(["--model", "M1", "--profile", str(PROFILE), "--t-end", "1.0", "--no-step",
                                "--out", str(reference)]) == 0
        args += ["-r", str(reference)]
    res = subprocess.run(args, env=env, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stdout + res.stderr
    report = json.loads((tmp_path / "run.json").read_text())
    counts = report["messages"]
    if wall:  # the plant ran on from before the profile's start to after its end
        assert counts[topics.X_PST] >= 900 and counts[topics.X_REF] > 0
    else:  # lockstep: one message per step on every topic, t = 0 .. 1.0 s
        assert counts == dict.fromkeys(counts, 1001)
    assert report["conditions"]["model"] == "M1"
    assert 0.0 < report["tracking"]["rms_error"] < 5e-3
    if not wall:
        assert report["deviation"]["chi"] < 1e-12  # the ROS loop is the offline loop
        png = tmp_path / "run.png"
        assert f"plot {png}" in res.stderr
        assert png_size(png) == (8 * DPI, int(round((1.6 * 5 + 1.5) * DPI))) and png.stat().st_size > 20_000
