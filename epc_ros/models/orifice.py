"""Compressible orifice flow (paper eq. 21-22, 26-28), bidirectional.

Written in plain ``math`` on floats: the models call it a few times per right-hand side and
numpy scalars would cost ten times as much.
"""

from __future__ import annotations

import math


def pi_crit(kappa: float) -> float:
    """Critical pressure ratio (2/(kappa+1))^(kappa/(kappa-1))."""
    return (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))


def psi(Pi: float, kappa: float) -> float:
    """Flow function sqrt(Pi^(2/kappa) - Pi^((kappa+1)/kappa)), choked below Pi_crit."""
    Pi = max(Pi, pi_crit(kappa))
    if Pi >= 1.0:
        return 0.0
    return math.sqrt(max(Pi ** (2.0 / kappa) - Pi ** ((kappa + 1.0) / kappa), 0.0))


def mass_flow(A_eff: float, p_up: float, T_up: float, p_down: float, kappa: float, R: float) -> float:
    """Mass flow [kg/s] through effective area ``A_eff`` [m^2] from p_up to p_down (p_up >= p_down).

    ``mdot = A_eff p_up sqrt(2 kappa / ((kappa-1) R T_up)) psi(p_down/p_up)``.
    """
    if A_eff <= 0.0 or p_up <= p_down:
        return 0.0
    return A_eff * p_up * math.sqrt(2.0 * kappa / ((kappa - 1.0) * R * T_up)) * psi(p_down / p_up, kappa)


def signed_flow(
    A_eff: float, p_a: float, T_a: float, p_b: float, T_b: float, kappa: float, R: float
) -> float:
    """Mass flow from side a to side b [kg/s]; negative when p_b > p_a (reversed flow)."""
    if p_a >= p_b:
        return mass_flow(A_eff, p_a, T_a, p_b, kappa, R)
    return -mass_flow(A_eff, p_b, T_b, p_a, kappa, R)


def signed_flow_derivs(
    A_eff: float, p_a: float, T_a: float, p_b: float, T_b: float, kappa: float, R: float
) -> tuple[float, float, float]:
    """(mdot_ab, d mdot/d p_a, d mdot/d p_b) at fixed temperatures.

    The derivative of psi is singular at Pi = 1; it is evaluated at Pi <= 1 - 1e-9 there
    (large and finite, as an implicit solver needs it).
    """
    if A_eff <= 0.0:
        return 0.0, 0.0, 0.0
    sign = 1.0
    if p_a < p_b:
        p_a, p_b, T_a, sign = p_b, p_a, T_b, -1.0
    Pi_c = pi_crit(kappa)
    Pi = p_b / p_a
    K = A_eff * math.sqrt(2.0 * kappa / ((kappa - 1.0) * R * T_a))
    if Pi <= Pi_c:
        q, dq_up, dq_dn = K * p_a * psi(Pi_c, kappa), K * psi(Pi_c, kappa), 0.0
    else:
        Pd = min(Pi, 1.0 - 1e-9)
        s = max(psi(Pd, kappa), 1e-30)
        dpsi = ((2.0 / kappa) * Pd ** (2.0 / kappa - 1.0) - ((kappa + 1.0) / kappa) * Pd ** (1.0 / kappa)) / (2.0 * s)
        q = K * p_a * psi(Pi, kappa)
        dq_up, dq_dn = K * (psi(Pi, kappa) - Pi * dpsi), K * dpsi
    if sign > 0.0:
        return q, dq_up, dq_dn
    return -q, -dq_dn, -dq_up
