"""QoS of the EPC topics and the QoS override parameters every publisher and subscription takes."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import InvalidQosOverridesError, QoSOverridingOptions

from .. import topics
from .rclpy_compat import copy_qos, declare_qos_overrides, parameter_overrides

QOS = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)
"""QoS of every EPC topic: reliable, keep the last 1000 (no loss at 1 kHz for a 1 s stall)."""

LATEST = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.BEST_EFFORT)
"""QoS of a real-time input (the plant's duty cycles, the controller's measurements and
set-point): only the latest value counts, a node that fell behind never works through a
backlog of stale samples, and a lost sample is replaced by the next one. Best effort, since
a reliable reader delivers in order: behind one lost sample it holds every later one until
the writer's next heartbeat repairs the gap (Fast DDS: every 3 s), and the benchmark saw
controllers act on a set-point 1-3 s stale that way. The writers stay reliable (recorders,
lockstep partners)."""

OVERRIDABLE = QoSOverridingOptions.with_default_policies()
"""Every publisher and subscription takes rclpy's QoS override parameters (history, depth,
reliability): ``-p qos_overrides./epc/x_pst.subscription.reliability:=best_effort``."""

QOS_DEPTH_MAX = 2**31 - 1
"""Largest QoS depth override: rclpy hands the depth to rmw as a C int."""


def overridable_qos(node: Node, topic: str, qos: QoSProfile) -> QoSProfile:
    """A copy of ``qos`` with the node's QoS override parameters for a subscription on EPC
    topic ``topic`` applied (declaring them, as ``create_subscription`` does): for raw
    subscriptions that bypass it (the evaluator's recorder)."""
    profile = copy_qos(qos)
    with checked_overrides(node, topic, "subscription"):
        declare_qos_overrides(node, node.resolve_topic_name(topics.local(topic)), profile, OVERRIDABLE)
        profile.get_c_qos_profile()  # what the raw subscription is given: a depth beyond a C int fails here
    return profile


@contextlib.contextmanager
def checked_overrides(node: Node, topic: str, kind: str) -> Iterator[None]:
    """rclpy's QoS override code fails on an override without a type (``depth:=[]``) with an
    AssertionError or AttributeError, and on a depth beyond a C int with a
    TypeError: an InvalidQosOverridesError naming it instead (``kind``: "publisher" or
    "subscription"). A negative depth is refused before rclpy hands it to rmw (which fails
    and, on Jazzy, prints rcutils' error-state warnings on stderr)."""
    prefix = f"qos_overrides.{node.resolve_topic_name(topics.local(topic))}.{kind}"
    depth = parameter_overrides(node).get(f"{prefix}.depth")
    if depth is not None and depth.type_ == Parameter.Type.INTEGER and not 0 <= depth.value <= QOS_DEPTH_MAX:
        raise InvalidQosOverridesError(f"{prefix}.depth={depth.value}: must be in [0, {QOS_DEPTH_MAX}]")
    try:
        yield
    except (AssertionError, AttributeError, TypeError):
        given = node.get_parameters_by_prefix(prefix)
        untyped = [f"{prefix}.{name}" for name, p in given.items() if p.type_ == Parameter.Type.NOT_SET]
        if untyped:
            raise InvalidQosOverridesError(f"{', '.join(untyped)}: no value (an empty list?)") from None
        depth = given.get("depth")
        if depth is not None and depth.type_ == Parameter.Type.INTEGER and not 0 <= depth.value <= QOS_DEPTH_MAX:
            raise InvalidQosOverridesError(f"{prefix}.depth={depth.value}: must be in [0, {QOS_DEPTH_MAX}]") from None
        raise
