"""The ECU's task per plant sample: the supervisor's monitors, then the position law or the
reaction that overrides it. Pure Python, no ROS: the controller node runs it on the graph,
:func:`~epc_ros.control.closed_loop.run_closed_loop` (``ecu=``) offline, so both decide alike.

Times: ``now`` [s] is the supervisor's clock (the node's monotonic clock in real time, the
step time in lockstep and offline), ``t`` [s] the law's sample time.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .dtc import EventMemory
from .supervisor import Duty, EcuSupervisor, dtc_text

if TYPE_CHECKING:
    from ..control.controller import PositionController


class EcuTask:
    """``controller`` (a PositionController) under ``supervisor``; ``started``: the law has
    been reset already (else it is reset from the first sample)."""

    def __init__(self, controller: PositionController, supervisor: EcuSupervisor, *, started: bool = False) -> None:
        self.controller = controller
        self.supervisor = supervisor
        self.started = started
        self.received: float | None = None
        """The last set-point received [m]."""
        self.x_ref: float | None = None
        """The set-point the law tracked at the last step [m] (a fallback after a timeout)."""
        self.law_ran = False
        """The last step ran the law (no override)."""
        self.reacting = False
        """The last output was the ECU's reaction, not the law's on the received set-point: an
        override, a fallback set-point or duty cycles the supervisor changed."""

    def replace_controller(self, controller: PositionController) -> None:
        """A new law (new parameters): reset from the next sample."""
        self.controller = controller
        self.started = False

    def setpoint(self, now: float, x_ref: float) -> None:
        """A set-point ``x_ref`` [m] arrived at ``now``."""
        self.supervisor.setpoint(now, x_ref)
        self.received = x_ref

    def step(self, now: float, t: float, p_ch: float, x_pst: float,
             x_ahead: float | None = None) -> Duty:
        """A plant sample (p_ch [Pa], x_pst [m]) at ``now``: the duty cycles (sl, bl, se, be) to
        send. ``x_ahead``: the set-point preview [m] (None: the law takes none)."""
        sup = self.supervisor
        sup.sample(now, p_ch, x_pst)
        if sup.take_reset():
            self.started = False
        override = sup.override()
        if override is not None:
            self.reacting, self.law_ran = True, False
            return override
        law = self.controller
        if not self.started:
            law.reset(t, p_ch, x_pst)
            self.started = True
        x_ref = self.x_ref = sup.x_ref(now, x_pst)
        duty_law = law.update(t, p_ch, x_pst, x_ref) if x_ahead is None else law.update(t, p_ch, x_pst, x_ref, x_ahead)
        duty = sup.degraded(duty_law)  # (no override: checked above)
        sup.update(now, duty, law.last)  # what the valves were told: the frozen and flow monitors' expectation
        self.law_ran = True
        self.reacting = (duty != tuple(duty_law.tolist() if isinstance(duty_law, np.ndarray) else duty_law)
                         or (self.received is not None and x_ref != self.received))
        return duty

    def check(self, now: float) -> tuple[float, float, float, float] | None:
        """Between samples (a timer, or a sample that did not come): the timeouts at ``now``;
        the override then in effect, or None."""
        self.supervisor.check(now)
        override = self.supervisor.override()
        if override is not None:
            self.reacting, self.law_ran = True, False
        return override


@dataclass(frozen=True)
class CodeChange:
    """A trouble code's status byte changed: at ``t`` [s], ``code`` (``U0101-87``), ``status``
    (the ISO 14229 byte)."""

    t: float
    code: str
    status: int


class CodeLog:
    """The status changes of ``memory``'s codes, polled once per step (offline: the memory's
    change flag is this log's alone)."""

    def __init__(self, memory: EventMemory) -> None:
        self.memory = memory
        self._last = {name: int(c.status) for name, c in memory.codes.items()}
        self.changes: list[CodeChange] = []

    def poll(self, t: float) -> None:
        """Record the changes since the last poll at ``t`` [s]."""
        if not self.memory.take_changed():
            return
        for name, c in self.memory.codes.items():
            status = int(c.status)
            if status != self._last[name]:
                self._last[name] = status
                self.changes.append(CodeChange(t, dtc_text(c.spec.number), status))
