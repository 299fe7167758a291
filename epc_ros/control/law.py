"""Input-output linearising law of M2 for the output h = x_pst (relative degree 3).

``y''' = L_f^3 h + L_g L_f^2 h sigma_v`` with M2's Lie derivatives
(:meth:`epc_ros.models.m2.M2Design.lie_derivatives`, the one place they are written).

Choosing ``sigma_v = (nu - L_f^3 h) / L_g L_f^2 h`` with
``nu = x_r''' - c[0] e'' - c[1] e' - c[2] e - c[3] z`` (``e = x_pst - x_r``, ``z = int e dt``)
makes the error obey ``s^n + c[0] s^(n-1) + ... = 0`` (n = 3, or 4 with the integrator).
"""

from __future__ import annotations

import numpy as np

from ..models.m2 import M2Design


def error_polynomial(lambda_c: float, shape: str, lambda_i: float = 0.0) -> np.ndarray:
    """Monic characteristic polynomial of the error dynamics, highest power first.

    ``triple``: ``(s + lambda_c)^3``; ``butterworth``: ``s^3 + 2 l s^2 + 2 l^2 s + l^3``;
    times ``(s + lambda_i)`` when ``lambda_i > 0`` (integral action).
    """
    w = float(lambda_c)
    if shape == "triple":
        poly = np.array([1.0, 3.0 * w, 3.0 * w**2, w**3])
    elif shape == "butterworth":
        poly = np.array([1.0, 2.0 * w, 2.0 * w**2, w**3])
    else:
        raise ValueError(f"unknown pole shape {shape!r}")
    if lambda_i > 0.0:
        poly = np.polymul(poly, [1.0, float(lambda_i)])
    return poly


class TrackingLaw:
    """The linearising law with its integrator ``z = int e dt`` [m s] (conditional integration).

    ``model``: M2 as the controller models it; ``lambda_c``, ``shape``, ``lambda_i``: as
    :func:`error_polynomial`; ``int_limit`` [m s]: bound of ``|z|``.
    """

    def __init__(self, model: M2Design, lambda_c: float, shape: str, lambda_i: float, int_limit: float) -> None:
        self.model = model
        coef = tuple(float(c) for c in error_polynomial(lambda_c, shape, lambda_i)[1:])
        self.coef = coef
        self._c = coef + (0.0,) * (4 - len(coef))  # c[3] = 0 without the integrator
        self._integrates = lambda_i > 0.0
        self._limit = float(int_limit)
        self.z = 0.0

    def reset(self) -> None:
        """Integrator at 0."""
        self.z = 0.0

    def sigma(self, p_ch: float, v_pst: float, x_pst: float, F_d: float, dF_d: float, delta_p: float,
              r: tuple[float, float, float, float]) -> float:
        """sigma_v [kg/s] (unclipped) at the (predicted) state for the reference ``r = (x_r, x_r', x_r'', x_r''')``;
        ``F_d`` [N], ``dF_d`` [N/s], ``delta_p`` [Pa/s]: the observers' estimates M2 lacks."""
        a, Lf3, LgLf2 = self.model.lie_derivatives(p_ch, v_pst, x_pst, F_d, dF_d, delta_p)
        c = self._c
        # nu = x_r''' - c . [e'', e', e, z], summed left to right
        s = 0.0 + c[0] * (a - r[2]) + c[1] * (v_pst - r[1]) + c[2] * (x_pst - r[0])
        if self._integrates:
            s += c[3] * self.z
        return (r[3] - s - Lf3) / LgLf2

    def integrate(self, e: float, dt: float, raw: float, lo: float, hi: float) -> None:
        """Integrate the tracking error ``e`` [m] over ``dt`` [s], frozen while ``raw`` is saturated
        (outside ``[lo, hi]`` [kg/s]) in the direction ``e`` pushes (anti-windup)."""
        if not self._integrates or dt <= 0.0:
            return
        if not ((raw > hi and e < 0.0) or (raw < lo and e > 0.0)):
            self.z = min(max(self.z + e * dt, -self._limit), self._limit)
