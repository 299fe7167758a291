"""Deviation indices of the paper (eq. 34 per output, eq. 33 total).

``chi_i = sqrt( (1/T) int ((y_ref_i - y_i) / mean(y_ref_i))^2 dt )`` with the integral mean
of the reference over the evaluated span; ``chi = sqrt(chi_p^2 + chi_x^2)``. The candidate
is resampled (linear interpolation) onto the reference's time base; integrals are
trapezoidal on that base. Outputs as published: absolute p_ch [Pa], x_pst [m].
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..simulation.simulate import Trace


class DeviationError(ValueError):
    """Traces that cannot be compared (no overlap, too short, zero-mean reference)."""


@dataclass(frozen=True)
class Deviation:
    """chi_p, chi_x (eq. 34) and chi (eq. 33) [-] over [t_start, t_end] of the reference."""

    chi_p: float
    chi_x: float
    chi: float
    t_start: float
    t_end: float
    coverage: float  # evaluated span / reference span

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def _trapz(y: np.ndarray, t: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def chi(t_ref: np.ndarray, y_ref: np.ndarray, t: np.ndarray, y: np.ndarray) -> float:
    """Eq. 34 for one output, over the overlap of both time spans (on t_ref's grid)."""
    return _chi_on_overlap(np.asarray(t_ref, float), np.asarray(y_ref, float),
                           np.asarray(t, float), np.asarray(y, float))[0]


def _overlap(t_ref: np.ndarray, t: np.ndarray) -> np.ndarray:
    if t_ref.size < 2 or t.size < 2:
        raise DeviationError("a trace needs at least two samples")
    if np.any(np.diff(t_ref) <= 0) or np.any(np.diff(t) <= 0):
        raise DeviationError("sample times must increase strictly")
    eps = 1e-9 * max(1.0, abs(t_ref[-1]))
    mask = (t_ref >= t[0] - eps) & (t_ref <= t[-1] + eps)
    if mask.sum() < 2:
        raise DeviationError(
            f"no overlap: reference spans [{t_ref[0]:.6g}, {t_ref[-1]:.6g}] s, "
            f"candidate [{t[0]:.6g}, {t[-1]:.6g}] s"
        )
    return mask


def _chi_on_overlap(t_ref, y_ref, t, y) -> tuple[float, np.ndarray]:
    mask = _overlap(t_ref, t)
    tr, yr = t_ref[mask], y_ref[mask]
    yc = np.interp(tr, t, y)
    T = tr[-1] - tr[0]
    mean = _trapz(yr, tr) / T
    if not math.isfinite(mean) or abs(mean) <= 1e-12 * max(1.0, float(np.max(np.abs(yr)))):
        raise DeviationError("the reference signal has zero mean: eq. 34 is undefined")
    return math.sqrt(_trapz(((yr - yc) / mean) ** 2, tr) / T), mask


def deviation(
    t_ref: np.ndarray, p_ref: np.ndarray, x_ref: np.ndarray,
    t: np.ndarray, p: np.ndarray, x: np.ndarray,
) -> Deviation:
    """chi_p, chi_x, chi of a candidate (t, p, x) against a reference (t_ref, p_ref, x_ref)."""
    t_ref, t = np.asarray(t_ref, float), np.asarray(t, float)
    chi_p, mask = _chi_on_overlap(t_ref, np.asarray(p_ref, float), t, np.asarray(p, float))
    chi_x, _ = _chi_on_overlap(t_ref, np.asarray(x_ref, float), t, np.asarray(x, float))
    tr = t_ref[mask]
    return Deviation(
        chi_p=chi_p, chi_x=chi_x, chi=math.hypot(chi_p, chi_x),
        t_start=float(tr[0]), t_end=float(tr[-1]),
        coverage=float((tr[-1] - tr[0]) / (t_ref[-1] - t_ref[0])),
    )


def deviation_of(reference: Trace, candidate: Trace) -> Deviation:
    """Deviation of ``candidate`` from ``reference`` (both on aligned time bases)."""
    return deviation(reference.t, reference.p_ch, reference.x_pst,
                     candidate.t, candidate.p_ch, candidate.x_pst)
