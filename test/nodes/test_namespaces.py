"""Namespaces (issue 14): two actuators, each a plant, a controller and a set-point replay
(``epc-loop -r __ns:=/NS``), on one domain stay apart; ``/clock`` and ``/diagnostics`` stay
global; an evaluator in one namespace records that actuator under the contract's names."""

from __future__ import annotations

import numpy as np
from rclpy.node import Node
from std_msgs.msg import Float64

from epc_ros import topics
from epc_ros.io.bag_read import read_bag

X_SET = {"/left": 0.004, "/right": 0.012}
"""Set-point of each actuator [m]: far enough apart that any crossing shows."""
P_SUP = {"/left": 9.5e5, "/right": 8.0e5}
"""Supply pressure of each plant [Pa]: the conditions the evaluator must find."""
READERS = {"/left": 5, "/right": 4}
"""Subscribers of each plant's x_pst it waits for: controller, replay, probe, gate (and in
/left the evaluator)."""
T_END = 0.5
N = round(T_END * 1000) + 1  # steps of each plant


def test_two_namespaced_actuators_do_not_cross(graph, diagnostics, tmp_path):
    """Per namespace: exactly its own plant's N steps, its own set-point tracked, one publisher
    per EPC topic; both sim-mode plants on the one global /clock, all four nodes on /diagnostics;
    the /left evaluator's bag holds /left's N steps as /epc/... with /left's conditions."""
    bag = tmp_path / "left_bag"
    evaluator = graph.spawn("evaluator", {"bag": str(bag)}, namespace="/left")
    probes, procs = {}, {}
    for ns, x in X_SET.items():
        profile = tmp_path / f"{ns[1:]}.csv"
        profile.write_text(f"t,x_ref\n0.0,0.0\n0.05,{x!r}\n{T_END!r},{x!r}\n")
        probes[ns] = graph.probe(name="probe", namespace=ns)
        procs[ns] = graph.spawn("loop", {"model": "M1", "clock_mode": "sim", "lockstep": True, "t_end": T_END,
                                         "file": str(profile), "wait_for_subscribers": READERS[ns], "p_sup": P_SUP[ns],
                                         "start_delay": 2.0}, namespace=ns)
    node = probes["/left"]

    # publishers per namespace: the plant's outputs; x_ref: replay and probe; duty: controller and probe;
    # the set-point preview: none (no preview asked for)
    expected = {topics.X_PST: 1, topics.P_CH: 1, topics.STATE: 1, topics.JOINT_STATES: 1, topics.CHAMBER_PRESSURE: 1,
                topics.X_REF: 2, topics.X_REF_PREVIEW: 0,
                **dict.fromkeys(topics.DUTY.values(), 2)}

    def wired() -> bool:
        """The graph as it must be, and every probe subscription matched (the plants wait for the gate)."""
        names = {name for name, _types in node.get_topic_names_and_types()}
        return (all(node.count_publishers(ns + t) == n for ns in X_SET for t, n in expected.items())
                and all(node.count_subscribers(ns + topics.X_PST) == READERS[ns] - 1 for ns in X_SET)
                and all(sub.get_publisher_count() == expected[topics.canonical(sub.topic_name[len(ns):])]
                        for ns, probe in probes.items() for sub in probe.subscriptions if "deviation" not in sub.topic_name)
                and node.count_publishers(topics.CLOCK) == 2 and node.count_publishers(topics.DIAGNOSTICS) == 4
                and not any(n.endswith(("/clock", "/diagnostics")) and n not in topics.GLOBAL for n in names))
    assert graph.wait_for(wired, timeout=60), sorted(node.get_topic_names_and_types())
    assert node.count_publishers(topics.X_PST) == 0  # nothing left in the root namespace
    for ns in X_SET:  # the last reader each plant waits for: now nothing the probes record can be missed
        graph.add(lambda **kw: Node("gate", **kw), namespace=ns).create_subscription(
            Float64, "epc/x_pst", lambda _msg: None, 10)

    for ns, proc in procs.items():
        assert graph.wait_for(lambda proc=proc: proc.poll() is not None, timeout=120), f"{ns}: loop still running"
        assert proc.returncode == 0, proc.stdout.read()
    for ns, x in X_SET.items():
        probe = probes[ns]
        assert probe.count(topics.X_PST) == probe.count(topics.P_CH) == N, ns
        assert all(N - 1 <= probe.count(t) <= N for t in topics.DUTY.values()), ns  # one answer per step
        x_ref = probe.array(topics.X_REF)
        assert x_ref.max() == x, ns  # only its own replay's set-points
        x_pst = probe.array(topics.X_PST)
        assert abs(x_pst[-1] - x) < 0.5e-3 and np.all(x_pst < x + 2e-3), ns  # only its own controller drives it
    names = {s.name for _t, _n, s in diagnostics.items}
    assert {f"{ns}/{who}: {task}" for ns in X_SET for who, task in
            (("epc_plant", "plant"), ("epc_controller", "controller"))} <= names, names
    graph.wait_for(lambda: False, timeout=0.3)
    assert graph.stop(evaluator) == 0
    recorded = read_bag(bag)
    assert len(recorded.values[topics.X_PST]) == N and recorded.values[topics.X_REF].max() == X_SET["/left"]
    assert recorded.custom_data["p_sup"] == str(P_SUP["/left"]) and recorded.custom_data["model"] == "M1"
