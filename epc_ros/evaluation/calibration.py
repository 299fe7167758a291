"""Calibration of the lumped effective areas of M1/M2 (assumption A6) against reference traces.

The unknowns are factors on the default areas ``A_eff = alpha pi d^2 / 4``, one per group
of valves: ``"factors"`` fits one load factor (sl, bl) and one exhaust factor (se, be), as
EPC_MODEL.md describes; ``"areas"`` fits all four areas. scipy's ``least_squares``
(trust-region reflective, finite-difference Jacobian) minimises ``sum_j chi_j^2`` over the
calibration references j, on the residuals of :func:`epc_ros.evaluation.residuals_of`
(the normalised output errors of eq. 34 with trapezoidal weights), in log-factor space so
that areas stay positive.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..models.parameters import VALVES, Parameters
from ..simulation.simulate import resimulate
from ..trace import Trace
from .indices import Deviation, deviation_of, residuals_of

GROUPS: dict[str, dict[str, tuple[str, ...]]] = {
    "factors": {"load": ("sl", "bl"), "exhaust": ("se", "be")},
    "areas": {v: (v,) for v in VALVES},
}
"""Calibration modes: group name -> valves whose default area the group's factor scales."""

FIT_RTOL = 1e-5
"""Solver tolerance during the fit: tighter than the default 1e-4, so that the residuals
are smooth enough in the factors for finite differences."""


@dataclass(frozen=True)
class CalibrationResult:
    """A fitted model: factors per group [-], the resulting area overrides [m^2], the
    deviations before/after per reference name (calibration and held-out), the
    calibration references' names and the number of simulations the fit took."""

    model: str
    mode: str
    factors: dict[str, float]
    overrides: dict[str, float]
    calibrated_on: tuple[str, ...]
    before: dict[str, Deviation]
    after: dict[str, Deviation]
    n_simulations: int

    def meta(self) -> dict[str, object]:
        """Provenance for the parameter file (``meta:`` section)."""
        return {
            "model": self.model,
            "mode": self.mode,
            "factors": {k: round(v, 6) for k, v in self.factors.items()},
            "calibrated_on": list(self.calibrated_on),
            "chi_before": {k: round(d.chi, 6) for k, d in self.before.items()},
            "chi_after": {k: round(d.chi, 6) for k, d in self.after.items()},
        }


def area_overrides(factors: Mapping[str, float], mode: str = "factors",
                   p: Parameters | None = None) -> dict[str, float]:
    """``A_eff_<valve>`` overrides [m^2]: each group's factor times the default area."""
    p = p or Parameters()
    out: dict[str, float] = {}
    for group, valves in GROUPS[mode].items():
        for v in valves:
            default = p.alpha * math.pi * p.valve(v, "d") ** 2 / 4.0
            out[f"A_eff_{v}"] = float(factors[group]) * default
    return out


def calibrate(
    model: str,
    references: Mapping[str, Trace],
    *,
    held_out: Mapping[str, Trace] | None = None,
    mode: str = "factors",
    max_nfev: int = 40,
) -> CalibrationResult:
    """Fit the area factors of ``model`` (M1 or M2) to ``references`` (name -> trace
    aligned on its first duty message; conditions from the trace's custom_data) and
    report the deviations before and after on them and on ``held_out``."""
    if mode not in GROUPS:
        raise ValueError(f"unknown calibration mode {mode!r}: expected one of {', '.join(GROUPS)}")
    if not references:
        raise ValueError("calibration needs at least one reference trace")
    groups = list(GROUPS[mode])
    n_sim = 0

    def residual(theta: np.ndarray) -> np.ndarray:
        nonlocal n_sim
        over = area_overrides(dict(zip(groups, np.exp(theta))), mode)
        parts = []
        for ref in references.values():
            n_sim += 1
            parts.append(residuals_of(ref, resimulate(ref, model, over, rtol=FIT_RTOL)))
        return np.concatenate(parts)

    fit = least_squares(residual, np.zeros(len(groups)), method="trf", diff_step=1e-3,
                        x_scale=1.0, xtol=1e-6, ftol=1e-8, max_nfev=max_nfev)
    factors = {g: float(f) for g, f in zip(groups, np.exp(fit.x))}
    overrides = area_overrides(factors, mode)
    everything = {**references, **(held_out or {})}
    before = {name: deviation_of(ref, resimulate(ref, model)) for name, ref in everything.items()}
    after = {name: deviation_of(ref, resimulate(ref, model, overrides)) for name, ref in everything.items()}
    return CalibrationResult(
        model=model, mode=mode, factors=factors, overrides=overrides,
        calibrated_on=tuple(references), before=before, after=after, n_simulations=n_sim,
    )
