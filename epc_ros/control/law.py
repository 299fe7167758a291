"""Input-output linearising law of M2 for the output h = x_pst (relative degree 3).

With ``a = ((p_ch - p_amb) A_pst - k_pst v_pst - F_l1(x_pst) + F_d) / m_pst`` (= y''):

- ``L_f^3 h   = (A_pst dp_f - k_pst a - dF_l1(x_pst) v_pst) / m_pst``, ``dp_f = -p_ch v_pst A_pst / V``
- ``L_g L_f^2 h = A_pst R T_amb / (m_pst V)``, ``V = V_d + x_pst A_pst``
- ``y''' = L_f^3 h + L_g L_f^2 h sigma_v``.

Choosing ``sigma_v = (nu - L_f^3 h) / L_g L_f^2 h`` with
``nu = x_r''' - c[0] e'' - c[1] e' - c[2] e - c[3] z`` (``e = x_pst - x_r``, ``z = int e dt``)
makes the error obey ``s^n + c[0] s^(n-1) + ... = 0`` (n = 3, or 4 with the integrator).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..models.parameters import Disturbances, Parameters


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


def lie_derivatives(
    p: Parameters, d: Disturbances, p_ch: float, v_pst: float, x_pst: float,
    F_d: float = 0.0, dF_d: float = 0.0, delta_p: float = 0.0,
) -> tuple[float, float, float]:
    """(y'' [m/s^2], L_f^3 h [m/s^3], L_g L_f^2 h [m/(kg s^2)]) of M2.

    ``F_d`` [N], ``dF_d`` [N/s]: an estimated lumped force on the piston and its rate;
    ``delta_p`` [Pa/s]: an estimated pressure rate that M2 does not explain.
    """
    V = p.V_d + x_pst * p.A_pst
    a = ((p_ch - d.p_amb) * p.A_pst - p.k_pst * v_pst - p.F_l1(x_pst) + F_d) / p.m_pst
    dp_f = -p_ch * v_pst * p.A_pst / V + delta_p
    Lf3 = (p.A_pst * dp_f - p.k_pst * a - p.dF_l1(x_pst) * v_pst + dF_d) / p.m_pst
    LgLf2 = p.A_pst * p.R * d.T_amb / (p.m_pst * V)
    return a, Lf3, LgLf2


def linearising_sigma(
    coef: Sequence[float], errors: Sequence[float], jerk_ref: float, Lf3: float, LgLf2: float
) -> tuple[float, float]:
    """(sigma_v [kg/s], nu [m/s^3]) for error coefficients ``coef`` (poly[1:]).

    ``errors = [e'', e', e, z]`` (only the first ``len(coef)`` are used; zip stops there).
    """
    nu = jerk_ref - sum([c * x for c, x in zip(coef, errors)])
    return (nu - Lf3) / LgLf2, nu
