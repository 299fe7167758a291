"""The real-time loop: plant and controller on the wall clock at 1 kHz, as separate processes
with their defaults (SCHED_FIFO 50 where permitted; the controller on the plant's step
stamps), with the evaluator recording alongside. Nothing here is lockstep: every step is
timed by the wall clock, on whatever load the machine has. Positions are taken at their
stamps (the plant's step times), set-points at their receipt by the recorder."""

from __future__ import annotations

import re
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from epc_ros import topics
from epc_ros.control import ControllerParams, PositionController, clutch_ramps, figures, run_closed_loop
from epc_ros.evaluation import tracking
from epc_ros.io.bag_read import read_bag
from epc_ros.models import make_model

pytestmark = pytest.mark.realtime

X_SET = 8e-3  # [m]


def published_steps(proc) -> int:
    """Steps a stopped plant subprocess says it published (its shutdown log line)."""
    out = proc.stdout.read()
    m = re.search(r"published (\d+) steps", out)
    assert m, out
    return int(m.group(1))


START_TIMEOUT = 45.0
"""[s] the plant's bound on waiting for its three readers (spawn to first x_pst seen: 3-6 s idle,
8-23 s beside two busy loops on 2 cores)."""


def start_loop(graph, bag: Path, model: str, controller: dict | None = None):
    """Evaluator, controller (with parameters ``controller``) and a wall-clock plant as
    subprocesses; the plant starts once the controller, the evaluator and the probe have
    matched its x_pst. If it does not (the plant exits after ``START_TIMEOUT`` naming the
    readers it has), the failure shows the graph and every process's output."""
    probe = graph.probe(record=[topics.JOINT_STATES])
    ev = graph.spawn("evaluator", {"bag": str(bag)})
    ctl = graph.spawn("controller", controller or {})
    plant = graph.spawn("plant", {"model": model, "wait_for_subscribers": 3, "start_delay": 1.5,
                                  "start_timeout": START_TIMEOUT})
    graph.wait_started(lambda: probe.count(topics.JOINT_STATES) > 0,
                       {"plant": plant, "controller": ctl, "evaluator": ev},
                       "no joint_states at the probe", [topics.X_PST, topics.JOINT_STATES], timeout=START_TIMEOUT + 20.0)
    return probe, ev, ctl, plant


@pytest.mark.parametrize("model", ["M1", "M0", "M2"])
def test_real_time_loop_holds_a_set_point(graph, tmp_path, model):
    """Each model at 1 kHz on the wall clock hold 8 mm: peak to peak and offset <= 0.3 mm over
    the last 2 s of 4 s; the plant keeps its rate and the recorder loses nothing."""
    bag = tmp_path / "hold"
    probe, ev, ctl, plant = start_loop(graph, bag, model)
    assert graph.wait_matched([probe.x_ref_pub], n=2)  # controller and evaluator
    t0 = time.monotonic()
    t0_ns = time.time_ns()  # the stamps' clock (ROS time: the system clock)
    while time.monotonic() - t0 < 4.0:  # latest-value input: a set-point now and then
        probe.publish_x_ref(X_SET)
        time.sleep(0.02)
    stamps, x = probe.stamped(topics.JOINT_STATES)
    t = (stamps - t0_ns) * 1e-9
    last = (t >= 2.0) & (t <= 4.0)
    print(f"{model} hold: offset {(np.mean(x[last]) - X_SET) * 1e3:.3f} mm,"
          f" peak to peak {np.ptp(x[last]) * 1e3:.3f} mm")
    assert abs(np.mean(x[last]) - X_SET) <= 0.3e-3
    assert np.ptp(x[last]) <= 0.3e-3
    # real time: a step that cannot be published on time is integrated into the next (dropped,
    # counted), never queued; on a 2-core machine shared with other work up to half may go
    n_window = np.count_nonzero((t >= 0.0) & (t <= 4.0))
    assert n_window >= 0.5 * 4000, n_window
    assert np.all(np.diff(t[last]) < 0.25), "a stall of a quarter second"  # the plant never stops
    assert graph.stop(plant) == 0 and graph.stop(ctl) == 0
    n = published_steps(plant)
    graph.wait_for(lambda: False, timeout=0.5)
    assert graph.stop(ev) == 0
    rec = read_bag(bag, only=(topics.X_PST, topics.JOINT_STATES))
    counts = (rec.times[topics.X_PST].size, rec.stamps[topics.JOINT_STATES].size)
    assert counts == (n, n), (counts, n)  # every step recorded
    assert np.all(np.diff(rec.stamps[topics.JOINT_STATES]) >= 1_000_000)  # the step times, in order


@pytest.mark.parametrize(("model", "preview"), [("M1", 0.0), ("M0", 0.0), ("M1", 0.1)],
                         ids=["M1", "M0", "M1 preview 0.1 s"])
def test_real_time_ramps_track_as_the_offline_loop(graph, tmp_path, model, preview):
    """clutch_ramps replayed on the wall clock: RMS |x_pst - x_ref| within max(0.3 mm, 50 %)
    of the offline closed loop's on the same profile (recorded by the evaluator); with
    set-point preview the replay publishes epc/x_ref_preview and the controller plans over it."""
    profile = clutch_ramps()
    csv = tmp_path / "clutch_ramps.csv"
    profile.to_csv(csv)
    bag = tmp_path / "ramps"
    probe, ev, ctl, plant = start_loop(graph, bag, model, {"t_preview": preview} if preview else None)
    replay = graph.spawn("replay", {"file": str(csv), "wait_for_subscribers": 2, "start_delay": 1.0,
                                    **({"preview": preview} if preview else {})})
    try:
        status = replay.wait(timeout=60)  # exits after the profile's last set-point (or its start_timeout)
    except subprocess.TimeoutExpired:
        status = None
    assert status == 0, graph.report({"replay": replay}, [topics.X_REF])
    graph.wait_for(lambda: False, timeout=0.5)
    for proc in (plant, ctl, ev):
        assert graph.stop(proc) == 0
    rec = read_bag(bag, only=(topics.X_REF, topics.JOINT_STATES))
    rt = tracking(rec.times[topics.X_REF] * 1e-9, rec.values[topics.X_REF],
                  rec.stamps[topics.JOINT_STATES] * 1e-9, rec.values[topics.JOINT_STATES], duration=profile.t_end)
    rms_rt = rt.rms_error
    offline = run_closed_loop(make_model(model), PositionController(ControllerParams(t_preview=preview)), profile,
                              profile.t_end)
    rms_off = figures(offline).rms_error_set
    assert rt.n >= 0.5 * 1000 * profile.t_end, rt.n  # dropped steps are integrated, not queued
    print(f"{model} ramps (preview {preview} s) RMS real time {rms_rt * 1e3:.3f} mm, offline {rms_off * 1e3:.3f} mm")
    assert rms_rt <= rms_off + max(0.3e-3, 0.5 * rms_off), (rms_rt, rms_off)
