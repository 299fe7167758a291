"""A model stepped on a fixed grid with a fault scenario: the fault stage between the duty
inputs and the model and between the model and the published outputs.

The offline tools use it per step as the plant node does (docs/faults.md):

1. ``advance_to(t_k, u)``: integrate to the step time with the duty cycles held (through
   the input stage: an open coil's command is 0);
2. ``begin_step(t_k)``: triggers and clearings due at t_k, evaluated on the true state;
   the physical faults then in effect go into the model (a new model for the stepper when
   they change; an M0 valve whose coil opens loses its current at once);
3. ``publish()``: the step's published (p_ch, x_pst) through the sensor stage (None: dropped).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..models.base import Model
from ..models.faults import NOMINAL, ModelFaults
from ..models.parameters import VALVES
from ..simulation.solver import Stepper
from .engine import T_EPS, FaultEngine, FaultEvent
from .scenario import Command, Scenario


def with_faults(model: Model, faults: ModelFaults) -> Model:
    """``model`` (M0, M1, M2) with the physical ``faults`` in effect instead of its own."""
    return type(model)(model.p, model.d, faults=None if faults == NOMINAL else faults)  # type: ignore[call-arg]


class FaultedPlant:
    """``model`` under ``scenario``, stepped every ``dt`` [s]; ``stepper_options`` go to the Stepper.

    ``commands``: scheduled commands (offline stand-ins for the node's ``faults.<id>.active``),
    each delivered at the first step at or after its time.
    """

    def __init__(self, model: Model, scenario: Scenario, dt: float, x0: np.ndarray | None = None,
                 commands: Sequence[Command] = (), **stepper_options: float) -> None:
        self.base = model
        self.engine = FaultEngine(scenario, dt)
        self._commands = sorted(commands, key=lambda c: c.t)
        self.stepper = Stepper(model, x0, **stepper_options)
        self.model_faults: ModelFaults = NOMINAL
        self._coil_open = (False, False, False, False)
        self._names = list(model.state_names)
        self._signal_index = [(n, self._names.index(n)) for n in ("x_pst", "p_ch", "v_pst")]
        self._varying = False  # a supply ramp in effect: the model faults change without an event

    @property
    def t(self) -> float:
        return self.stepper.t

    @property
    def x(self) -> np.ndarray:
        return self.stepper.x

    def signals(self) -> dict[str, float]:
        """The true plant signals a level trigger watches: x_pst [m], p_ch [Pa], v_pst [m/s]."""
        x = self.stepper.x
        return {n: float(x[i]) for n, i in self._signal_index}

    def set_model(self, model: Model) -> None:
        """A new nominal model (e.g. other disturbances); the faults in effect stay."""
        self.base = model
        self.stepper.model = with_faults(model, self.model_faults)

    def inputs(self, u) -> np.ndarray:
        """Duty cycles ``u`` through the input stage (an open coil's command is 0)."""
        out = np.array(u, dtype=float)
        for j, is_open in enumerate(self._coil_open):
            if is_open:
                out[j] = 0.0
        return out

    def advance_to(self, t: float, u, **options: int) -> np.ndarray:
        """Integrate to ``t`` [s] with duty cycles ``u`` held (``options``: the Stepper's, e.g.
        ``max_steps``); the state there."""
        return self.stepper.advance_to(t, self.inputs(u), **options)

    def begin_step(self, t: float | None = None) -> list[FaultEvent]:
        """The fault changes due at step time ``t`` (default: the stepper's time) and their events."""
        t = self.stepper.t if t is None else float(t)
        while self._commands and self._commands[0].t <= t + T_EPS:
            c = self._commands.pop(0)
            self.engine.command(c.id, c.active, c.t)
        events = self.engine.begin_step(t, self.signals())
        if not events and not self._varying:
            return events  # what is in effect has not changed
        self._varying = any(f.kind == "supply_pressure" and f.params["ramp"] > 0.0 for f in self.engine.active)
        d = self.base.d
        mf = self.engine.model_faults(t, d.p_sup, d.p_amb)
        if mf != self.model_faults:
            self.model_faults = mf
            self.stepper.model = with_faults(self.base, mf)
        coil = self.engine.coil_open()
        currents = [f"i_{v}" in self._names for v in VALVES]
        if coil != self._coil_open and all(currents):  # M0: an open coil carries no current
            x = self.stepper.x
            for v, now, before in zip(VALVES, coil, self._coil_open):
                if now and not before:
                    x[self._names.index(f"i_{v}")] = 0.0
            self.stepper.x = x
        self._coil_open = coil
        return events

    def publish(self) -> tuple[float | None, float | None]:
        """This step's published (p_ch [Pa], x_pst [m]); None for a dropped sample."""
        s = self.signals()
        return self.engine.publish("p_ch", s["p_ch"]), self.engine.publish("x_pst", s["x_pst"])
