"""M2's control-design functions (epc_ros.models.m2) against M2's own vector fields f and g."""

from __future__ import annotations

import numpy as np
import pytest

from epc_ros.models import M2, Disturbances, Parameters
from epc_ros.models.m2 import chamber_rate, flow_for_rate, lie_derivatives, load_pressure, piston_accel, reachable_speed

P, D = Parameters(), Disturbances()
MODEL = M2(P, D)
STATES = [  # [p_ch, v_pst, x_pst]: at rest, loading, exhausting, at the clutch's plateau and near the stop
    (1.0e5, 0.0, 0.0), (2.5e5, 0.04, 0.003), (3.6e5, -0.03, 0.011), (4.3e5, 0.08, 0.014), (6.0e5, -0.01, 0.024),
]


def _grad(fun, x: np.ndarray) -> np.ndarray:
    """Central differences of a scalar function of the state, steps scaled to each state's size."""
    h = np.array([1.0, 1e-5, 1e-7])  # Pa, m/s, m
    return np.array([(fun(x + h[i] * e) - fun(x - h[i] * e)) / (2.0 * h[i]) for i, e in enumerate(np.eye(3))])


@pytest.mark.parametrize("x", STATES)
def test_lie_derivatives_are_the_numerical_derivatives_of_m2(x) -> None:
    """L_f^2 h = f_2, L_f^3 h = grad(f_2).f and L_g L_f^2 h = grad(f_2).g for h = x_pst, from M2's f, g."""
    x = np.array(x, dtype=float)
    a, Lf3, LgLf2 = lie_derivatives(P, D, *x)
    f, g = MODEL.f(x), MODEL.g(x)
    assert f[2] == x[1]  # L_f h = v_pst: relative degree > 1
    assert a == pytest.approx(f[1], rel=1e-12, abs=1e-12)
    grad = _grad(lambda z: MODEL.f(z)[1], x)
    assert Lf3 == pytest.approx(grad @ f, rel=1e-6, abs=1e-6 * np.abs(grad) @ np.abs(f))
    assert LgLf2 == pytest.approx(grad @ g, rel=1e-6)
    assert LgLf2 > 0.0  # well-defined relative degree 3 everywhere


@pytest.mark.parametrize("x", STATES)
def test_extended_lie_derivatives_add_the_estimated_force_and_pressure_rate(x) -> None:
    """With a lumped force F_d (rate dF_d) and an extra pressure rate delta_p, y''' is M2's plus their effect."""
    x = np.array(x, dtype=float)
    F_d, dF_d, delta_p = 350.0, -2.0e4, 1.5e5
    a, Lf3, LgLf2 = lie_derivatives(P, D, *x, F_d, dF_d, delta_p)
    f = MODEL.f(x) + np.array([delta_p, F_d / P.m_pst, 0.0])
    accel = lambda z: MODEL.f(z)[1] + F_d / P.m_pst  # noqa: E731
    grad = _grad(accel, x)
    assert a == pytest.approx(accel(x), rel=1e-12)
    assert Lf3 == pytest.approx(grad @ f + dF_d / P.m_pst, rel=1e-6)
    assert LgLf2 == pytest.approx(lie_derivatives(P, D, *x)[2], rel=1e-15)


@pytest.mark.parametrize("x", STATES)
def test_chamber_and_piston_functions_are_m2(x) -> None:
    """chamber_rate = f_1 + g_1 sigma_v, flow_for_rate its inverse, piston_accel = f_2 (M2's own rhs)."""
    x = np.array(x, dtype=float)
    sigma = 4e-3
    rhs = MODEL.f(x) + MODEL.g(x) * sigma
    assert chamber_rate(P, D, *x, sigma) == pytest.approx(rhs[0], rel=1e-12)
    assert flow_for_rate(P, D, *x, rhs[0]) == pytest.approx(sigma, rel=1e-12)
    assert piston_accel(P, D, *x) == pytest.approx(rhs[1], rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("x_pst", [0.0, 0.004, 0.010, 0.016])
def test_load_pressure_is_m2_equilibrium_and_reachable_speed_keeps_it(x_pst: float) -> None:
    """At load_pressure M2 rests (f = 0); moving at reachable_speed(sigma_v) keeps p_ch on the load curve."""
    p_ch = load_pressure(P, D, x_pst)
    assert np.allclose(MODEL.f(np.array([p_ch, 0.0, x_pst])), 0.0, atol=1e-9)
    sigma = 8e-3
    v = reachable_speed(P, D, p_ch, x_pst, sigma)
    assert v > 0.0
    dp_dt = chamber_rate(P, D, p_ch, v, x_pst, sigma)
    # d/dt load_pressure(x_pst(t)) = dF_l1 v / A_pst
    h = 1e-7
    slope = (load_pressure(P, D, x_pst + h) - load_pressure(P, D, x_pst - h)) / (2 * h)
    assert dp_dt == pytest.approx(slope * v, rel=1e-5)
