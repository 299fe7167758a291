"""The fault engine: which faults of a scenario are in effect at each plant step.

ROS-free and clock-free: the caller (the offline tools, the plant node) calls
:meth:`FaultEngine.begin_step` once per plant step with the step time t_k [s] and the true
plant signals there, before it publishes that step's outputs and integrates on to
t_(k+1). Timing semantics (docs/faults.md):

- a time trigger ``at`` fires at the first step with ``t_k >= at`` (to T_EPS): with ``at``
  on the step grid, exactly its step;
- a level trigger fires at the first step whose true signals satisfy it;
- a command (:meth:`command`) acts at the next step after it;
- a fault in effect from step t_on is cleared at the first step with ``t_k >= t_on +
  duration`` (a spike without duration: the next step), or by a command;
- in effect at step k means: that step's published sample is faulted, and the plant is
  integrated from t_k with the fault.

Each change is a :class:`FaultEvent` (armed, active, cleared) with the time it was
commanded (trigger time, command time) and the step time it took effect.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass

from ..models.faults import NOMINAL, ModelFaults
from ..models.parameters import VALVES
from .scenario import Fault, FaultError, Scenario
from .sensors import SensorChannel

T_EPS = 1e-9
"""A time trigger or a clearing due within T_EPS [s] after a step time is due at that step."""

ARMED, ACTIVE, CLEARED = "armed", "active", "cleared"


@dataclass(frozen=True)
class FaultEvent:
    """A fault's change of state: ``t_command`` when it was commanded or triggered [s],
    ``t_step`` the step time it took effect [s]."""

    id: str
    kind: str
    target: str
    state: str
    t_command: float
    t_step: float

    def describe(self) -> str:
        return (f"fault {self.id} ({self.kind} {self.target}) {self.state} at step t={self.t_step:.6f} s"
                f" (commanded {self.t_command:.6f} s)")


class FaultEngine:
    """The faults of ``scenario`` on a plant stepped every ``dt`` [s] (see the module docstring)."""

    def __init__(self, scenario: Scenario, dt: float) -> None:
        if not (math.isfinite(dt) and dt > 0.0):
            raise FaultError(f"dt={dt!r} s: the plant step must be > 0")
        self.scenario = scenario
        self.dt = float(dt)
        self._by_id = {f.id: f for f in scenario.faults}
        self.state = {f.id: ARMED for f in scenario.faults}
        self.t_on: dict[str, float] = {}
        self._order: list[str] = []  # ids in effect, in the order they took effect
        self._commands: deque[tuple[str, bool, float]] = deque()  # (appended from any thread)
        self._started = False
        self.events: list[FaultEvent] = []
        self.channels = {s: SensorChannel(s, scenario, dt) for s in ("p_ch", "x_pst")}

    # ------------------------------------------------------------------ commands
    def command(self, fault_id: str, active: bool, t: float) -> None:
        """Activate (``active``) or clear fault ``fault_id`` at the next step; commanded at
        ``t`` [s]. FaultError for an unknown id. Safe to call from another thread than the
        one stepping (a parameter callback)."""
        self.scenario.fault(fault_id)
        self._commands.append((fault_id, bool(active), float(t)))

    # ------------------------------------------------------------------ stepping
    def begin_step(self, t: float, signals: Mapping[str, float]) -> list[FaultEvent]:
        """Apply the changes due at step time ``t`` [s] given the true plant ``signals``
        (x_pst, p_ch, v_pst); returns this step's events."""
        new: list[FaultEvent] = []
        if not self._started:
            self._started = True
            new += [self._event(f, ARMED, t, t) for f in self.scenario.faults]
        for f in self.scenario.faults:
            if self.state[f.id] == ACTIVE and self._due_to_clear(f, t):
                new.append(self._set(f, CLEARED, self.t_on[f.id] + self._duration(f), t))
        while self._commands:
            fid, active, t_cmd = self._commands.popleft()
            f = self._by_id[fid]
            if active and self.state[fid] != ACTIVE:
                new.append(self._set(f, ACTIVE, t_cmd, t))
            elif not active and self.state[fid] != CLEARED:
                new.append(self._set(f, CLEARED, t_cmd, t))
        for f in self.scenario.faults:
            if self.state[f.id] != ARMED or f.id in self.t_on:
                continue  # a trigger fires once
            trig = f.trigger
            if trig.at is not None and t >= trig.at - T_EPS:
                new.append(self._set(f, ACTIVE, trig.at, t))
            elif trig.signal is not None and trig.holds(signals):
                new.append(self._set(f, ACTIVE, t, t))
        self.events += new
        return new

    def _duration(self, f: Fault) -> float:
        if f.duration is not None:
            return f.duration
        return self.dt if f.kind == "spike" else math.inf

    def _due_to_clear(self, f: Fault, t: float) -> bool:
        return t >= self.t_on[f.id] + self._duration(f) - T_EPS

    def _event(self, f: Fault, state: str, t_command: float, t_step: float) -> FaultEvent:
        return FaultEvent(f.id, f.kind, f.target, state, t_command, t_step)

    def _set(self, f: Fault, state: str, t_command: float, t: float) -> FaultEvent:
        self.state[f.id] = state
        if state == ACTIVE:
            self.t_on[f.id] = t
            self._order.append(f.id)
            if f.kind == "stuck":
                self.channels[f.target].onset(f.id)
        elif f.id in self._order:
            self._order.remove(f.id)
        return self._event(f, state, t_command, t)

    # ------------------------------------------------------------------ what is in effect
    @property
    def active(self) -> list[Fault]:
        """The faults in effect, in the order they took effect."""
        return [self._by_id[fid] for fid in self._order]

    def model_faults(self, t: float, p_sup: float, p_amb: float) -> ModelFaults:
        """The physical faults in effect at step ``t`` [s] for the nominal supply ``p_sup``
        and ambient ``p_amb`` [Pa]: area factors multiply, stuck closed is factor 0, stuck
        open wins over it, extra delays and leak areas add, a lost supply wins over a
        pressure fault, the latest pressure fault over earlier ones."""
        factor, closed, stuck_open = [1.0] * 4, [False] * 4, [False] * 4
        on, off = [0.0] * 4, [0.0] * 4
        A_leak, supply, lost = 0.0, None, False
        for f in self.active:
            if f.target in VALVES:
                j = VALVES.index(f.target)
                if f.kind == "stuck_closed":
                    closed[j] = True
                elif f.kind == "area_factor":
                    factor[j] *= f.params["factor"]
                elif f.kind == "stuck_open":
                    stuck_open[j] = True
                elif f.kind == "slow_armature":
                    on[j] += f.params["extra_on"]
                    off[j] += f.params["extra_off"]
            elif f.kind == "leak":
                A_leak += f.params["area"]
            elif f.kind == "supply_lost":
                lost = True
            elif f.kind == "supply_pressure":
                ramp = f.params["ramp"]
                share = 1.0 if ramp == 0.0 else min(1.0, (t - self.t_on[f.id]) / ramp)
                supply = p_sup + (f.params["p_sup"] - p_sup) * share
        factor = [0.0 if c and not s else k for k, c, s in zip(factor, closed, stuck_open)]
        mf = ModelFaults(tuple(factor), tuple(stuck_open), tuple(on), tuple(off), A_leak,  # type: ignore[arg-type]
                         p_amb if lost else supply)
        return NOMINAL if mf == NOMINAL else mf

    def coil_open(self) -> tuple[bool, bool, bool, bool]:
        """Per valve whether its coil circuit is open."""
        on = {f.target for f in self.active if f.kind == "coil_open"}
        return tuple(v in on for v in VALVES)  # type: ignore[return-value]

    def publish(self, signal: str, value: float) -> float | None:
        """The published value of ``signal`` at this step (None: dropped)."""
        ch = self.channels[signal]
        return ch.publish(value, [f.id for f in self.active if f.target == signal])
