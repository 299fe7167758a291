"""Deviation indices of the paper (eq. 34 per output, eq. 33 total).

``chi_i = sqrt( (1/T) int ((y_ref_i - y_i) / mean(y_ref_i))^2 dt )`` with the integral mean
of the reference over the evaluated span; ``chi = sqrt(chi_p^2 + chi_x^2)``. The candidate
is resampled (linear interpolation) onto the reference's time base; integrals are
trapezoidal on that base. Outputs as published: absolute p_ch [Pa], x_pst [m].

Evaluated span: the reference's samples from its alignment point t = 0 (the first
duty-cycle message, see :func:`epc_ros.io.trace_bag.trace_from_bag`) to its end, cut to the
part the candidate covers. A candidate that covers only part of that span is evaluated
on the covered part (mean and T of eq. 34 over that part too); ``Deviation.coverage``
says how much of the span that was, and ``epc-eval`` warns when it is below
:data:`FULL_COVERAGE`. No overlap at all raises :class:`DeviationError`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..timebase import first_not_increasing, held_index
from ..trace import Trace

FULL_COVERAGE = 0.999
"""Coverage (evaluated span / reference span) from which a comparison counts as complete."""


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


def _trapezoid_weights(t: np.ndarray) -> np.ndarray:
    """w with ``sum(w * f) == trapezoidal integral of f`` on the grid ``t``."""
    dt = np.diff(t)
    w = np.zeros(t.size)
    w[:-1] += 0.5 * dt
    w[1:] += 0.5 * dt
    return w


def chi(t_ref: np.ndarray, y_ref: np.ndarray, t: np.ndarray, y: np.ndarray) -> float:
    """Eq. 34 for one output, over the overlap of both time spans (on t_ref's grid)."""
    r, _ = _residuals(np.asarray(t_ref, float), np.asarray(y_ref, float),
                      np.asarray(t, float), np.asarray(y, float))
    return math.sqrt(float(r @ r))


def _overlap(t_ref: np.ndarray, t: np.ndarray) -> np.ndarray:
    if t_ref.size < 2 or t.size < 2:
        raise DeviationError("a trace needs at least two samples")
    if first_not_increasing(t_ref) is not None or first_not_increasing(t) is not None:
        raise DeviationError("sample times must increase strictly")
    eps = 1e-9 * max(1.0, abs(t_ref[-1]))
    mask = (t_ref >= t[0] - eps) & (t_ref <= t[-1] + eps)
    if mask.sum() < 2:
        raise DeviationError(
            f"no overlap: reference spans [{t_ref[0]:.6g}, {t_ref[-1]:.6g}] s, "
            f"candidate [{t[0]:.6g}, {t[-1]:.6g}] s"
        )
    return mask


def _residuals(t_ref, y_ref, t, y) -> tuple[np.ndarray, np.ndarray]:
    """Residuals ``r_k = sqrt(w_k / T) (y_ref_k - y_k) / mean(y_ref)`` on the overlap of
    the reference grid with the candidate, so that ``chi_i^2 = sum r_k^2`` (eq. 34 with
    the trapezoidal rule); and the mask of the reference samples used."""
    mask = _overlap(t_ref, t)
    tr, yr = t_ref[mask], y_ref[mask]
    yc = np.interp(tr, t, y)
    w = _trapezoid_weights(tr)
    T = tr[-1] - tr[0]
    mean = float(w @ yr) / T
    if not math.isfinite(mean) or abs(mean) <= 1e-12 * max(1.0, float(np.max(np.abs(yr)))):
        raise DeviationError("the reference signal has zero mean: eq. 34 is undefined")
    return np.sqrt(w / T) * (yr - yc) / mean, mask


def deviation(
    t_ref: np.ndarray, p_ref: np.ndarray, x_ref: np.ndarray,
    t: np.ndarray, p: np.ndarray, x: np.ndarray,
) -> Deviation:
    """chi_p, chi_x, chi of a candidate (t, p, x) against a reference (t_ref, p_ref, x_ref)."""
    t_ref, t = np.asarray(t_ref, float), np.asarray(t, float)
    r_p, mask = _residuals(t_ref, np.asarray(p_ref, float), t, np.asarray(p, float))
    r_x, _ = _residuals(t_ref, np.asarray(x_ref, float), t, np.asarray(x, float))
    chi_p, chi_x = math.sqrt(float(r_p @ r_p)), math.sqrt(float(r_x @ r_x))
    tr = t_ref[mask]
    return Deviation(
        chi_p=chi_p, chi_x=chi_x, chi=math.hypot(chi_p, chi_x),
        t_start=float(tr[0]), t_end=float(tr[-1]),
        coverage=float((tr[-1] - tr[0]) / (t_ref[-1] - t_ref[0])),
    )


def _from_alignment(reference: Trace) -> np.ndarray:
    keep = reference.t >= -1e-9
    if keep.sum() < 2:
        raise DeviationError("the reference has fewer than two samples from its first duty-cycle message on")
    return keep


def deviation_of(reference: Trace, candidate: Trace) -> Deviation:
    """Deviation of ``candidate`` from ``reference`` over the reference's span from t = 0
    (both traces aligned so that t = 0 is their first duty-cycle message)."""
    keep = _from_alignment(reference)
    return deviation(reference.t[keep], reference.p_ch[keep], reference.x_pst[keep],
                     candidate.t, candidate.p_ch, candidate.x_pst)


def residuals_of(reference: Trace, candidate: Trace) -> np.ndarray:
    """The residual vector of :func:`deviation_of`: ``sum(r**2) == chi**2`` (eq. 33), p_ch
    part then x_pst part; what a least-squares calibration minimises."""
    keep = _from_alignment(reference)
    t_ref = reference.t[keep]
    r_p, _ = _residuals(t_ref, reference.p_ch[keep], candidate.t, candidate.p_ch)
    r_x, _ = _residuals(t_ref, reference.x_pst[keep], candidate.t, candidate.x_pst)
    return np.concatenate([r_p, r_x])


def differences_of(reference: Trace, candidate: Trace) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Candidate minus reference on the reference's time base where :func:`deviation_of`
    compares them: t [s], p_ch difference [Pa], x_pst difference [m]."""
    keep = _from_alignment(reference)
    t_ref = reference.t[keep]
    mask = _overlap(t_ref, np.asarray(candidate.t, float))
    t = t_ref[mask]
    return (t, np.interp(t, candidate.t, candidate.p_ch) - reference.p_ch[keep][mask],
            np.interp(t, candidate.t, candidate.x_pst) - reference.x_pst[keep][mask])


@dataclass(frozen=True)
class Tracking:
    """Set-point tracking of a recorded run: RMS and max |x_pst - x_ref| [m] on x_pst's
    samples, x_ref zero-order held (as a controller sees it), over ``n`` samples."""

    rms_error: float
    max_error: float
    n: int

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def tracking(t_ref: np.ndarray, x_ref: np.ndarray, t: np.ndarray, x_pst: np.ndarray,
             duration: float | None = None) -> Tracking:
    """Tracking error of x_pst (times t [s]) against set-points x_ref (times t_ref [s]), each
    set-point held until the next; over ``duration`` [s] from the first set-point (default: all)."""
    t_ref, x_ref = np.asarray(t_ref, float), np.asarray(x_ref, float)
    t, x_pst = np.asarray(t, float), np.asarray(x_pst, float)
    if t_ref.size == 0 or t.size == 0:
        raise DeviationError("tracking needs x_ref and x_pst samples")
    k = held_index(t_ref, t)
    mask = k >= 0  # before the first set-point there is nothing to track
    if duration is not None:
        mask &= t <= t_ref[0] + duration
    if not mask.any():
        raise DeviationError("no x_pst sample after the first x_ref")
    err = x_pst[mask] - x_ref[k[mask]]
    return Tracking(float(np.sqrt(np.mean(err**2))), float(np.max(np.abs(err))), int(mask.sum()))
