"""Clutch and piston pieces every model shares (EPC_MODEL.md): the load polynomial F_l,
the chamber volume and the friction bound, written once.

Plain scalar functions compiled with numba; :class:`~epc_ros.models.parameters.Parameters`
(``F_l``, ``dF_l``, ``F_l1``, ``dF_l1``), the model classes and the model kernels call them.
"""

from __future__ import annotations

from ._jit import kernel


@kernel
def clutch_load(x_pst: float, a0: float, a1: float, a2: float, a3: float) -> float:
    """F_l(x_pst) = a0 + a1 x + a2 x^2 + a3 x^3 [N] (Horner form)."""
    return a0 + x_pst * (a1 + x_pst * (a2 + x_pst * a3))


@kernel
def clutch_load_slope(x_pst: float, a1: float, a2: float, a3: float) -> float:
    """dF_l/dx_pst [N/m]."""
    return a1 + x_pst * (2.0 * a2 + 3.0 * a3 * x_pst)


@kernel
def merged_load(x_pst: float, a0: float, a1: float, a2: float, a3: float, s_hsp: float, x_hsp0: float) -> float:
    """F_l1(x_pst) = F_l(x_pst) - s_hsp (x_hsp0 - x_pst): helper spring merged in (A7) [N]."""
    return clutch_load(x_pst, a0, a1, a2, a3) - s_hsp * (x_hsp0 - x_pst)


@kernel
def merged_load_slope(x_pst: float, a1: float, a2: float, a3: float, s_hsp: float) -> float:
    """dF_l1/dx_pst [N/m]."""
    return clutch_load_slope(x_pst, a1, a2, a3) + s_hsp


@kernel
def chamber_volume(x_pst: float, V_d: float, A_pst: float) -> float:
    """Chamber volume V = V_d + x_pst A_pst [m^3]."""
    return V_d + x_pst * A_pst


@kernel
def friction_bound(p_ch: float, p_amb: float, mu_pst: float, A_pst: float) -> float:
    """Largest piston friction force mu_pst |p_ch - p_amb| A_pst [N] (eq. 30; A5's amplitude)."""
    return mu_pst * abs(p_ch - p_amb) * A_pst
