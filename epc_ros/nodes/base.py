"""The base of every EPC node: config dataclasses as ROS parameters (declared, validated as a
whole on set, applied after), EPC topics with namespace-relative names and QoS overrides,
and the hooks :func:`epc_ros.nodes.process.run` calls (``done``, ``finish``, real-time request)."""

from __future__ import annotations

import dataclasses
import math
import re
import time
from collections.abc import Callable, Sequence
from typing import Any

from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterUninitializedException,
)
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rclpy.subscription import Subscription

from .. import topics
from ..schema import C, ParameterError, bounds, build, default_of, refusal
from .config import RealtimeConfig, descriptor
from .qos import OVERRIDABLE, QOS, checked_overrides
from .rclpy_compat import RCLError, copy_qos


class PublishGuard:
    """Publishes the middleware refuses, counted per topic instead of raised.

    Fast DDS's write can fail (rmw: "cannot publish data") when a reliable reader lags far
    behind or a shared-memory port is full. Raised, it would end the plant's stepping thread or
    the controller's executor over one lost sample; a real ECU keeps its task running. The
    first refusal of a topic is logged at once, later ones every ``every`` [s] with the count;
    :meth:`summary` is in the node's shutdown line.
    """

    def __init__(self, logger: Any, every: float = 10.0) -> None:
        self._logger, self._every = logger, every
        self.refused: dict[str, int] = {}
        self._logged: dict[str, float] = {}

    def guard(self, pub: Any) -> None:
        """Replace ``pub.publish`` by one that counts an RCLError and returns."""
        publish, topic = pub.publish, pub.topic_name

        def guarded(msg: Any) -> None:
            try:
                publish(msg)
            except RCLError as exc:
                self.refused_one(topic, exc)

        pub.publish = guarded

    def refused_one(self, topic: str, exc: Exception) -> None:
        n = self.refused[topic] = self.refused.get(topic, 0) + 1
        now = time.monotonic()
        if now - self._logged.get(topic, -math.inf) >= self._every:
            self._logged[topic] = now
            self._logger.warning(f"{topic}: {n} publish(es) refused by the middleware so far, "
                                 f"the node goes on (last: {str(exc).split(', at ')[0]})")

    def summary(self) -> str:
        """``refused publishes: /epc/state 3`` or "" when none was."""
        return ("refused publishes: " + ", ".join(f"{t} {n}" for t, n in self.refused.items())) if self.refused else ""


class StoppableNode(Node):
    """A node that can ask :func:`~epc_ros.nodes.process.run` to stop (``self.done = True``) and finalise
    (``finish``); declares its parameters from config dataclasses (:meth:`declare_config`),
    validates changes in the set-parameters callback and applies them after it
    (:meth:`apply_config`); creates EPC topics with namespace-relative names and QoS overrides."""

    done: bool = False
    exit_status: int = 0  # what run() returns once this node is done (e.g. 3: start timeout)
    local_delivery: Any = None
    """The in-process delivery of a composed process (:class:`epc_ros.nodes.intra.LocalDelivery`), if any."""

    def declare_config(self, cls: type[C], defaults: C | None = None) -> C:
        """Declare a parameter per field of ``cls`` (defaults from ``defaults`` or ``cls()``);
        the validated values as a ``cls``. Changes to non-read-only fields later pass
        ``cls`` validation in the set-parameters callback, then reach :meth:`apply_config`."""
        if not hasattr(self, "_configs"):
            self._configs: dict[type, Any] = {}
            self.add_on_set_parameters_callback(self._validate_parameters)
            self.add_post_set_parameters_callback(self._apply_parameters)
        values = {}
        for f in dataclasses.fields(cls):
            value = getattr(defaults, f.name) if defaults is not None else default_of(f)
            value = list(value) if isinstance(value, tuple) else value
            try:
                self.declare_parameter(f.name, value, descriptor(f, value))
            except InvalidParameterTypeException as exc:
                got = re.search(r"to '(.*)' of type '(\w+)', expecting type '(\w+)'", str(exc))
                raise ParameterError(f"{f.name}={got[1]}: expected {got[3].lower()}, got {got[2].lower()}" if got
                                     else str(exc)) from None
            except InvalidParameterValueException as exc:
                got = re.search(r"Invalid parameter value \((.*?)\) for", str(exc))
                raise ParameterError(refusal(f, got[1] if got else "?") if bounds(f) else str(exc)) from None
            try:
                values[f.name] = self.get_parameter(f.name).value
            except ParameterUninitializedException:  # ROS gives an empty list no type
                raise ParameterError(f"{f.name}: no value (an empty list?)") from None
        config = build(cls, values)
        self._configs[cls] = config
        return config

    @property
    def configs(self) -> dict[type, Any]:
        """The node's current configs by class (what its parameters hold, validated)."""
        return dict(getattr(self, "_configs", {}))

    def set_parameters_atomically(self, parameter_list: list[Parameter]) -> SetParametersResult:
        """rclpy's, with its reason for a value of the wrong type (what the parameter services
        answer) naming the parameter: ``U_sup='high': expected double, got string``."""
        result = super().set_parameters_atomically(parameter_list)
        if not result.successful and result.reason.startswith("Wrong parameter type"):
            wrong = [(p, self.get_parameter(p.name).type_) for p in parameter_list if self.has_parameter(p.name)]
            result.reason = "; ".join(f"{p.name}={p.value!r}: expected {t.name.lower()}, got {p.type_.name.lower()}"
                                      for p, t in wrong if p.type_ != t) or result.reason
        return result

    def _updates(self, params: Sequence[Parameter]) -> dict[type, dict[str, Any]]:
        out: dict[type, dict[str, Any]] = {}
        for cls in getattr(self, "_configs", {}):
            names = {f.name for f in dataclasses.fields(cls)}
            mine = {p.name: p.value for p in params if p.name in names}
            if mine:
                out[cls] = mine
        return out

    def _validate_parameters(self, params: Sequence[Parameter]) -> SetParametersResult:
        for cls, values in self._updates(params).items():
            try:
                self.check_config(build(cls, values, self._configs[cls]))
            except (ParameterError, ValueError, TypeError, ArithmeticError) as exc:
                return SetParametersResult(successful=False, reason=str(exc) or type(exc).__name__)
        return SetParametersResult(successful=True)

    def check_config(self, config: Any) -> None:
        """Refuse (raise ParameterError) a config whose fields each pass their ranges but that as a
        whole gives nothing that works (override; called before a change is accepted)."""

    def _apply_parameters(self, params: Sequence[Parameter]) -> None:
        for cls, values in self._updates(params).items():
            self._configs[cls] = new = build(cls, values, self._configs[cls])
            self.apply_config(new, set(values))

    def apply_config(self, config: Any, changed: set[str]) -> None:
        """A config whose fields ``changed`` were set while running, validated (override)."""

    def epc_publisher(self, msgtype: type, topic: str, qos: QoSProfile = QOS) -> Any:
        """A publisher of EPC topic ``topic`` (:func:`epc_ros.topics.local` name), QoS overridable."""
        with checked_overrides(self, topic, "publisher"):
            return self.create_publisher(msgtype, topics.local(topic), copy_qos(qos),
                                         qos_overriding_options=OVERRIDABLE)

    def epc_subscription(self, msgtype: type, topic: str, callback: Callable[[Any], None],
                         qos: QoSProfile = QOS, *, raw: bool = False) -> Any:
        """A subscription of EPC topic ``topic`` (:func:`epc_ros.topics.local` name), QoS overridable;
        ``raw``: the callback gets the serialised bytes (:mod:`epc_ros.io.cdr` reads them)."""
        with checked_overrides(self, topic, "subscription"):
            return self.create_subscription(msgtype, topics.local(topic), callback, copy_qos(qos),
                                            qos_overriding_options=OVERRIDABLE, raw=raw)

    def create_publisher(self, *args: Any, **kwargs: Any) -> Any:
        """rclpy's, whose ``publish`` counts what the middleware refuses (:class:`PublishGuard`)
        instead of raising; in a composed process also a publisher of its in-process delivery."""
        pub = super().create_publisher(*args, **kwargs)
        self.publish_guard.guard(pub)
        if self.local_delivery is not None:
            self.local_delivery.add_publisher(pub)
        return pub

    def create_subscription(self, *args: Any, **kwargs: Any) -> Any:
        """rclpy's; in a composed process also a subscription of its in-process delivery."""
        sub = super().create_subscription(*args, **kwargs)
        if self.local_delivery is not None:
            self.local_delivery.add_subscription(sub)
        return sub

    def destroy_subscription(self, subscription: Subscription) -> bool:
        """rclpy's; in a composed process its in-process delivery stops first."""
        if self.local_delivery is not None:
            self.local_delivery.remove_subscription(subscription)
        return super().destroy_subscription(subscription)

    @property
    def publish_guard(self) -> PublishGuard:
        """The count of this node's refused publishes (created with the first publisher)."""
        if "_publish_guard" not in self.__dict__:
            self._publish_guard = PublishGuard(self.get_logger())
        return self._publish_guard

    def finish(self) -> None:
        """Called once after spinning ends, with the context still valid (override)."""

    def realtime_request(self) -> RealtimeConfig | None:
        """The real-time scheduling this node asks of its process (wall-clock nodes), or None."""
        return None
