"""Offline simulation of a model over a duty schedule with a fault scenario (``epc-sim --faults``).

Unlike :func:`epc_ros.simulation.simulate` (dense output between the schedule's rows), the
plant is stepped on the output grid ``t_k = k dt_out`` as the plant node steps at
``rate_hz = 1 / dt_out``: each step evaluates the triggers on the true state at t_k, then
publishes the sample, then integrates to t_(k+1) (split at schedule rows in between).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..models.base import Model
from ..simulation.schedule import DutySchedule
from ..simulation.simulate import check_horizon, conditions_of
from ..trace import Trace
from .engine import T_EPS, FaultEvent
from .plant import FaultedPlant
from .scenario import Command, FaultError, Scenario, parse_scenario

PROGRESS_STEPS = 1000
"""Steps between two progress reports."""


@dataclass(frozen=True)
class FaultRun:
    """A faulted run: ``trace`` with the *published* p_ch/x_pst (NaN where dropped) and the
    true states; ``p_ch_true``, ``x_pst_true`` the model's outputs; ``events`` in order."""

    trace: Trace
    p_ch_true: np.ndarray
    x_pst_true: np.ndarray
    events: tuple[FaultEvent, ...]


FAULTS_KEY = "faults"
"""The bag custom_data / trace conditions key holding a run's scenario."""


def scenario_condition(scenario: Scenario) -> str:
    """The scenario as one line of JSON (bag custom_data ``faults``)."""
    return json.dumps(scenario.as_dict(), separators=(",", ":"))


def recorded_scenario(conditions: Mapping[str, str], source: str = "") -> Scenario | None:
    """The scenario a run recorded in its conditions (inverse of :func:`scenario_condition`),
    None if it had none; FaultError if the entry is not a valid scenario."""
    text = conditions.get(FAULTS_KEY)
    if text is None:
        return None
    try:
        doc = json.loads(text)
    except ValueError:
        raise FaultError(f"{source}: custom_data faults: not JSON") from None
    return parse_scenario(doc, f"{source}: custom_data faults" if source else "custom_data faults")


def _pieces(schedule: DutySchedule, a: float, b: float) -> list[tuple[float, np.ndarray]]:
    """(end time, duty) of the pieces of [a, b] between schedule rows (rows within T_EPS of
    a grid point count as on it)."""
    rows = [float(r) for r in schedule.t if a + T_EPS < r < b - T_EPS]
    starts = [a, *rows]
    return [(end, schedule.at(start + T_EPS)) for start, end in zip(starts, [*rows, b])]


def simulate_faulted(
    model: Model,
    schedule: DutySchedule,
    scenario: Scenario,
    t_end: float | None = None,
    *,
    dt_out: float = 1e-3,
    x0: np.ndarray | None = None,
    commands: Sequence[Command] = (),
    progress: Callable[[float], None] | None = None,
    **stepper_options: float,
) -> FaultRun:
    """Simulate ``model`` under ``schedule`` with ``scenario`` (and scheduled ``commands``),
    stepped every ``dt_out`` [s]; ``progress`` as for :func:`~epc_ros.simulation.simulate`,
    ``stepper_options`` (rtol, h_max) go to the Stepper."""
    t_end = schedule.t_end if t_end is None else float(t_end)
    n = check_horizon(t_end, dt_out)
    t = np.arange(n) * dt_out
    plant = FaultedPlant(model, scenario, dt_out, x0, commands, **stepper_options)
    states = np.empty((n, len(model.state_names)))
    published = np.full((n, 2), np.nan)
    events: list[FaultEvent] = []
    start = time.perf_counter()
    for k in range(n):
        events += plant.begin_step(float(t[k]))
        states[k] = plant.x
        p, x = plant.publish()
        published[k] = (np.nan if p is None else p, np.nan if x is None else x)
        if k + 1 < n:
            for end, u in _pieces(schedule, float(t[k]), float(t[k + 1])):
                plant.advance_to(end, u)
        if progress is not None and (k % PROGRESS_STEPS == 0 or k + 1 == n):
            progress(float(t[k]))
    wall = time.perf_counter() - start
    io = list(model.output_index)
    st = plant.stepper
    trace = Trace(
        t=t, p_ch=published[:, 0], x_pst=published[:, 1], duty=schedule.sample(t), states=states,
        state_names=tuple(model.state_names), model=model.name,
        conditions={**conditions_of(model), FAULTS_KEY: scenario_condition(scenario)}, wall_time=wall,
        solver_stats={"steps": st.n_steps, "rejected": st.n_rejected, "events": st.n_events},
    )
    return FaultRun(trace, states[:, io[0]].copy(), states[:, io[1]].copy(), tuple(events))

