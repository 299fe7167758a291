"""Input-output linearising law of M2 for the output h = x_pst (relative degree 3).

``y''' = L_f^3 h + L_g L_f^2 h sigma_v`` with M2's Lie derivatives
(:func:`epc_ros.models.m2.lie_derivatives`, the one place they are written).

Choosing ``sigma_v = (nu - L_f^3 h) / L_g L_f^2 h`` with
``nu = x_r''' - c[0] e'' - c[1] e' - c[2] e - c[3] z`` (``e = x_pst - x_r``, ``z = int e dt``)
makes the error obey ``s^n + c[0] s^(n-1) + ... = 0`` (n = 3, or 4 with the integrator).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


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


def linearising_sigma(
    coef: Sequence[float], errors: Sequence[float], jerk_ref: float, Lf3: float, LgLf2: float
) -> tuple[float, float]:
    """(sigma_v [kg/s], nu [m/s^3]) for error coefficients ``coef`` (poly[1:]).

    ``errors = [e'', e', e, z]`` (only the first ``len(coef)`` are used; zip stops there).
    """
    nu = jerk_ref - sum([c * x for c, x in zip(coef, errors)])
    return (nu - Lf3) / LgLf2, nu
