"""Compiled scalar kernels of the controller's hot path (numba, see :mod:`epc_ros.models._jit`).

Each function's ``.py_func`` is its readable reference; the compiled one gives the same floats.
"""

from __future__ import annotations

import math

from ..models._jit import kernel
from ..models.orifice import signed_flow

SERIES_EPS = 1e-17
"""Relative size of the last term kept in :func:`g_top`'s series."""


@kernel
def g_top(x: float, n: int, inv_fact_n: float) -> float:
    """``g_n(x) = e^{-x} sum_j x^j / (n+j)!`` [1] for ``x >= 0``; ``inv_fact_n = 1 / n!``.

    The positive series up to ``x = n + 4``, the complement ``(1 - e^{-x} sum_{j<n} x^j/j!) / x^n``
    above (there ``P(n, x) > 0.9``: no cancellation). Compiled: the series is a loop of 10-30 terms.
    """
    if x <= n + 4.0:
        term = total = inv_fact_n
        j = n
        while term > SERIES_EPS * total:
            j += 1
            term *= x / j
            total += term
        return math.exp(-x) * total
    partial, term = 1.0, 1.0
    for j in range(1, n):
        term *= x / j
        partial += term
    return (1.0 - math.exp(-x) * partial) / x ** float(n)


@kernel
def track(w: float, w_v: float, w_a: float, x_from: float, x_to: float, dt: float, v_ff: float, v_lo: float,
          v_hi: float, k: float, a_max: float, a_b: float, e_lin: float, h_max: float) -> tuple[float, float, float]:
    """The reference tracker's ``(w, w', w'')`` after ``dt`` [s] (:meth:`ReferenceShaper._track
    <epc_ros.control.reference.ReferenceShaper>`): steps of at most ``h_max`` [s], the set-point
    moving linearly from ``x_from`` to ``x_to`` [m], speed feedforward ``v_ff`` within
    ``[v_lo, v_hi]`` [m/s]; gain ``k`` [1/s], acceleration bound ``a_max``, braking ``a_b`` [m/s^2],
    ``e_lin`` [m] the error below which the speed demand is linear."""
    k_v = 4.0 * k
    n = max(1, math.ceil(dt / h_max - 1e-9))
    hstep = dt / n
    for j in range(1, n + 1):
        e = w - (x_from + (x_to - x_from) * j / n)
        c = -k * e if abs(e) <= e_lin else -math.copysign(math.sqrt(2.0 * a_b * abs(e)), e)
        v_star = min(max(v_ff + c, v_lo), v_hi)
        w_a = min(max(k_v * (v_star - w_v), -a_max), a_max)
        w_v += w_a * hstep
        w += w_v * hstep - 0.5 * w_a * hstep * hstep  # exact for the step's constant w''
    return w, w_v, w_a



@kernel
def side_flows(p_ch: float, p_sup: float, p_amb: float, T: float, kappa: float, R: float) -> tuple[float, float]:
    """Mass flows [kg/s] into the chamber per unit effective area [m^2] of a load valve (from p_sup)
    and of an exhaust valve (to p_amb) fully open at ``p_ch`` [Pa], both at the temperature ``T`` [K]."""
    return signed_flow(1.0, p_sup, T, p_ch, T, kappa, R), -signed_flow(1.0, p_ch, T, p_amb, T, kappa, R)
