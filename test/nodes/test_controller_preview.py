"""Set-point preview on the ROS graph: replay publishes epc/x_ref_preview, the controller plans over it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from std_msgs.msg import Float64

from epc_ros import topics
from epc_ros.control import ControllerParams, PositionController, clutch_ramps, replace_params, run_closed_loop
from epc_ros.control.profiles import from_knots
from epc_ros.models import Disturbances, Parameters, make_model
from epc_ros.models.m2 import load_pressure
from epc_ros.nodes.controller import ControllerNode
from epc_ros.nodes.plant import PlantNode
from epc_ros.nodes.qos import QOS
from epc_ros.nodes.replay import ReplayNode

PROFILE = Path(__file__).resolve().parents[2] / "launch_scripts" / "manoeuvres" / "clutch_ramps.csv"
T_END = 1.2
"""Up ramp, hold, the fast down ramp and its plateau of clutch_ramps [s]."""
PREVIEW = 0.1


def lockstep_run(graph, preview: float) -> tuple[np.ndarray, np.ndarray, int, int]:
    """M1 plant, controller (``t_preview``) and replay (``preview``) in lockstep on the graph:
    ``(x_pst, x_ref, preview messages the probe saw, the preview topic's subscribers)`` per step."""
    probe = graph.probe(record=[topics.X_PST, topics.X_REF, topics.X_REF_PREVIEW])
    ctl = graph.add(ControllerNode, lockstep=True, t_preview=preview)
    assert (ctl._preview_sub is not None) == (preview > 0.0)
    graph.add(ReplayNode, file=str(PROFILE), lockstep=True, t_end=T_END, preview=preview)
    graph.add(PlantNode, model="M1", clock_mode="sim", lockstep=True, t_end=T_END,
              wait_for_subscribers=3, start_delay=3.0)
    n = round(T_END * 1000) + 1
    assert graph.wait_for(lambda: probe.count(topics.X_PST) == n, timeout=120)
    graph.wait_for(lambda: False, timeout=0.3)
    subscribers = graph.count_subscribers(topics.X_REF_PREVIEW) - 1  # but the probe
    return probe.array(topics.X_PST), probe.array(topics.X_REF), probe.count(topics.X_REF_PREVIEW), subscribers


def rms(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a - b) ** 2)))


def test_preview_topic_drives_the_controller_in_lockstep():
    """With t_preview = preview = 0.1 s the replay publishes one preview per set-point, the controller
    consumes it and tracks clutch_ramps better than without (on M1: as the offline loop does); without
    preview no preview topic is on the graph."""
    from epc_ros.testing import EpcGraph

    runs = {}
    for preview in (0.0, PREVIEW):
        with EpcGraph() as graph:
            runs[preview] = lockstep_run(graph, preview)
    n = round(T_END * 1000) + 1
    (x0, r0, n0, s0), (x1, r1, n1, s1) = runs[0.0], runs[PREVIEW]
    assert (n0, s0) == (0, 0) and n1 >= n and s1 == 1
    np.testing.assert_array_equal(r0[:n], r1[:n])
    e_plain, e_preview = rms(x0, r0[:n]), rms(x1, r1[:n])
    # the offline loop of the same controller and plant (lockstep = sample and hold)
    offline = {}
    for preview in (0.0, PREVIEW):
        cp = replace_params(ControllerParams(), {"t_preview": preview})
        res = run_closed_loop(make_model("M1"), PositionController(cp), clutch_ramps(), T_END)
        offline[preview] = rms(res.x_pst, res.x_set)
    assert e_preview < 0.7 * e_plain, (e_preview, e_plain)
    for got, want in ((e_plain, offline[0.0]), (e_preview, offline[PREVIEW])):
        assert abs(got - want) < 0.05e-3, (got, want)


def test_timed_replay_publishes_the_set_point_ahead(graph, tmp_path):
    """Wall-clock replay with preview:=0.1: one epc/x_ref_preview per x_ref, equal to x_ref 0.1 s later
    (the last value past the end). ``wait_for_subscribers:=2`` (a controller and a recorder on x_ref)
    starts with the preview's one reader: the preview topic is not held to the x_ref count."""
    path = tmp_path / "ramp.csv"
    from_knots([(0.0, 0.0), (0.1, 0.0), (0.3, 0.014), (0.4, 0.014)]).to_csv(path)
    probe = graph.probe(record=[topics.X_REF, topics.X_REF_PREVIEW])
    probe.create_subscription(Float64, topics.local(topics.X_REF), lambda _msg: None, QOS)  # a second x_ref reader
    graph.add(ReplayNode, file=str(path), preview=PREVIEW, skip_repeats=False, start_delay=1.0, wait_for_subscribers=2)
    n = 401
    assert graph.wait_for(lambda: probe.count(topics.X_REF_PREVIEW) == n and probe.count(topics.X_REF) == n,
                          timeout=30)
    x_ref, ahead = probe.array(topics.X_REF), probe.array(topics.X_REF_PREVIEW)
    k = round(PREVIEW * 1000)
    np.testing.assert_allclose(ahead[:-k], x_ref[k:], rtol=0, atol=1e-15)
    assert np.all(ahead[-k:] == x_ref[-1])


@pytest.mark.realtime
def test_real_time_controller_takes_the_newest_preview(graph):
    """A real-time controller with t_preview > 0 subscribes epc/x_ref_preview, passes the newest one to
    its plan and answers samples; one started without preview subscribes only once t_preview is set > 0
    at run time, and then receives it."""
    ctl = graph.add(ControllerNode, t_preview=PREVIEW, measurements="float64")  # driven by Float64 samples
    probe = graph.probe(record=[topics.DUTY["se"]])
    pubs = {t: probe.create_publisher(Float64, topics.local(t), QOS)
            for t in (topics.P_CH, topics.X_PST, topics.X_REF_PREVIEW)}
    graph.wait_matched(list(pubs.values()))
    probe.publish_x_ref(0.008)
    pubs[topics.X_REF_PREVIEW].publish(Float64(data=0.002))
    assert graph.wait_for(lambda: ctl._x_ahead == 0.002, timeout=20)
    p_hold = load_pressure(Parameters(), Disturbances(), 0.008)

    def sample() -> bool:
        pubs[topics.P_CH].publish(Float64(data=p_hold))
        pubs[topics.X_PST].publish(Float64(data=0.008))
        graph.wait_for(lambda: False, timeout=0.002)
        return ctl.n_steps > 20
    assert graph.wait_for(sample, timeout=20)
    plan = ctl.controller._plan
    assert plan is not None and plan.ready and plan._r[-1] == 0.002
    # a move down 6 mm within the preview: the plan leaves 8 mm before the set-point does
    assert ctl.controller._x_set < 0.008

    late = graph.add(ControllerNode, namespace="/late")
    assert late._preview_sub is None
    assert all(r.successful for r in graph.set_parameters("/late/epc_controller", t_preview=0.05))
    assert late._preview_sub is not None and late.controller._plan is not None
    pub = probe.create_publisher(Float64, "/late/epc/x_ref_preview", QOS)
    graph.wait_matched([pub])
    pub.publish(Float64(data=0.005))
    assert graph.wait_for(lambda: late._x_ahead == 0.005, timeout=20)
