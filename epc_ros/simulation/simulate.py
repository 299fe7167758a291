"""Offline simulation of a model over a duty schedule."""

from __future__ import annotations

import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..models import make_model
from ..models.base import Model
from ..models.parameters import Disturbances, ParameterError, Parameters, non_default, split_overrides, symbols
from ..trace import Trace
from .schedule import DutySchedule
from .solver import Stepper


def conditions_of(model: Model) -> dict[str, str]:
    """The conditions a run of ``model`` was made under, as bag ``custom_data`` strings."""
    out = {"model": model.name}
    for name in ("U_sup", "p_sup", "T_sup", "p_amb", "T_amb"):
        out[name] = repr(float(getattr(model.d, name)))
    out.update({k: repr(v) for k, v in non_default(model.p).items()})
    return out


def overrides_from_conditions(conditions: Mapping[str, str]) -> dict[str, float]:
    """The disturbance and parameter values in ``conditions`` (inverse of
    :func:`conditions_of`); other keys (model, manoeuvre, state_names ...) are skipped."""
    known = set(symbols(Parameters)) | set(symbols(Disturbances))
    out: dict[str, float] = {}
    for k, v in conditions.items():
        if k in known:
            try:
                out[k] = float(v)
            except (TypeError, ValueError):
                raise ParameterError(f"{k}: expected a number in the recorded conditions, got {v!r}") from None
    return out


def simulate(
    model: Model,
    schedule: DutySchedule,
    t_end: float | None = None,
    *,
    dt_out: float = 1e-3,
    rtol: float = 1e-4,
    h_max: float = 5e-3,
    x0: np.ndarray | None = None,
) -> Trace:
    """Simulate ``model`` under ``schedule`` from 0 to ``t_end`` (default: last row).

    Outputs on the grid ``0, dt_out, ...`` (dense output of the solver, no step-size
    coupling to the grid); schedule rows are hit exactly as step boundaries.
    """
    t_end = schedule.t_end if t_end is None else float(t_end)
    if not t_end > 0.0:
        raise ValueError(f"t_end must be > 0, got {t_end!r}")
    if not dt_out > 0.0:
        raise ValueError(f"dt_out must be > 0, got {dt_out!r}")
    n_out = int(np.floor(t_end / dt_out + 1e-9)) + 1
    t_grid = np.arange(n_out) * dt_out
    states = np.empty((n_out, len(model.state_names)))
    stepper = Stepper(model, x0, rtol=rtol, h_max=h_max)
    states[0] = stepper.x
    k = 1
    start = time.perf_counter()
    for _, b, u in schedule.segments(t_end):
        k = stepper.run(b, u, t_grid, k, states)  # compiled: steps and dense output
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
