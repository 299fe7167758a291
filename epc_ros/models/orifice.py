"""Compressible orifice flow (paper eq. 21-22, 26-28), bidirectional.

The paper's flow function ``psi(Pi) = sqrt(Pi^(2/kappa) - Pi^((kappa+1)/kappa))`` goes like
``sqrt(1 - Pi)`` at equal pressures: its slope is infinite there, so a chamber settling on
the supply or ambient pressure has no Lipschitz bound and every adaptive solver ends in
step-size underflow. Below ``1 - Pi = 1e-3`` (the laminar band of ISO 6358-3) the flow is
taken linear in the pressure difference, continuous with the paper's function at
``PI_LAM``; outside the band it is exactly the paper's. See docs/model_notes.md.

Written once, in plain scalar ``math`` on floats, and compiled with numba (``njit``,
``cache=True``): the compiled model kernels call these functions, and Python callers (the
controller's valve allocation) call the same compiled functions. Each function's
``.py_func`` is the uncompiled, readable reference (test/models/test_kernels.py holds the
compiled code against it).
"""

from __future__ import annotations

import math

from ._jit import kernel


@kernel
def pi_crit(kappa: float) -> float:
    """Critical pressure ratio (2/(kappa+1))^(kappa/(kappa-1))."""
    return (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))


PI_LAM = 0.999
"""Pressure ratio above which the flow is laminar (linear in the pressure difference)."""


@kernel
def _psi_paper(Pi: float, kappa: float) -> float:
    return math.sqrt(max(Pi ** (2.0 / kappa) - Pi ** ((kappa + 1.0) / kappa), 0.0))


@kernel
def psi(Pi: float, kappa: float) -> float:
    """Flow function: choked below Pi_crit, the paper's sqrt(...) up to PI_LAM, then linear to 0."""
    Pi = max(Pi, pi_crit(kappa))
    if Pi >= 1.0:
        return 0.0
    if Pi > PI_LAM:
        return _psi_paper(PI_LAM, kappa) * (1.0 - Pi) / (1.0 - PI_LAM)
    return _psi_paper(Pi, kappa)


@kernel
def dpsi(Pi: float, kappa: float) -> float:
    """d psi / d Pi (0 when choked; finite everywhere thanks to the laminar band)."""
    if Pi <= pi_crit(kappa):
        return 0.0
    if Pi > PI_LAM:
        return -_psi_paper(PI_LAM, kappa) / (1.0 - PI_LAM)
    s = _psi_paper(Pi, kappa)
    return ((2.0 / kappa) * Pi ** (2.0 / kappa - 1.0) - ((kappa + 1.0) / kappa) * Pi ** (1.0 / kappa)) / (2.0 * s)


@kernel
def mass_flow(A_eff: float, p_up: float, T_up: float, p_down: float, kappa: float, R: float) -> float:
    """Mass flow [kg/s] through effective area ``A_eff`` [m^2] from p_up to p_down (p_up >= p_down).

    ``mdot = A_eff p_up sqrt(2 kappa / ((kappa-1) R T_up)) psi(p_down/p_up)``.
    """
    if A_eff <= 0.0 or p_up <= p_down:
        return 0.0
    return A_eff * p_up * math.sqrt(2.0 * kappa / ((kappa - 1.0) * R * T_up)) * psi(p_down / p_up, kappa)


@kernel
def signed_flow(
    A_eff: float, p_a: float, T_a: float, p_b: float, T_b: float, kappa: float, R: float
) -> float:
    """Mass flow from side a to side b [kg/s]; negative when p_b > p_a (reversed flow)."""
    if p_a >= p_b:
        return mass_flow(A_eff, p_a, T_a, p_b, kappa, R)
    return -mass_flow(A_eff, p_b, T_b, p_a, kappa, R)


@kernel
def signed_flow_derivs(
    A_eff: float, p_a: float, T_a: float, p_b: float, T_b: float, kappa: float, R: float
) -> tuple[float, float, float]:
    """(mdot_ab, d mdot/d p_a, d mdot/d p_b) at fixed temperatures."""
    if A_eff <= 0.0:
        return 0.0, 0.0, 0.0
    sign = 1.0
    if p_a < p_b:
        p_a, p_b, T_a, sign = p_b, p_a, T_b, -1.0
    Pi = p_b / p_a
    K = A_eff * math.sqrt(2.0 * kappa / ((kappa - 1.0) * R * T_a))
    s, ds = psi(Pi, kappa), dpsi(Pi, kappa)
    q, dq_up, dq_dn = K * p_a * s, K * (s - Pi * ds), K * ds
    if sign > 0.0:
        return q, dq_up, dq_dn
    return -q, -dq_dn, -dq_up
