"""The private rclpy calls (nodes/rclpy_compat.py) on the running distribution: run_tests.sh runs
test/nodes on Kilted and on Jazzy, so each holds on both."""

from __future__ import annotations

import time

from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64

from epc_ros.nodes.qos import OVERRIDABLE, QOS
from epc_ros.nodes.rclpy_compat import (
    RawSubscription,
    copy_qos,
    declare_qos_overrides,
    parameter_overrides,
    takes_message_info,
)

LATCHED = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)


def node(graph, name: str, **kwargs) -> Node:
    n = Node(name, context=graph.context, **kwargs)  # no executor serves it
    graph.nodes.append(n)
    return n


def take_all(sub: RawSubscription, n: int, timeout: float = 10.0) -> list[tuple[bytes, int]]:
    got: list[tuple[bytes, int]] = []
    deadline = time.monotonic() + timeout
    while len(got) < n and time.monotonic() < deadline:
        item = sub.take()
        if item is None:
            time.sleep(0.01)
        else:
            got.append(item)
    return got


def test_raw_subscription_takes_the_cdr_bytes_with_their_reception_time(graph):
    """take(): the bytes rclpy serialises, in order, each with a DDS reception time on the system
    clock; None when there is nothing; a name resolved in the node's namespace."""
    reader = node(graph, "compat_reader", namespace="/ns")
    sub = RawSubscription(reader, Float64, "epc/p_ch", QOS)
    pub = node(graph, "compat_writer").create_publisher(Float64, "/ns/epc/p_ch", QOS)
    assert graph.wait_matched([pub], settle=1.0)
    assert sub.take() is None
    before = time.time_ns()
    values = [0.1 * k for k in range(5)]
    for v in values:
        pub.publish(Float64(data=v))
    got = take_all(sub, len(values))
    after = time.time_ns()
    assert [data for data, _ in got] == [serialize_message(Float64(data=v)) for v in values]
    assert all(before <= t <= after for _, t in got), (before, [t for _, t in got], after)
    assert sub.take() is None
    sub.destroy()


def test_raw_subscription_gets_what_a_transient_local_writer_kept(graph):
    """A raw subscription with transient local QoS receives what was published before it existed
    (the evaluator's take of /epc/fault_events)."""
    pub = node(graph, "compat_latched").create_publisher(Float64, "/compat/latched", LATCHED)
    for k in range(3):
        pub.publish(Float64(data=float(k)))
    sub = RawSubscription(node(graph, "compat_late"), Float64, "/compat/latched", copy_qos(LATCHED))
    got = take_all(sub, 3)
    assert [data for data, _ in got] == [serialize_message(Float64(data=float(k))) for k in range(3)]
    sub.destroy()


def test_qos_override_parameters_are_declared_and_applied(graph):
    """declare_qos_overrides: the node's qos_overrides.<topic>.subscription.* parameters are
    declared (with their defaults where not overridden) and applied to the profile given."""
    n = node(graph, "compat_qos", parameter_overrides=[
        Parameter("qos_overrides./epc/x_pst.subscription.depth", value=7),
        Parameter("qos_overrides./epc/x_pst.subscription.reliability", value="best_effort")])
    profile = copy_qos(QOS)
    declare_qos_overrides(n, "/epc/x_pst", profile, OVERRIDABLE)
    assert profile.depth == 7 and profile.reliability == ReliabilityPolicy.BEST_EFFORT
    assert n.get_parameter("qos_overrides./epc/x_pst.subscription.history").value == "keep_last"
    assert QOS.depth == 1000 and QOS.reliability == ReliabilityPolicy.RELIABLE  # the original untouched


def test_copy_qos_is_an_equal_independent_profile():
    """copy_qos: equal in history, depth, reliability and durability; changing it changes no original."""
    copy = copy_qos(LATCHED)
    assert copy == LATCHED and copy is not LATCHED
    copy.depth = 1
    assert LATCHED.depth == 10


def test_parameter_overrides_include_undeclared_names(graph):
    """parameter_overrides: every -p override by name, also one no parameter was declared for."""
    n = node(graph, "compat_overrides", parameter_overrides=[Parameter("faults.nope.active", value=True)])
    assert not n.has_parameter("faults.nope.active")
    assert parameter_overrides(n)["faults.nope.active"].value is True


def test_takes_message_info_tells_the_callback_kinds(graph):
    """takes_message_info: true for a (message, info) callback, false for a message-only one."""
    n = node(graph, "compat_callbacks")
    with_info = n.create_subscription(Float64, "/compat/a", lambda msg, info: None, QOS)
    plain = n.create_subscription(Float64, "/compat/b", lambda msg: None, QOS)
    assert takes_message_info(with_info) and not takes_message_info(plain)
