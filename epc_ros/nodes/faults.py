"""The plant's fault injection on the graph (docs/faults.md, "On the graph"): a thin adapter
over :class:`~epc_ros.faults.FaultedPlant`.

- ``faults.<id>.active`` (bool, one per fault of the scenario, settable): a set is
  ``engine.command(id, value, t)`` with ``t`` the plant's simulated time then; it is in effect
  at the next plant step. A trigger or duration that changes a fault's state is mirrored into
  the parameter (without commanding it again). A name for an id the scenario lacks is
  undeclared: rclpy refuses it; as a start-up override it is a FaultError (exit 2).
- ``/epc/fault_events`` (diagnostic_msgs/DiagnosticStatus, reliable, transient local, depth
  100): one message per change, published from the step that applied it.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable, Sequence

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .. import topics
from ..faults import FaultedPlant, FaultError, FaultEvent, Scenario
from ..faults.engine import ACTIVE, ARMED
from .base import StoppableNode
from .rclpy_compat import parameter_overrides

QOS = QoSProfile(depth=100, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Reliable, the last 100 events kept for a late-joining reader (the evaluator)."""
MIRROR_PERIOD = 0.02
"""[s] between two mirrorings of trigger-made changes into the parameters (executor thread)."""
PREFIX = "faults."
OK, WARN = b"\x00", b"\x01"


def parameter_name(fault_id: str) -> str:
    return f"{PREFIX}{fault_id}.active"


def event_status(event: FaultEvent, scenario: Scenario, node_name: str) -> DiagnosticStatus:
    """One event as a DiagnosticStatus: ``epc_plant/fault/<id>``, WARN while active, message its
    state; values id, kind, target, state, t_command, t_step [s] and the fault's parameters."""
    values = [("id", event.id), ("kind", event.kind), ("target", event.target), ("state", event.state),
              ("t_command", f"{event.t_command:.9f}"), ("t_step", f"{event.t_step:.9f}"),
              *((k, repr(v)) for k, v in scenario.fault(event.id).params.items())]
    return DiagnosticStatus(level=WARN if event.state == ACTIVE else OK, name=f"{node_name}/fault/{event.id}",
                            message=event.state, hardware_id=node_name,
                            values=[KeyValue(key=k, value=v) for k, v in values])


def check_overrides(node: StoppableNode, scenario: Scenario | None) -> None:
    """FaultError for a start-up override ``faults.<id>.active`` naming no fault of ``scenario``."""
    for name in parameter_overrides(node):  # rclpy keeps unused overrides silently
        if name.startswith(PREFIX) and not node.has_parameter(name):
            known = ", ".join(parameter_name(f.id) for f in scenario.faults) if scenario else "none: no faults_file"
            raise FaultError(f"{name}: no such fault parameter (known: {known})")


class FaultInjection:
    """The ``faults.<id>.active`` parameters and ``/epc/fault_events`` of a plant node stepping
    ``plant``; ``now()`` the plant's simulated time [s] (a command's time).

    ``latency``: wall seconds from each parameter set to the start of the step that applied it.
    """

    def __init__(self, node: StoppableNode, plant: FaultedPlant, now: Callable[[], float]) -> None:
        self.node, self.plant, self._now = node, plant, now
        self.scenario = scenario = plant.engine.scenario
        self._ids = {parameter_name(f.id): f.id for f in scenario.faults}
        self._name = node.get_name()
        self._pub = node.epc_publisher(DiagnosticStatus, topics.FAULT_EVENTS, QOS)
        self._commanded: dict[tuple[str, float], float] = {}  # (id, t_command) -> wall time of the set
        self._mirror: deque[tuple[str, bool]] = deque()  # from the stepping thread to the executor
        self._mirroring = threading.local()
        self.latency: list[float] = []
        self.n_events = 0
        for f in scenario.faults:
            d = ParameterDescriptor(description=f"fault {f.id} ({f.kind} {f.target}) in effect; set: at the next "
                                    "plant step")
            if node.declare_parameter(parameter_name(f.id), False, d).value:  # a start-up override: at step 0
                plant.engine.command(f.id, True, 0.0)
        node.add_post_set_parameters_callback(self._on_set)  # after declaring: a declaration is no command
        self._timer = node.create_timer(MIRROR_PERIOD, self._mirror_states,
                                        clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _command(self, fault_id: str, active: bool) -> None:
        t = self._now()
        self._commanded[(fault_id, t)] = time.monotonic()
        self.plant.engine.command(fault_id, active, t)

    def _on_set(self, params: Sequence[Parameter]) -> None:
        if getattr(self._mirroring, "on", False):
            return
        for p in params:
            if p.name in self._ids:
                self._command(self._ids[p.name], bool(p.value))

    def begin_step(self, t: float) -> None:
        """Plant step at ``t`` [s]: the changes due (FaultedPlant.begin_step), each published."""
        events = self.plant.begin_step(t)
        if not events:
            return
        wall = time.monotonic()
        for e in events:
            self._pub.publish(event_status(e, self.scenario, self._name))
            self.n_events += 1
            sent = self._commanded.pop((e.id, e.t_command), None)
            if sent is not None:
                self.latency.append(wall - sent)
            elif e.state != ARMED:
                self._mirror.append((e.id, e.state == ACTIVE))

    def _mirror_states(self) -> None:
        """Trigger- and duration-made changes into ``faults.<id>.active`` (not commanded again)."""
        if not self._mirror:
            return
        params = []
        while self._mirror:
            fid, active = self._mirror.popleft()
            params.append(Parameter(parameter_name(fid), value=active))
        self._mirroring.on = True
        try:
            self.node.set_parameters(params)
        finally:
            self._mirroring.on = False

    def active_ids(self) -> tuple[str, ...]:
        """The ids in effect, in the order they took effect."""
        return tuple(f.id for f in self.plant.engine.active)
