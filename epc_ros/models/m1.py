"""M1: the 3-state simulation model (EPC_MODEL.md, paper eq. 39-43).

State ``x = [p_ch, v_pst, x_pst]``: chamber pressure [Pa, absolute], piston velocity [m/s],
piston stroke [m]. Input ``u = [m_d_sl, m_d_bl, m_d_se, m_d_be]`` (duty cycles, ideal
valves, A1). Disturbances used: ``p_sup, p_amb, T_amb`` (isothermal at T_amb, A2).
Friction is the sigmoid of A5, ``tanh(u_fr v / 2)``, with bound ``mu_pst |p_ch - p_amb| A_pst``
(the absolute value makes the printed ``(p_ch - p_amb)`` hold below ambient too).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from .base import Mode, Structure
from .orifice import pi_crit, signed_flow, signed_flow_derivs
from .parameters import VALVES, Disturbances, Parameters

STATE_NAMES: tuple[str, ...] = ("p_ch", "v_pst", "x_pst")
ATOL = np.array([10.0, 1e-5, 1e-7])
_NO_GUARDS = np.zeros(0)

STRUCTURE = Structure(
    balance_volumes=("chamber", "piston"),
    control_inputs=tuple(f"m_d_{v}" for v in VALVES),
    disturbances=("p_sup", "p_amb", "T_amb"),
    parameters=(
        "kappa", "R", "A_eff_sl", "A_eff_bl", "A_eff_se", "A_eff_be", "A_pst", "V_d",
        "m_pst", "k_pst", "mu_pst", "u_fr", "s_hsp", "x_hsp0", "a0", "a1", "a2", "a3",
    ),
    hybrid_terms=("Pi",),
    relative_degree=3,
)


def valve_mass_flows(p: Parameters, d: Disturbances, u, p_ch: float) -> tuple[float, float]:
    """(mdot_l, mdot_e) [kg/s] of ideal valves with duty cycles ``u`` (eq. 42-43).

    ``mdot_l`` flows supply -> chamber, ``mdot_e`` chamber -> ambient; both reverse sign
    when the pressure difference does.
    """
    A_l = u[0] * p.A_eff("sl") + u[1] * p.A_eff("bl")
    A_e = u[2] * p.A_eff("se") + u[3] * p.A_eff("be")
    mdot_l = signed_flow(A_l, d.p_sup, d.T_amb, p_ch, d.T_amb, p.kappa, p.R)
    mdot_e = signed_flow(A_e, p_ch, d.T_amb, d.p_amb, d.T_amb, p.kappa, p.R)
    return mdot_l, mdot_e


def sigma_v(p: Parameters, d: Disturbances, u, p_ch: float) -> float:
    """Total valve mass flow into the chamber [kg/s] (eq. 44), the input of M2."""
    mdot_l, mdot_e = valve_mass_flows(p, d, u, p_ch)
    return mdot_l - mdot_e


def sigma_v_bounds(p: Parameters, d: Disturbances, p_ch: float) -> tuple[float, float]:
    """Smallest and largest sigma_v [kg/s] the valves can give at p_ch (all exhaust / all load)."""
    return sigma_v(p, d, (0, 0, 1, 1), p_ch), sigma_v(p, d, (1, 1, 0, 0), p_ch)


@dataclass(frozen=True)
class M1:
    """The simplified simulation model; see the module docstring."""

    p: Parameters = field(default_factory=Parameters)
    d: Disturbances = field(default_factory=Disturbances)
    name: str = "M1"
    state_names: tuple[str, ...] = STATE_NAMES
    structure: Structure = STRUCTURE
    atol: np.ndarray = field(default_factory=lambda: ATOL, repr=False)
    guard_tol: np.ndarray = field(default_factory=lambda: _NO_GUARDS, repr=False)
    friction: ClassVar[bool] = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "_A_eff", tuple(self.p.A_eff(v) for v in VALVES))

    def with_disturbances(self, d: Disturbances) -> M1:
        return type(self)(self.p, d)

    def _areas(self, u) -> tuple[float, float]:
        a = self._A_eff
        return u[0] * a[0] + u[1] * a[1], u[2] * a[2] + u[3] * a[3]

    def initial_state(self) -> np.ndarray:
        """Engaged and exhausted: p_ch = p_amb, at rest at x_pst = 0."""
        return np.array([self.d.p_amb, 0.0, 0.0])

    def outputs(self, x: np.ndarray) -> tuple[float, float]:
        return float(x[0]), float(x[2])

    def mode(self, x: np.ndarray, u: np.ndarray) -> Mode:
        return ()

    def guards(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray:
        return _NO_GUARDS

    def reset(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray:
        return x

    def sigma(self, u, p_ch: float) -> float:
        """Valve mass flow sigma_v [kg/s] produced by duty cycles ``u`` at p_ch (eq. 44)."""
        p, d = self.p, self.d
        A_l, A_e = self._areas(u)
        return signed_flow(A_l, d.p_sup, d.T_amb, p_ch, d.T_amb, p.kappa, p.R) - signed_flow(
            A_e, p_ch, d.T_amb, d.p_amb, d.T_amb, p.kappa, p.R
        )

    def F_fr(self, p_ch: float, v_pst: float) -> float:
        """Sigmoid friction force [N] (A5); 0 for a model without friction."""
        p = self.p
        if not self.friction:
            return 0.0
        return p.mu_pst * abs(p_ch - self.d.p_amb) * p.A_pst * math.tanh(p.u_fr * v_pst / 2.0)

    def _f(self, p_ch: float, v: float, xp: float, sigma: float) -> tuple[float, float, float]:
        p, d = self.p, self.d
        V = p.V_d + xp * p.A_pst
        dp = (p.R * d.T_amb * sigma - p_ch * v * p.A_pst) / V
        F = (p_ch - d.p_amb) * p.A_pst - p.k_pst * v - p.F_l1(xp) - self.F_fr(p_ch, v)
        return dp, F / p.m_pst, v

    def rhs(self, x: np.ndarray, u: np.ndarray, mode: Mode = ()) -> np.ndarray:
        p_ch, v, xp = x.tolist()
        return np.array(self._f(p_ch, v, xp, self.sigma(u, p_ch)))

    def jac(self, x: np.ndarray, u: np.ndarray, mode: Mode = ()) -> np.ndarray:
        """Analytic Jacobian d rhs / d [p_ch, v_pst, x_pst]."""
        p, d = self.p, self.d
        p_ch, v, xp = x.tolist()
        A_l, A_e = self._areas(u)
        ml, _, dml = signed_flow_derivs(A_l, d.p_sup, d.T_amb, p_ch, d.T_amb, p.kappa, p.R)
        me, dme, _ = signed_flow_derivs(A_e, p_ch, d.T_amb, d.p_amb, d.T_amb, p.kappa, p.R)
        V = p.V_d + xp * p.A_pst
        RT = p.R * d.T_amb
        dp = (RT * (ml - me) - p_ch * v * p.A_pst) / V
        dFfr_dp = dFfr_dv = 0.0
        if self.friction:
            th = math.tanh(p.u_fr * v / 2.0)
            dFfr_dp = p.mu_pst * p.A_pst * (1.0 if p_ch >= d.p_amb else -1.0) * th
            dFfr_dv = p.mu_pst * abs(p_ch - d.p_amb) * p.A_pst * p.u_fr / 2.0 * (1.0 - th * th)
        return np.array(
            [
                [(RT * (dml - dme) - v * p.A_pst) / V, -p_ch * p.A_pst / V, -dp * p.A_pst / V],
                [(p.A_pst - dFfr_dp) / p.m_pst, (-p.k_pst - dFfr_dv) / p.m_pst, -p.dF_l1(xp) / p.m_pst],
                [0.0, 1.0, 0.0],
            ]
        )


def choked(p: Parameters, d: Disturbances, p_ch: float) -> tuple[bool, bool]:
    """Whether the load and the exhaust flow are choked at p_ch (the Pi hybrid term)."""
    Pi_c = pi_crit(p.kappa)
    return p_ch / d.p_sup < Pi_c, d.p_amb / p_ch < Pi_c
