"""M1: the 3-state simulation model (EPC_MODEL.md, paper eq. 39-43).

State ``x = [p_ch, v_pst, x_pst]``: chamber pressure [Pa, absolute], piston velocity [m/s],
piston stroke [m]. Input ``u = [m_d_sl, m_d_bl, m_d_se, m_d_be]`` (duty cycles, ideal
valves, A1). Disturbances used: ``p_sup, p_amb, T_amb`` (isothermal at T_amb, A2; the
optional polytropic exponent ``n_pol`` relaxes it: ``dp_ch/dt = n_pol [R T_amb (mdot_l -
mdot_e) - p_ch v_pst A_pst] / V``, 1 the paper's isothermal chamber, kappa an adiabatic one
filled at T_amb).
Friction is the sigmoid of A5, ``tanh(u_fr v / 2)``, with bound ``mu_pst |p_ch - p_amb| A_pst``
(the absolute value makes the printed ``(p_ch - p_amb)`` hold below ambient too).

The equations are written once, as plain scalar functions compiled with numba (``njit``,
``cache=True``): :func:`m1_rhs` and :func:`m1_jac` are the kernels the compiled solver
calls (:data:`KERNELS`); the :class:`M1` methods and :func:`sigma_v` call the same functions
from Python. Every kernel's ``.py_func`` is its readable, uncompiled reference. The kernels read the
model's constants from a flat float array ``P`` (layout: the ``P_*`` indices below), built
once per model by :func:`pack`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ._jit import kernel
from .base import Kernels, Mode, Structure, as_vector
from .clutch import chamber_volume, friction_bound, merged_load, merged_load_slope
from .deadtime import SYMBOLS as DEAD_TIME_SYMBOLS
from .deadtime import dead_times
from .faults import NOMINAL, ModelFaults
from .orifice import pi_crit, signed_flow, signed_flow_derivs
from .parameters import VALVES, Disturbances, Parameters
from .valve_coil import COIL_SYMBOLS, coils

STATE_NAMES: tuple[str, ...] = ("p_ch", "v_pst", "x_pst")
I_P_CH, I_V_PST, I_X_PST = 0, 1, 2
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

# Layout of the constants array P of M1 and M2.
(P_A_SL, P_A_BL, P_A_SE, P_A_BE, P_P_SUP, P_P_AMB, P_T_AMB, P_KAPPA, P_R, P_V_D, P_A_PST,
 P_M_PST, P_K_PST, P_MU_PST, P_U_FR, P_FRICTION, P_A0, P_A1, P_A2, P_A3, P_S_HSP,
 P_X_HSP0, P_N_POL, P_FLOOR_SL, P_FLOOR_BL, P_FLOOR_SE, P_FLOOR_BE, P_A_LEAK) = range(28)
N_P = 28
# P_FLOOR_*: each valve's area floor, P_A_LEAK the leak's effective area (models.faults; 0 nominal)


def pack(p: Parameters, d: Disturbances, friction: bool, faults: ModelFaults | None = None) -> np.ndarray:
    """The constants array P of M1 (``friction=True``) or M2 (``False``), with the physical
    ``faults`` in effect (None: nominal)."""
    f = faults or NOMINAL
    full = tuple(p.A_eff(v) for v in VALVES)
    P = np.empty(N_P)
    P[P_A_SL:P_A_BE + 1] = [a * k for a, k in zip(full, f.area_factor)]
    P[P_FLOOR_SL:P_FLOOR_BE + 1] = f.floors(full)
    P[P_A_LEAK] = f.A_leak
    P[P_P_SUP], P[P_P_AMB], P[P_T_AMB] = d.p_sup, d.p_amb, d.T_amb
    P[P_KAPPA], P[P_R], P[P_V_D], P[P_A_PST] = p.kappa, p.R, p.V_d, p.A_pst
    P[P_M_PST], P[P_K_PST], P[P_MU_PST], P[P_U_FR] = p.m_pst, p.k_pst, p.mu_pst, p.u_fr
    P[P_FRICTION] = 1.0 if friction else 0.0
    P[P_A0], P[P_A1], P[P_A2], P[P_A3] = p.a0, p.a1, p.a2, p.a3
    P[P_S_HSP], P[P_X_HSP0] = p.s_hsp, p.x_hsp0
    P[P_N_POL] = p.n_pol
    if f.p_sup is not None:
        P[P_P_SUP] = f.p_sup
    P.setflags(write=False)
    return P


# ---------------------------------------------------------------------- the equations
@kernel
def lumped_areas(u0: float, u1: float, u2: float, u3: float, A_sl: float, A_bl: float, A_se: float,
                 A_be: float) -> tuple[float, float]:
    """(A_l, A_e) [m^2]: load and exhaust effective areas opened by duty cycles u0..u3 (A1, A6)."""
    return u0 * A_sl + u1 * A_bl, u2 * A_se + u3 * A_be


@kernel
def flows(u0: float, u1: float, u2: float, u3: float, p_ch: float, A_sl: float, A_bl: float,
          A_se: float, A_be: float, p_sup: float, p_amb: float, T_amb: float, kappa: float,
          R: float) -> tuple[float, float]:
    """(mdot_l, mdot_e) [kg/s] of ideal valves with duty cycles u0..u3 (eq. 42-43).

    ``mdot_l`` flows supply -> chamber, ``mdot_e`` chamber -> ambient; both reverse sign
    when the pressure difference does. Isothermal at T_amb on both sides (A2).
    """
    A_l, A_e = lumped_areas(u0, u1, u2, u3, A_sl, A_bl, A_se, A_be)
    mdot_l = signed_flow(A_l, p_sup, T_amb, p_ch, T_amb, kappa, R)
    mdot_e = signed_flow(A_e, p_ch, T_amb, p_amb, T_amb, kappa, R)
    return mdot_l, mdot_e


@kernel
def friction_force(p_ch: float, v_pst: float, p_amb: float, mu_pst: float, A_pst: float, u_fr: float) -> float:
    """Sigmoid friction force [N] (A5): ``mu_pst |p_ch - p_amb| A_pst tanh(u_fr v / 2)``."""
    return friction_bound(p_ch, p_amb, mu_pst, A_pst) * math.tanh(u_fr * v_pst / 2.0)


@kernel
def _areas(u, P) -> tuple[float, float]:
    """(A_l, A_e) [m^2] of the model's valves under duty cycles u: each ``m_d A_eff`` (area
    factor included), at least its floor (models.faults; as :func:`lumped_areas` nominally)."""
    a0 = max(u[0] * P[P_A_SL], P[P_FLOOR_SL])
    a1 = max(u[1] * P[P_A_BL], P[P_FLOOR_BL])
    a2 = max(u[2] * P[P_A_SE], P[P_FLOOR_SE])
    a3 = max(u[3] * P[P_A_BE], P[P_FLOOR_BE])
    return a0 + a1, a2 + a3


@kernel
def _sigma(u, p_ch: float, P) -> float:
    """Net mass flow into the chamber [kg/s]: load minus exhaust minus the leak (if any)."""
    A_l, A_e = _areas(u, P)
    T_amb, kappa, R = P[P_T_AMB], P[P_KAPPA], P[P_R]
    ml = signed_flow(A_l, P[P_P_SUP], T_amb, p_ch, T_amb, kappa, R)
    me = signed_flow(A_e, p_ch, T_amb, P[P_P_AMB], T_amb, kappa, R)
    sigma = ml - me
    if P[P_A_LEAK] > 0.0:
        sigma -= signed_flow(P[P_A_LEAK], p_ch, T_amb, P[P_P_AMB], T_amb, kappa, R)
    return sigma


@kernel
def _friction(p_ch: float, v: float, P) -> float:
    if P[P_FRICTION] == 0.0:
        return 0.0
    return friction_force(p_ch, v, P[P_P_AMB], P[P_MU_PST], P[P_A_PST], P[P_U_FR])


@kernel
def drift(p_ch: float, v: float, xp: float, sigma: float, P) -> tuple[float, float, float]:
    """(dp_ch/dt, dv_pst/dt, dx_pst/dt) for valve mass flow ``sigma`` (eq. 39-40, times n_pol)."""
    V = chamber_volume(xp, P[P_V_D], P[P_A_PST])
    dp = P[P_N_POL] * (P[P_R] * P[P_T_AMB] * sigma - p_ch * v * P[P_A_PST]) / V
    F_l1 = merged_load(xp, P[P_A0], P[P_A1], P[P_A2], P[P_A3], P[P_S_HSP], P[P_X_HSP0])
    F = (p_ch - P[P_P_AMB]) * P[P_A_PST] - P[P_K_PST] * v - F_l1 - _friction(p_ch, v, P)
    return dp, F / P[P_M_PST], v


@kernel
def m1_rhs(x, u, P, out) -> None:
    """Right-hand side of M1/M2 into ``out``."""
    p_ch = x[I_P_CH]
    out[I_P_CH], out[I_V_PST], out[I_X_PST] = drift(p_ch, x[I_V_PST], x[I_X_PST], _sigma(u, p_ch, P), P)


@kernel
def m1_jac(x, u, P, J) -> None:
    """Analytic Jacobian d rhs / d [p_ch, v_pst, x_pst] into ``J``."""
    p_ch, v, xp = x[I_P_CH], x[I_V_PST], x[I_X_PST]
    A_l, A_e = _areas(u, P)
    p_sup, p_amb, T_amb, kappa, R = P[P_P_SUP], P[P_P_AMB], P[P_T_AMB], P[P_KAPPA], P[P_R]
    A_pst, m_pst = P[P_A_PST], P[P_M_PST]
    ml, _, dml = signed_flow_derivs(A_l, p_sup, T_amb, p_ch, T_amb, kappa, R)
    me, dme, _ = signed_flow_derivs(A_e, p_ch, T_amb, p_amb, T_amb, kappa, R)
    if P[P_A_LEAK] > 0.0:  # the leak is a second exhaust
        mk, dmk, _ = signed_flow_derivs(P[P_A_LEAK], p_ch, T_amb, p_amb, T_amb, kappa, R)
        me, dme = me + mk, dme + dmk
    V = chamber_volume(xp, P[P_V_D], A_pst)
    RT = R * T_amb
    n = P[P_N_POL]
    dp = n * (RT * (ml - me) - p_ch * v * A_pst) / V
    dFfr_dp = dFfr_dv = 0.0
    if P[P_FRICTION] != 0.0:
        th = math.tanh(P[P_U_FR] * v / 2.0)
        dFfr_dp = P[P_MU_PST] * A_pst * (1.0 if p_ch >= p_amb else -1.0) * th
        dFfr_dv = friction_bound(p_ch, p_amb, P[P_MU_PST], A_pst) * P[P_U_FR] / 2.0 * (1.0 - th * th)
    J[0, 0] = n * (RT * (dml - dme) - v * A_pst) / V
    J[0, 1] = -n * p_ch * A_pst / V
    J[0, 2] = -dp * A_pst / V
    J[1, 0] = (A_pst - dFfr_dp) / m_pst
    J[1, 1] = (-P[P_K_PST] - dFfr_dv) / m_pst
    J[1, 2] = -merged_load_slope(xp, P[P_A1], P[P_A2], P[P_A3], P[P_S_HSP]) / m_pst
    J[2, 0] = 0.0
    J[2, 1] = 1.0
    J[2, 2] = 0.0


@kernel
def _frozen_rhs(x, u, q, P, out) -> None:
    m1_rhs(x, u, P, out)


@kernel
def _frozen_jac(x, u, q, P, J) -> None:
    m1_jac(x, u, P, J)


KERNELS = Kernels("M1", rhs=_frozen_rhs, jac=_frozen_jac)
"""M1's and M2's kernel family (smooth: no mode, no guards; M2 is M1 without friction in P)."""


# ---------------------------------------------------------------------- Python API
def valve_mass_flows(p: Parameters, d: Disturbances, u, p_ch: float) -> tuple[float, float]:
    """(mdot_l, mdot_e) [kg/s] of ideal valves with duty cycles ``u`` (eq. 42-43).

    ``mdot_l`` flows supply -> chamber, ``mdot_e`` chamber -> ambient; both reverse sign
    when the pressure difference does.
    """
    return flows(float(u[0]), float(u[1]), float(u[2]), float(u[3]), float(p_ch),
                 p.A_eff("sl"), p.A_eff("bl"), p.A_eff("se"), p.A_eff("be"),
                 d.p_sup, d.p_amb, d.T_amb, p.kappa, p.R)


def sigma_v(p: Parameters, d: Disturbances, u, p_ch: float) -> float:
    """Total valve mass flow into the chamber [kg/s] (eq. 44), the input of M2."""
    mdot_l, mdot_e = valve_mass_flows(p, d, u, p_ch)
    return mdot_l - mdot_e


def sigma_v_bounds(p: Parameters, d: Disturbances, p_ch: float) -> tuple[float, float]:
    """Smallest and largest sigma_v [kg/s] the valves can give at p_ch (all exhaust / all load)."""
    return sigma_v(p, d, (0, 0, 1, 1), p_ch), sigma_v(p, d, (1, 1, 0, 0), p_ch)




@dataclass(frozen=True)
class M1:
    """The simplified simulation model; see the module docstring.

    ``dead_times``: (td_on, td_off) per valve [s] that the stepper applies to the duty
    commands (:mod:`epc_ros.models.deadtime`), or None when all are 0 (the paper's M1).
    ``faults``: the physical faults in effect (:mod:`epc_ros.models.faults`; None nominal),
    their extra valve delays added to the dead-times.
    ``valve_coils``: the four valves' coils when ``p.valve_coils`` is 1
    (:mod:`epc_ros.models.valve_coil`; the dead-times are then the armatures' travel
    times), else None (ideal valves, A1).
    """

    p: Parameters = field(default_factory=Parameters)
    d: Disturbances = field(default_factory=Disturbances)
    faults: ModelFaults | None = None
    name: str = "M1"
    state_names: tuple[str, ...] = STATE_NAMES
    structure: Structure = STRUCTURE
    atol: np.ndarray = field(default_factory=lambda: ATOL, repr=False)
    guard_tol: np.ndarray = field(default_factory=lambda: _NO_GUARDS, repr=False)
    P: np.ndarray = field(init=False, repr=False, compare=False)  # constants array (pack)
    friction: ClassVar[bool] = True
    kernels: ClassVar[Kernels] = KERNELS
    output_index: ClassVar[tuple[int, int]] = (I_P_CH, I_X_PST)

    def __post_init__(self) -> None:
        object.__setattr__(self, "P", pack(self.p, self.d, self.friction, self.faults))
        td = dead_times(self.p)
        if self.faults is not None:
            td = self.faults.add_delays(td)
        object.__setattr__(self, "dead_times", td)
        coil = coils(self.p, self.d) if self.p.valve_coils else None
        object.__setattr__(self, "valve_coils", coil)
        st = self.structure
        if td is not None and DEAD_TIME_SYMBOLS[0] not in st.parameters:
            # the command dead-times are parameters of this variant (size index)
            st = dataclasses.replace(st, parameters=st.parameters + DEAD_TIME_SYMBOLS)
        if coil is not None and COIL_SYMBOLS[0] not in st.parameters:
            # the coil law: its M0 parameters, the supply voltage, one switching term per valve
            st = dataclasses.replace(
                st, parameters=st.parameters + COIL_SYMBOLS, disturbances=("U_sup", *st.disturbances),
                hybrid_terms=st.hybrid_terms + tuple(f"armature_{v}" for v in VALVES))
        if self.p.n_pol != 1.0 and "n_pol" not in st.parameters:
            st = dataclasses.replace(st, parameters=st.parameters + ("n_pol",))  # A2 relaxed
        object.__setattr__(self, "structure", st)

    def with_disturbances(self, d: Disturbances) -> M1:
        return type(self)(self.p, d, faults=self.faults)

    def initial_state(self) -> np.ndarray:
        """Engaged and exhausted: p_ch = p_amb, at rest at x_pst = 0."""
        return np.array([self.d.p_amb, 0.0, 0.0])

    def outputs(self, x: np.ndarray) -> tuple[float, float]:
        return float(x[I_P_CH]), float(x[I_X_PST])

    def mode(self, x: np.ndarray, u: np.ndarray) -> Mode:
        return ()

    def guards(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray:
        return _NO_GUARDS

    def reset(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray:
        return x

    def sigma(self, u, p_ch: float) -> float:
        """Valve mass flow sigma_v [kg/s] produced by duty cycles ``u`` at p_ch (eq. 44)."""
        return _sigma(as_vector(u, 4, "u"), float(p_ch), self.P)

    def F_fr(self, p_ch: float, v_pst: float) -> float:
        """Sigmoid friction force [N] (A5); 0 for a model without friction."""
        return _friction(float(p_ch), float(v_pst), self.P)

    def rhs(self, x: np.ndarray, u: np.ndarray, mode: Mode = ()) -> np.ndarray:
        out = np.empty(3)
        m1_rhs(as_vector(x, 3, "x"), as_vector(u, 4, "u"), self.P, out)
        return out

    def jac(self, x: np.ndarray, u: np.ndarray, mode: Mode = ()) -> np.ndarray:
        """Analytic Jacobian d rhs / d [p_ch, v_pst, x_pst]."""
        J = np.empty((3, 3))
        m1_jac(as_vector(x, 3, "x"), as_vector(u, 4, "u"), self.P, J)
        return J


def choked(p: Parameters, d: Disturbances, p_ch: float) -> tuple[bool, bool]:
    """Whether the load and the exhaust flow are choked at p_ch (the Pi hybrid term)."""
    Pi_c = pi_crit(p.kappa)
    return p_ch / d.p_sup < Pi_c, d.p_amb / p_ch < Pi_c
