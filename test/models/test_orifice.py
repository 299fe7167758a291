"""Orifice flow (eq. 21-22, 26-28): choking, reversal, laminar band."""

from __future__ import annotations

import math

import pytest

from epc_ros.models.orifice import PI_LAM, mass_flow, pi_crit, psi, signed_flow, signed_flow_derivs

KAPPA, R, T = 1.4, 287.14, 293.0


def test_choked_flow_independent_of_downstream_pressure():
    """Below the critical ratio the mass flow does not depend on p_down."""
    p_up = 9.5e5
    flows = [mass_flow(1e-6, p_up, T, r * p_up, KAPPA, R) for r in (0.05, 0.2, 0.5, pi_crit(KAPPA))]
    assert max(flows) - min(flows) <= 1e-12 * max(flows)
    assert mass_flow(1e-6, p_up, T, 0.8 * p_up, KAPPA, R) < 0.95 * flows[0]


def test_choked_flow_value():
    """Choked flow equals the textbook A p sqrt(kappa/(R T)) (2/(kappa+1))^((kappa+1)/(2(kappa-1)))."""
    expected = 1e-6 * 9.5e5 * math.sqrt(KAPPA / (R * T)) * (2 / (KAPPA + 1)) ** ((KAPPA + 1) / (2 * (KAPPA - 1)))
    assert mass_flow(1e-6, 9.5e5, T, 1e5, KAPPA, R) == pytest.approx(expected, rel=1e-12)


def test_reversed_pressure_difference_reverses_flow():
    """Swapping the pressures (same temperatures) flips the sign, same magnitude."""
    for p_b in (1e5, 6e5, 9.4e5):
        fwd = signed_flow(2e-6, 9.5e5, T, p_b, T, KAPPA, R)
        rev = signed_flow(2e-6, p_b, T, 9.5e5, T, KAPPA, R)
        assert fwd > 0 and rev == pytest.approx(-fwd, rel=1e-12)
    assert signed_flow(2e-6, 5e5, T, 5e5, T, KAPPA, R) == 0.0


def test_flow_function_monotone_and_continuous_at_laminar_band():
    """psi falls monotonically from choke to 0 at Pi = 1 and is continuous at PI_LAM."""
    grid = [pi_crit(KAPPA) + k * (1 - pi_crit(KAPPA)) / 2000 for k in range(2001)]
    values = [psi(x, KAPPA) for x in grid]
    assert all(b <= a + 1e-15 for a, b in zip(values, values[1:]))
    assert values[-1] == 0.0
    eps = 1e-12
    assert psi(PI_LAM - eps, KAPPA) == pytest.approx(psi(PI_LAM + eps, KAPPA), rel=1e-6)


@pytest.mark.parametrize("p_b", [1e5, 6e5, 9.0e5, 9.49e5, 9.6e5])
def test_flow_derivatives_match_differences(p_b):
    """Analytic d mdot / d p agrees with central differences (used by the implicit solver)."""
    args = (2e-6, 9.5e5, T, p_b, T, KAPPA, R)
    _, d_a, d_b = signed_flow_derivs(*args)
    h = 1e-3
    def flow(p_a: float, p_b: float) -> float:
        return signed_flow(2e-6, p_a, T, p_b, T, KAPPA, R)

    num_a = (flow(9.5e5 + h, p_b) - flow(9.5e5 - h, p_b)) / (2 * h)
    num_b = (flow(9.5e5, p_b + h) - flow(9.5e5, p_b - h)) / (2 * h)
    assert d_a == pytest.approx(num_a, rel=1e-5, abs=1e-15)
    assert d_b == pytest.approx(num_b, rel=1e-5, abs=1e-15)
