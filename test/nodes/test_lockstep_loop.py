"""Closed loop in simulated time (plant lockstep): repeatable and tracking the set-point."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from epc_ros import topics
from epc_ros.io.bag_read import read_bag
from epc_ros.io.trace_bag import trace_from_bag

MANOEUVRE = Path(__file__).resolve().parents[2] / "launch_scripts" / "manoeuvres" / "clutch_engagement.csv"
T_END = 0.6


def closed_loop_run(graph, bag: Path, composed: bool) -> None:
    """Plant (M1, sim, lockstep), controller (one set-point per step), x_ref replay and
    evaluator, as four processes or (``composed``) the first three in one ``epc_ros.nodes.loop``
    process; returns when the plant has published its last step."""
    probe = graph.probe(record=[topics.X_PST])
    ev = graph.spawn("evaluator", {"bag": str(bag), "use_sim_time": True, "stamp_inputs": "count"})
    plant = {"model": "M1", "clock_mode": "sim", "lockstep": True, "t_end": T_END,
             # controller, replay, evaluator, probe; then time for the readers' side of DDS
             # matching: the controller pairs the n-th x_ref with step n, so a first x_ref the
             # replay sends before the controller's reader matched it shifts the set-point by a
             # step (seen once in CI with 1.5 s)
             "wait_for_subscribers": 4, "start_delay": 3.0}
    if composed:
        graph.spawn("loop", {**plant, "file": str(MANOEUVRE)})
    else:
        graph.spawn("controller", {"lockstep": True})
        graph.spawn("replay", {"file": str(MANOEUVRE), "lockstep": True, "t_end": T_END})
        graph.spawn("plant", plant)
    n = round(T_END * 1000) + 1
    assert graph.wait_for(lambda: probe.count(topics.X_PST) == n, timeout=90)
    graph.wait_for(lambda: False, timeout=0.3)
    assert graph.stop(ev) == 0


def test_closed_loop_in_simulated_time_is_repeatable(tmp_path):
    """The same manoeuvre in lockstep, as separate processes and composed in one, records
    identical outputs, duty cycles and stamps."""
    from epc_ros.testing import EpcGraph

    bags = [tmp_path / "separate", tmp_path / "composed"]
    for bag, composed in zip(bags, (False, True)):
        with EpcGraph() as graph:
            closed_loop_run(graph, bag, composed)
    a, b = (read_bag(p) for p in bags)
    for topic in (topics.P_CH, topics.X_PST, topics.STATE, *topics.DUTY.values(), topics.X_REF):
        np.testing.assert_array_equal(a.values[topic], b.values[topic], err_msg=topic)
        np.testing.assert_array_equal(a.times[topic], b.times[topic], err_msg=topic)
    trace = trace_from_bag(bags[0])
    assert trace.t.size == round(T_END * 1000) + 1
    x_at = lambda t: trace.x_pst[np.searchsorted(trace.t, t)]  # noqa: E731
    assert abs(x_at(0.55) - 0.015) < 0.5e-3  # the controller holds the 15 mm set-point
    assert np.any(trace.duty[:, 0] > 0.0) and np.any(trace.duty[:, 2] > 0.0)  # loads and exhausts
