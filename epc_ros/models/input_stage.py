"""The input stage in front of a model: the duty commands as the valves act on them.

A model with valve dead-times (``dead_times``: M1/M2 with ``td_*``, M0 with slow-armature
faults) gets its commands delayed by a :class:`~epc_ros.models.deadtime.CommandDelay`; one
with valve coils (``valve_coils``: M1/M2 with ``valve_coils = 1``) opened and shut by a
:class:`~epc_ros.models.valve_coil.ValveCoils`; one with neither acts on the commands at
once (no stage). The stepper records each command with ``command(t, u)`` and integrates
span by span (``span``), the inputs ``effective`` held over each: the model's kernels never
see the stage.
"""

from __future__ import annotations

import numpy as np

from .base import Model
from .deadtime import CommandDelay
from .valve_coil import ValveCoils

NO_DEAD_TIMES = ((0.0,) * 4, (0.0,) * 4)


def input_stage(model: Model, stage: CommandDelay | None, commanded: np.ndarray) -> CommandDelay | None:
    """The input stage ``model`` needs (None: none), carrying over ``stage`` (the one in
    front of the model it replaces, or None), whose pending commands stay pending.

    ``commanded``: the duty commands of the last call; a new plain delay starts with the
    valves where they were commanded (a swap mid-run)."""
    td = getattr(model, "dead_times", None)
    coil = getattr(model, "valve_coils", None)
    if td is None and coil is None:
        return None
    on, off = td if td is not None else NO_DEAD_TIMES
    if coil is None:
        if type(stage) is not CommandDelay:
            stage = CommandDelay(on, off)
            stage.commanded = [float(v) for v in commanded]
            stage.effective = commanded.copy()
    elif not isinstance(stage, ValveCoils):
        stage = ValveCoils(coil, on, off)
    else:
        stage.set_coils(coil)
    stage.set_dead_times(on, off)
    return stage
