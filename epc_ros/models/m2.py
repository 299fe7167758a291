"""M2: the 3-state input-affine control model (EPC_MODEL.md, paper Sec. 5).

State ``x = [p_ch, v_pst, x_pst]`` [Pa, m/s, m]; input sigma_v, the total valve mass flow
into the chamber [kg/s]; no friction; disturbances ``p_amb, T_amb``.
``dx/dt = f(x) + g(x) sigma_v`` with

- ``f = [-n_pol p_ch v_pst A_pst / V, ((p_ch - p_amb) A_pst - k_pst v_pst - F_l1(x_pst)) / m_pst, v_pst]``
- ``g = [n_pol R T_amb / V, 0, 0]``, ``V = V_d + x_pst A_pst``; ``n_pol`` the chamber's
  polytropic exponent, 1 in the paper (isothermal, A2 of M1).

Performance output ``h = x_pst`` has relative degree 3. As a plant, M2 is driven by duty
cycles through eq. 44 (:func:`epc_ros.models.m1.sigma_v`, which also needs p_sup).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import Structure
from .clutch import chamber_volume
from .m1 import M1, P_A_PST, P_N_POL, P_R, P_T_AMB, P_V_D, drift
from .parameters import Disturbances, Parameters

STRUCTURE = Structure(
    balance_volumes=("chamber", "piston"),
    control_inputs=("sigma_v",),
    disturbances=("p_amb", "T_amb"),
    parameters=("R", "A_pst", "V_d", "m_pst", "k_pst", "s_hsp", "x_hsp0", "a0", "a1", "a2", "a3"),
    hybrid_terms=(),
    relative_degree=3,
)


@dataclass(frozen=True)
class M2(M1):
    """The input-affine control model; as a plant it takes duty cycles via eq. 44."""

    name: str = "M2"
    structure: Structure = STRUCTURE
    friction: ClassVar[bool] = False  # assumption A2 of the control model

    def f(self, x: np.ndarray) -> np.ndarray:
        """Drift vector field f(x) [Pa/s, m/s^2, m/s]."""
        return np.array(drift(float(x[0]), float(x[1]), float(x[2]), 0.0, self.P))

    def g(self, x: np.ndarray) -> np.ndarray:
        """Input vector field g(x) [Pa/kg, 0, 0]: d drift / d sigma_v."""
        P = self.P
        return np.array([P[P_N_POL] * P[P_R] * P[P_T_AMB] / self.V(float(x[2])), 0.0, 0.0])

    def V(self, x_pst: float) -> float:
        """Chamber volume [m^3]."""
        return chamber_volume(float(x_pst), self.P[P_V_D], self.P[P_A_PST])



# ------------------------------------------------------------------ control-design functions
class M2Design:
    """M2's equations for the controller (law, observers, prediction, pressure hold, reference
    shaping) on the Parameters/Disturbances it models, the constants looked up once: plain
    float arithmetic, no kernel dispatch (the controller's hot path). The module functions
    below are the same equations for one-off calls."""

    __slots__ = ("p", "d", "n_pol", "A_pst", "V_d", "m_pst", "k_pst", "p_amb", "RT", "_a0", "_a1", "_a2",
                 "_a3", "_a2x2", "_a3x3", "_s_hsp", "_x_hsp0", "_LgLf2")

    def __init__(self, p: Parameters, d: Disturbances) -> None:
        self.p, self.d = p, d
        self.n_pol, self.A_pst, self.V_d = float(p.n_pol), float(p.A_pst), float(p.V_d)
        self.m_pst, self.k_pst, self.p_amb = float(p.m_pst), float(p.k_pst), float(d.p_amb)
        self.RT = float(p.R) * float(d.T_amb)  # R T_amb [J/kg]
        self._a0, self._a1, self._a2, self._a3 = float(p.a0), float(p.a1), float(p.a2), float(p.a3)
        self._a2x2, self._a3x3 = 2.0 * self._a2, 3.0 * self._a3
        self._s_hsp, self._x_hsp0 = float(p.s_hsp), float(p.x_hsp0)
        self._LgLf2 = self.n_pol * self.A_pst * float(p.R) * float(d.T_amb)  # times 1 / (m_pst V)

    def V(self, x_pst: float) -> float:
        """Chamber volume V = V_d + x_pst A_pst [m^3]."""
        return self.V_d + x_pst * self.A_pst

    def F_l1(self, x_pst: float) -> float:
        """Clutch load with the helper spring merged in (A7) [N] (:meth:`Parameters.F_l1`)."""
        return self._a0 + x_pst * (self._a1 + x_pst * (self._a2 + x_pst * self._a3)) - self._s_hsp * (
            self._x_hsp0 - x_pst)

    def dF_l1(self, x_pst: float) -> float:
        """dF_l1/dx_pst [N/m]."""
        return self._a1 + x_pst * (self._a2x2 + self._a3x3 * x_pst) + self._s_hsp

    def chamber_rate(self, p_ch: float, v_pst: float, x_pst: float, sigma_v: float) -> float:
        """M2's dp_ch/dt [Pa/s] = n_pol (R T_amb sigma_v - p_ch A_pst v_pst) / V(x_pst) (f_1 + g_1 sigma_v)."""
        return self.n_pol * (self.RT * sigma_v - p_ch * self.A_pst * v_pst) / (self.V_d + x_pst * self.A_pst)

    def flow_for_rate(self, p_ch: float, v_pst: float, x_pst: float, dp_dt: float) -> float:
        """sigma_v [kg/s] giving M2's chamber the pressure rate ``dp_dt`` [Pa/s] (inverse of :meth:`chamber_rate`)."""
        return (dp_dt * (self.V_d + x_pst * self.A_pst) / self.n_pol + p_ch * self.A_pst * v_pst) / self.RT

    def piston_accel(self, p_ch: float, v_pst: float, x_pst: float, F_d: float = 0.0) -> float:
        """M2's dv_pst/dt [m/s^2] = ((p_ch - p_amb) A_pst - k_pst v_pst - F_l1(x_pst) + F_d) / m_pst (f_2).

        ``F_d`` [N]: a lumped force M2 lacks (0: M2 itself).
        """
        return ((p_ch - self.p_amb) * self.A_pst - self.k_pst * v_pst - self.F_l1(x_pst) + F_d) / self.m_pst

    def lie_derivatives(self, p_ch: float, v_pst: float, x_pst: float, F_d: float = 0.0, dF_d: float = 0.0,
                        delta_p: float = 0.0) -> tuple[float, float, float]:
        """(L_f^2 h = y'' [m/s^2], L_f^3 h [m/s^3], L_g L_f^2 h [m/(kg s^2)]) of M2 for h = x_pst.

        ``y''' = L_f^3 h + L_g L_f^2 h sigma_v``. Extended by estimates M2 lacks (all 0: M2 itself):
        ``F_d`` [N] a lumped piston force, ``dF_d`` [N/s] its rate, ``delta_p`` [Pa/s] a pressure rate.
        """
        A, V = self.A_pst, self.V_d + x_pst * self.A_pst
        a = ((p_ch - self.p_amb) * A - self.k_pst * v_pst - self.F_l1(x_pst) + F_d) / self.m_pst
        dp_f = self.n_pol * (0.0 - p_ch * A * v_pst) / V + delta_p  # chamber_rate at sigma_v = 0
        Lf3 = (A * dp_f - self.k_pst * a - self.dF_l1(x_pst) * v_pst + dF_d) / self.m_pst
        return a, Lf3, self._LgLf2 / (self.m_pst * V)

    def load_pressure(self, x_pst: float, F: float = 0.0) -> float:
        """Chamber pressure [Pa] holding the piston at rest at x_pst against F_l1 and an extra force ``F`` [N]."""
        return self.p_amb + (self.F_l1(x_pst) + F) / self.A_pst

    def reachable_speed(self, p_ch: float, x_pst: float, sigma_v: float) -> float:
        """Piston speed [m/s] that the valve flow ``sigma_v`` [kg/s] sustains in M2 with p_ch on the load curve.

        Moving at v with ``p_ch = load_pressure(x_pst)`` needs ``dp_ch/dt = dF_l1 v / A_pst``; M2's chamber
        gives that for ``R T_amb sigma_v = v (p_ch A_pst + V dF_l1 / (n_pol A_pst))``. With the valves' full
        flow at p_ch this is the fastest stroke the actuator can keep up now (negative for an exhaust flow).
        """
        return self.RT * sigma_v / self._stroke(p_ch, x_pst)

    def reachable_speeds(self, p_ch: float, x_pst: float, sigma_up: float, sigma_down: float) -> tuple[float, float]:
        """:meth:`reachable_speed` [m/s] of two flows ``sigma_up``, ``sigma_down`` [kg/s] at the same state."""
        stroke = self._stroke(p_ch, x_pst)
        return self.RT * sigma_up / stroke, self.RT * sigma_down / stroke

    def _stroke(self, p_ch: float, x_pst: float) -> float:
        """``p_ch A_pst + V dF_l1^+ / (n_pol A_pst)`` [N]: R T_amb sigma_v per speed (:meth:`reachable_speed`)."""
        V = self.V_d + x_pst * self.A_pst
        return p_ch * self.A_pst + V * max(self.dF_l1(x_pst), 0.0) / (self.n_pol * self.A_pst)


def chamber_rate(p: Parameters, d: Disturbances, p_ch: float, v_pst: float, x_pst: float, sigma_v: float) -> float:
    """:meth:`M2Design.chamber_rate` [Pa/s]."""
    return M2Design(p, d).chamber_rate(p_ch, v_pst, x_pst, sigma_v)


def flow_for_rate(p: Parameters, d: Disturbances, p_ch: float, v_pst: float, x_pst: float, dp_dt: float) -> float:
    """:meth:`M2Design.flow_for_rate` [kg/s]."""
    return M2Design(p, d).flow_for_rate(p_ch, v_pst, x_pst, dp_dt)


def piston_accel(p: Parameters, d: Disturbances, p_ch: float, v_pst: float, x_pst: float, F_d: float = 0.0) -> float:
    """:meth:`M2Design.piston_accel` [m/s^2]."""
    return M2Design(p, d).piston_accel(p_ch, v_pst, x_pst, F_d)


def lie_derivatives(
    p: Parameters, d: Disturbances, p_ch: float, v_pst: float, x_pst: float,
    F_d: float = 0.0, dF_d: float = 0.0, delta_p: float = 0.0,
) -> tuple[float, float, float]:
    """:meth:`M2Design.lie_derivatives`: (y'' [m/s^2], L_f^3 h [m/s^3], L_g L_f^2 h [m/(kg s^2)])."""
    return M2Design(p, d).lie_derivatives(p_ch, v_pst, x_pst, F_d, dF_d, delta_p)


def load_pressure(p: Parameters, d: Disturbances, x_pst: float, F: float = 0.0) -> float:
    """:meth:`M2Design.load_pressure` [Pa]."""
    return M2Design(p, d).load_pressure(x_pst, F)


def reachable_speed(p: Parameters, d: Disturbances, p_ch: float, x_pst: float, sigma_v: float) -> float:
    """:meth:`M2Design.reachable_speed` [m/s]."""
    return M2Design(p, d).reachable_speed(p_ch, x_pst, sigma_v)
