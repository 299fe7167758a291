"""The one place that uses rclpy internals (Jazzy's rclpy 7 and Kilted's rclpy 9 alike).

- :class:`RawSubscription`: a subscription that no executor serves, taken from by a thread
  of its own (the evaluator's recorder): rclpy's C binding ``Subscription`` and its
  ``take_message(type, raw=True)``, which hands out the CDR bytes with the DDS reception
  time. rclpy's public ``Subscription`` would need an executor and a Python callback per
  message.
- :func:`declare_qos_overrides`: rclpy's ``_declare_qos_parameters``, the QoS override
  parameters (``qos_overrides.<topic>.subscription.*``) that ``create_subscription`` declares,
  for such a raw subscription.
- :func:`copy_qos`: a copy of a profile (rclpy's overrides modify the profile they are given).
- :func:`parameter_overrides`: the node's start-up overrides (``-p name:=value``), including
  those for no declared parameter, which rclpy keeps silently (a fault parameter named wrong).
- :func:`takes_message_info`: whether a subscription's callback takes the message info too
  (the in-process delivery must pass one).
- :data:`RCLError`: what a refused ``publish`` raises (rclpy exports it from its C binding only).

test/nodes/test_rclpy_compat.py holds each against the running distribution.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rclpy.qos_overriding_options import QoSOverridingOptions, _declare_qos_parameters
from rclpy.subscription import Subscription
from rclpy.type_support import check_is_valid_msg_type

RCLError: type[Exception] = _rclpy.RCLError
"""The error rclpy raises when rcl or rmw fails a call (``Failed to publish: cannot publish data``)."""


def copy_qos(qos: QoSProfile) -> QoSProfile:
    """A copy of ``qos`` (history, depth, reliability, durability)."""
    return QoSProfile(history=qos.history, depth=qos.depth, reliability=qos.reliability, durability=qos.durability)


def declare_qos_overrides(node: Node, topic: str, qos: QoSProfile, options: QoSOverridingOptions) -> None:
    """Declare ``node``'s QoS override parameters of a subscription on ``topic`` (resolved
    name) and apply them to ``qos`` (modified in place), as ``create_subscription`` does."""
    _declare_qos_parameters(Subscription, node, topic, qos, options)


def parameter_overrides(node: Node) -> Mapping[str, Parameter]:
    """``node``'s start-up parameter overrides by name, declared or not."""
    return node._parameter_overrides


def takes_message_info(sub: Subscription) -> bool:
    """Whether ``sub``'s callback takes (message, message info)."""
    return sub._callback_type is Subscription.CallbackType.WithMessageInfo


class RawSubscription:
    """A subscription of ``node`` on ``name`` (rcl resolves it with the node's namespace and
    remappings) that no executor serves; :meth:`take` from any one thread."""

    def __init__(self, node: Node, msgtype: type, name: str, qos: QoSProfile) -> None:
        check_is_valid_msg_type(msgtype)
        self._msgtype = msgtype
        with node.handle:
            # the 4 arguments of Jazzy's rclpy; Kilted's adds an optional content filter
            self._sub: Any = _rclpy.Subscription(node.handle, msgtype, name, qos.get_c_qos_profile())

    def take(self) -> tuple[bytes, int] | None:
        """The next message: (CDR bytes with the encapsulation header, DDS reception time [ns,
        system clock; 0 if the middleware gives none]), None when there is none."""
        got = self._sub.take_message(self._msgtype, True)
        if got is None:
            return None
        data, info = got
        return data, info["received_timestamp"]

    def destroy(self) -> None:
        """Destroy the subscription (once no take runs)."""
        self._sub.destroy_when_not_in_use()
