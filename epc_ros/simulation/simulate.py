"""Offline simulation of a model over a duty schedule."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from ..io.conditions import encode_conditions, overrides_from_conditions
from ..models import make_model
from ..models.base import Model
from ..models.parameters import DISTURBANCES, non_default, split_overrides
from ..trace import Trace
from .schedule import DutySchedule
from .solver import Stepper


def conditions_of(model: Model) -> dict[str, str]:
    """The conditions a run of ``model`` was made under, as bag ``custom_data`` strings:
    its name, the disturbances and the parameters that differ from the defaults."""
    d = {name: getattr(model.d, name) for name in DISTURBANCES}
    return encode_conditions({"model": model.name, **d, **non_default(model.p)})


MAX_T_END = 3600.0
"""Longest offline run [s] (1 h of actuator time)."""

MAX_SAMPLES = 1_000_001
"""Most output samples of one run (t_end / dt_out + 1): about 130 MB of M0 states."""

MIN_DT_OUT = 1e-6
"""Shortest output interval [s]."""

CHUNK_S = 10.0
"""Longest stretch [s] of one duty segment integrated in one compiled call: between two
chunks, progress is reported and signals are handled. Shorter segments are not split."""


def check_horizon(t_end: float, dt_out: float, names: tuple[str, str] = ("t_end", "dt_out")) -> int:
    """Number of output samples of a run to ``t_end`` every ``dt_out`` [s]; raises
    ValueError naming ``names`` unless 0 < t_end <= MAX_T_END, MIN_DT_OUT <= dt_out <= t_end
    and the samples stay within MAX_SAMPLES."""
    t_name, dt_name = names
    if not (math.isfinite(t_end) and 0.0 < t_end <= MAX_T_END):
        raise ValueError(f"{t_name}={t_end!r} s is outside (0, {MAX_T_END:g}] s")
    if not (math.isfinite(dt_out) and MIN_DT_OUT <= dt_out <= t_end):
        raise ValueError(f"{dt_name}={dt_out!r} s is outside [{MIN_DT_OUT:g} s, {t_name}={t_end:g} s]")
    n_out = int(np.floor(t_end / dt_out + 1e-9)) + 1
    if n_out > MAX_SAMPLES:
        raise ValueError(
            f"{t_name}={t_end:g} s every {dt_name}={dt_out:g} s gives {n_out} samples, more than"
            f" {MAX_SAMPLES}: raise {dt_name} to at least {t_end / (MAX_SAMPLES - 1):.3g} s"
        )
    return n_out


def simulate(
    model: Model,
    schedule: DutySchedule,
    t_end: float | None = None,
    *,
    dt_out: float = 1e-3,
    rtol: float = 1e-4,
    h_max: float = 5e-3,
    x0: np.ndarray | None = None,
    progress: Callable[[float], None] | None = None,
) -> Trace:
    """Simulate ``model`` under ``schedule`` from 0 to ``t_end`` (default: last row).

    Outputs on the grid ``0, dt_out, ...`` (dense output of the solver, no step-size
    coupling to the grid); schedule rows are hit exactly as step boundaries. The run's
    size is bounded by :func:`check_horizon`. ``progress`` is called with the time
    reached [s] after each segment or chunk (:data:`CHUNK_S`).
    """
    t_end = schedule.t_end if t_end is None else float(t_end)
    n_out = check_horizon(t_end, dt_out)
    t_grid = np.arange(n_out) * dt_out
    states = np.empty((n_out, len(model.state_names)))
    stepper = Stepper(model, x0, rtol=rtol, h_max=h_max)
    states[0] = stepper.x
    k = 1
    start = time.perf_counter()
    for a, b, u in schedule.segments(t_end):
        n_chunks = max(1, math.ceil((b - a) / CHUNK_S))
        for j in range(1, n_chunks + 1):
            t_stop = b if j == n_chunks else a + j * CHUNK_S
            k = stepper.run(t_stop, u, t_grid, k, states)  # compiled: steps and dense output
            if progress is not None:
                progress(t_stop)
    wall = time.perf_counter() - start
    index = getattr(model, "output_index", None)
    if index is not None:
        outputs = states[:, list(index)]
    else:
        outputs = np.array([model.outputs(x) for x in states]) if n_out else np.zeros((0, 2))
    return Trace(
        t=t_grid,
        p_ch=outputs[:, 0],
        x_pst=outputs[:, 1],
        duty=schedule.sample(t_grid),
        states=states,
        state_names=tuple(model.state_names),
        model=model.name,
        conditions=conditions_of(model),
        wall_time=wall,
        solver_stats={"steps": stepper.n_steps, "rejected": stepper.n_rejected, "events": stepper.n_events},
    )


def simulate_named(model: str, schedule: DutySchedule, overrides: Mapping[str, float] | None = None,
                   t_end: float | None = None, **options: Any) -> Trace:
    """Simulate model ``model`` (M0, M1, M2) with ``overrides`` (disturbance or parameter
    symbol -> value) applied to the defaults; ``options`` go to :func:`simulate`."""
    p, d = split_overrides(overrides or {})
    return simulate(make_model(model, p, d), schedule, t_end, **options)


def resimulate(reference: Trace, model: str, overrides: Mapping[str, float] | None = None,
               **options: float) -> Trace:
    """``model`` driven like ``reference``: its duty cycles (from t = 0, the alignment
    point), its conditions (bag custom_data) with ``overrides`` on top, its span and,
    unless given, its sample interval."""
    keep = reference.t >= -1e-12
    t = reference.t[keep]
    if t.size < 2:
        raise ValueError("the reference has fewer than two samples from t = 0 on")
    schedule = DutySchedule.from_samples(t, reference.duty[keep])
    options.setdefault("dt_out", float(np.median(np.diff(t))))
    merged = {**overrides_from_conditions(reference.conditions), **(overrides or {})}
    return simulate_named(model, schedule, merged, float(t[-1]), **options)
