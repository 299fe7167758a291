"""Deviation indices (eq. 33-34) against hand-computed cases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from epc_ros.evaluation import DeviationError, deviation, deviation_of, residuals_of
from epc_ros.trace import Trace


def _trace(t, p, x, duty=None) -> Trace:
    t = np.asarray(t, float)
    return Trace(t=t, p_ch=np.asarray(p, float), x_pst=np.asarray(x, float),
                 duty=np.zeros((t.size, 4)) if duty is None else duty,
                 states=np.zeros((t.size, 0)), state_names=(), model="test")


T = np.linspace(0.0, 2.0, 2001)
P_REF = 1e5 + 4e5 * np.sin(np.pi * T / 2.0) ** 2
X_REF = 0.01 + 0.005 * np.sin(3.0 * T)


def test_identical_traces_give_zero():
    """A trace compared with itself deviates by exactly 0."""
    d = deviation(T, P_REF, X_REF, T, P_REF, X_REF)
    assert d.chi_p == 0.0 and d.chi_x == 0.0 and d.chi == 0.0
    assert d.coverage == pytest.approx(1.0)


def test_constant_offset_gives_offset_over_mean():
    """y = y_ref + c gives chi_i = |c| / mean(y_ref) and chi = hypot of both."""
    c_p, c_x = 2e4, -1e-3
    d = deviation(T, P_REF, X_REF, T, P_REF + c_p, X_REF + c_x)
    mean_p = np.trapezoid(P_REF, T) / 2.0
    mean_x = np.trapezoid(X_REF, T) / 2.0
    assert d.chi_p == pytest.approx(c_p / mean_p, rel=1e-12)
    assert d.chi_x == pytest.approx(abs(c_x) / mean_x, rel=1e-12)
    assert d.chi == pytest.approx(math.hypot(c_p / mean_p, c_x / mean_x), rel=1e-12)


def test_hand_computed_step_error():
    """A unit reference with an error of 1 on half the span gives chi = sqrt(1/2)."""
    t = np.array([0.0, 1.0, 1.0 + 1e-12, 2.0])
    ones = np.ones(4)
    d = deviation(t, ones, ones, t, np.array([1, 1, 2, 2.0]), ones)
    assert d.chi_p == pytest.approx(math.sqrt(0.5), rel=1e-6)
    assert d.chi_x == 0.0


def test_candidate_on_another_grid_is_interpolated():
    """A candidate sampled at 100 Hz of a linear signal matches the 1 kHz reference."""
    tc = np.linspace(0.0, 2.0, 201)
    d = deviation(T, 1e5 + 1e5 * T, 0.01 + 0.0 * T, tc, 1e5 + 1e5 * tc, 0.01 + 0.0 * tc)
    assert d.chi < 1e-12


def test_partial_candidate_evaluated_on_overlap():
    """A candidate ending at 1 s is evaluated over [0, 1] s with coverage 0.5."""
    keep = T <= 1.0
    d = deviation(T, P_REF, X_REF, T[keep], P_REF[keep] + 1e4, X_REF[keep])
    mean_p = np.trapezoid(P_REF[keep], T[keep]) / 1.0
    assert d.coverage == pytest.approx(0.5)
    assert d.t_end == pytest.approx(1.0)
    assert d.chi_p == pytest.approx(1e4 / mean_p, rel=1e-9)


def test_no_overlap_raises():
    """Disjoint time spans cannot be compared."""
    with pytest.raises(DeviationError, match="no overlap"):
        deviation(T, P_REF, X_REF, T + 5.0, P_REF, X_REF)


def test_zero_mean_reference_raises():
    """A zero-mean reference output makes eq. 34 undefined."""
    with pytest.raises(DeviationError, match="zero mean"):
        deviation(T, P_REF, 0.0 * T, T, P_REF, X_REF)


def test_samples_before_alignment_point_are_ignored():
    """Reference samples before t = 0 (before the first duty message) do not count."""
    t = np.concatenate([np.linspace(-1.0, -0.001, 1000), T])
    p = np.concatenate([np.full(1000, 9e5), P_REF])
    x = np.concatenate([np.full(1000, 0.02), X_REF])
    d = deviation_of(_trace(t, p, x), _trace(T, P_REF, X_REF))
    assert d.chi == 0.0 and d.t_start == 0.0


def test_residuals_square_sum_is_chi_squared():
    """sum(residuals_of**2) equals chi**2 of deviation_of (what calibration minimises)."""
    ref, cand = _trace(T, P_REF, X_REF), _trace(T, P_REF * 1.03, X_REF + 2e-4 * T)
    r = residuals_of(ref, cand)
    assert float(r @ r) == pytest.approx(deviation_of(ref, cand).chi ** 2, rel=1e-12)


def test_tracking_zero_order_hold_and_offset():
    """Set-point tracking holds x_ref between its samples; a constant offset c gives RMS = max = c."""
    from epc_ros.evaluation import tracking

    t_ref = np.array([0.0, 1.0])
    x_ref = np.array([0.002, 0.008])
    t = np.linspace(0.0, 2.0, 201)
    x = np.where(t < 1.0, 0.002, 0.008) + 1e-4
    tr = tracking(t_ref, x_ref, t, x)
    assert tr.rms_error == pytest.approx(1e-4) and tr.max_error == pytest.approx(1e-4) and tr.n == 201
    lagging = tracking(t_ref, x_ref, t, np.where(t < 1.5, 0.002, 0.008))  # 0.5 s late, 6 mm step
    assert lagging.max_error == pytest.approx(0.006)
    assert lagging.rms_error == pytest.approx(0.006 * np.sqrt(50 / 201))
    early = tracking(t_ref, x_ref, t, np.where(t < 1.5, 0.002, 0.008), duration=1.0)  # [0, 1] s only
    assert early.n == 101 and early.rms_error == pytest.approx(0.006 / np.sqrt(101))
