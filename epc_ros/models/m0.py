"""M0: the detailed 16-state hybrid EPC model (EPC_MODEL.md, paper eq. 5-31).

State ``x = [i_sl v_sl x_sl  i_bl v_bl x_bl  i_se v_se x_se  i_be v_be x_be  m_ch p_ch v_pst x_pst]``:
coil currents i [A], armature velocities v [m/s] and strokes x [m] of the four valves,
chamber air mass m_ch [kg], chamber pressure p_ch [Pa, absolute], piston velocity
v_pst [m/s] and stroke x_pst [m]. Input ``u = [m_d_sl, m_d_bl, m_d_se, m_d_be]`` (PWM duty
cycles, averaged by the power stage). Disturbances ``[U_sup, p_sup, T_sup, p_amb, T_amb]``.

Discrete mode (frozen over a solver step), per valve ``(power stage, stop)`` then
``(friction, piston stop)``:

- reluctance ``Rel(x) = Rel - min(x, x_lim2)/(mu0 A_arm)``: the penalty stop's penetration
  is contact compliance, not a smaller air gap (without the clamp the magnetic force of a
  big valve held open outgrows the stop stiffness and drives Rel(x) negative after ~2 s);
- power stage (eq. 23): 0 PWM (m_d > 0), 1 fast demagnetisation (m_d = 0, i > 0), 2 off;
- stop contact (eq. 24): 0 free, 1 seat contact, 2 stroke-limit contact. Contact means
  "inside the stop and the spring-damper force pushes": the stop is unilateral, it never
  pulls. Its guard ``max(x - x_lim1, (x - x_lim1) + (k1/c1) v)`` (seat; ``min`` for the
  limit) is continuous and changes sign exactly where contact begins or ends;
- friction (eq. 30): 0 stick (v_pst = 0 exactly, other forces within the friction bound),
  +1 / -1 slip in that direction;
- piston stop contact: 0 free, 1 lower, 2 upper (unilateral, as for the valves).

The flow area (eq. 25) and the choke condition (Pi_l, Pi_e) are continuous in the state
and are evaluated directly; they only kink.

The equations are written once, as plain scalar functions compiled with numba (``njit``,
``cache=True``): :func:`m0_mode`, :func:`m0_rhs`, :func:`m0_jac`, :func:`m0_guards` and
:func:`m0_reset` are the kernels the compiled solver calls, and the :class:`M0` methods call
the same functions from Python (:data:`KERNELS` gives them to the solver). Every kernel's
``.py_func`` is its readable, uncompiled reference. Constants come from a flat float array
``P`` (layout: the ``G_*`` indices, per valve ``j`` at ``P_VALVE + j * N_PV``), built once
per model by :func:`pack`; the mode is an int array of N_MODE (layout: the ``Q_*``
indices), the guards a float array of N_GUARDS (the ``GUARD_*`` indices).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ._jit import copy_into, fill, kernel
from .base import Kernels, Mode, Structure, as_vector
from .clutch import chamber_volume, clutch_load, friction_bound
from .faults import NOMINAL, ModelFaults
from .orifice import signed_flow
from .parameters import DISTURBANCES, VALVES, Disturbances, ParameterError, Parameters

I_M_CH, I_P_CH, I_V_PST, I_X_PST = 12, 13, 14, 15
N_X = 16  # states: 3 per valve (i, v, x), then the four above
PWM, DEMAG, OFF = 0, 1, 2
FREE, SEAT, LIMIT = 0, 1, 2
STICK = 0

STATE_NAMES: tuple[str, ...] = tuple(
    f"{q}_{v}" for v in VALVES for q in ("i", "v", "x")
) + ("m_ch", "p_ch", "v_pst", "x_pst")

STRUCTURE = Structure(
    balance_volumes=tuple(f"{q}_{v}" for v in VALVES for q in ("coil", "armature"))
    + ("chamber", "piston"),
    control_inputs=tuple(f"m_d_{v}" for v in VALVES),
    disturbances=DISTURBANCES,
    parameters=(
        "kappa", "mu0", "R", "r_DS", "U_BR",
        "d_small", "d_big", "d_arm_small", "d_arm_big", "s_small", "s_big",
        "x_0_small", "x_0_big", "x_lim1", "x_lim2_small", "x_lim2_big", "m_small", "m_big",
        "N_small", "N_big", "R_coil_small", "R_coil_big", "Rel", "alpha", "k",
        "c1", "c2", "k1", "k2", "s_hsp", "x_hsp0", "A_pst", "V_d", "m_pst", "k_ht", "A_ht",
        "k_pst", "mu_pst", "x_pst_lim1", "x_pst_lim2", "c_pst", "k_pst_lim",
        "a0", "a1", "a2", "a3",
    ),
    hybrid_terms=tuple(f"power_stage_{v}" for v in VALVES)
    + tuple(f"stop_area_{v}" for v in VALVES)
    + ("Pi_l", "Pi_e", "piston_stop", "friction"),
    relative_degree=6,  # u -> i -> v_xx -> x_xx -> p_ch -> v_pst -> x_pst
)


# Layout of the constants array P of M0: disturbances and shared parameters, the
# finite-difference scales of the chamber block, then N_PV constants per valve.
(G_U_SUP, G_P_SUP, G_T_SUP, G_P_AMB, G_T_AMB, G_KAPPA, G_R, G_R_DS, G_U_BR, G_REL, G_ALPHA,
 G_K, G_C1, G_C2, G_K1, G_K2, G_X_LIM1, G_S_HSP, G_X_HSP0, G_A_PST, G_V_D, G_M_PST, G_K_HT,
 G_A_HT, G_K_PST, G_MU_PST, G_X_PST_LIM1, G_X_PST_LIM2, G_C_PST, G_K_PST_LIM, G_A0, G_A1, G_A2,
 G_A3) = range(34)
P_FD = 34  # 6 scales of the chamber block's difference quotients
FD_SCALE = (1e-6, 1e3, 1e-3, 1e-6, 1e-10, 1e-10)
P_VALVE = 40
V_C, V_N2, V_R_COIL, V_S, V_X_0, V_M, V_D, V_X_LIM2, V_AF, V_AMIN = range(10)  # c = mu0 A_arm [Vs m/A]
N_PV = 10  # V_AF, V_AMIN: the valve's area factor and floor (models.faults; 1 and 0 nominal)
P_LEAK = P_VALVE + 4 * N_PV  # effective leak area chamber -> ambient [m^2] (0 nominal)
N_P = P_LEAK + 1
# Layout of the mode array q (N_MODE ints): per valve j, q[Q_POWER + 2 j] (PWM, DEMAG, OFF)
# and q[Q_ARMATURE + 2 j] (FREE, SEAT, LIMIT); then the piston's friction (STICK, +1, -1) and
# stop (FREE, SEAT, LIMIT).
Q_POWER, Q_ARMATURE, Q_FRICTION, Q_PISTON_STOP = 0, 1, 8, 9
N_MODE = 10
# Layout of the guard array g (N_GUARDS): per valve j, g[GUARD_ARMATURE_STOPS + 3 j] and the
# next (the armature's two stops), g[GUARD_DEMAG + 3 j] (the current while demagnetising); then the
# piston's slip velocity, its stick margin and its two stops.
GUARD_ARMATURE_STOPS, GUARD_DEMAG, GUARD_SLIP, GUARD_STICK, GUARD_PISTON_STOPS = 0, 2, 12, 13, 14
N_GUARDS = 16


@dataclass(frozen=True)
class _Valve:
    """Per-valve constants derived from the parameters."""

    c: float  # mu0 A_arm [Vs m/A]
    N2: float
    R_coil: float
    s: float
    x_0: float
    m: float
    d: float
    x_lim2: float


def _valve_constants(p: Parameters) -> tuple[_Valve, ...]:
    return tuple(
        _Valve(
            c=p.mu0 * math.pi * p.valve(v, "d_arm") ** 2 / 4.0,
            N2=p.valve(v, "N") ** 2,
            R_coil=p.valve(v, "R_coil"),
            s=p.valve(v, "s"),
            x_0=p.valve(v, "x_0"),
            m=p.valve(v, "m"),
            d=p.valve(v, "d"),
            x_lim2=p.valve(v, "x_lim2"),
        )
        for v in VALVES
    )


def pack(p: Parameters, d: Disturbances, valves: tuple[_Valve, ...],
         faults: ModelFaults | None = None) -> np.ndarray:
    """The constants array P of M0, with the physical ``faults`` in effect (None: nominal)."""
    f = faults or NOMINAL
    floors = f.floors(tuple(math.pi * vd.d ** 2 / 4.0 for vd in valves))
    P = np.empty(N_P)
    P[:G_A3 + 1] = [
        d.U_sup, d.p_sup, d.T_sup, d.p_amb, d.T_amb, p.kappa, p.R, p.r_DS, p.U_BR, p.Rel,
        p.alpha, p.k, p.c1, p.c2, p.k1, p.k2, p.x_lim1, p.s_hsp, p.x_hsp0, p.A_pst, p.V_d,
        p.m_pst, p.k_ht, p.A_ht, p.k_pst, p.mu_pst, p.x_pst_lim1, p.x_pst_lim2, p.c_pst,
        p.k_pst_lim, p.a0, p.a1, p.a2, p.a3,
    ]
    P[P_FD:P_FD + 6] = FD_SCALE
    for j, vd in enumerate(valves):
        P[P_VALVE + j * N_PV:P_VALVE + (j + 1) * N_PV] = [
            vd.c, vd.N2, vd.R_coil, vd.s, vd.x_0, vd.m, vd.d, vd.x_lim2, f.area_factor[j], floors[j]]
    P[P_LEAK] = f.A_leak
    if f.p_sup is not None:
        P[G_P_SUP] = f.p_sup
    P.setflags(write=False)
    return P


# ---------------------------------------------------------------------- the equations
@kernel
def stop_guards(x: float, v: float, lo: float, hi: float, c: float, k: float) -> tuple[float, float]:
    """(g_lo, g_hi): contact with the lower stop iff g_lo < 0, with the upper iff g_hi > 0."""
    a, b = x - lo, x - hi
    tau = k / c
    return max(a, a + tau * v), min(b, b + tau * v)


@kernel
def stop_mode(x: float, v: float, lo: float, hi: float, c: float, k: float) -> int:
    """FREE, SEAT (lower stop) or LIMIT (upper stop) contact."""
    g_lo, g_hi = stop_guards(x, v, lo, hi, c, k)
    return SEAT if g_lo < 0.0 else (LIMIT if g_hi > 0.0 else FREE)


@kernel
def piston_forces(m_ch: float, p_ch: float, v: float, xp: float, pst: int, P) -> tuple[float, float]:
    """(F_other, F_fr_max) on the piston [N]: all forces except friction, and the bound."""
    dp = p_ch - P[G_P_AMB]
    F_lim = 0.0
    if pst == 1:
        F_lim = P[G_C_PST] * (xp - P[G_X_PST_LIM1]) + P[G_K_PST_LIM] * v
    elif pst == 2:
        F_lim = P[G_C_PST] * (xp - P[G_X_PST_LIM2]) + P[G_K_PST_LIM] * v
    F_other = (
        dp * P[G_A_PST] + P[G_S_HSP] * (P[G_X_HSP0] - xp) - P[G_K_PST] * v - F_lim
        - clutch_load(xp, P[G_A0], P[G_A1], P[G_A2], P[G_A3])
    )
    return F_other, friction_bound(p_ch, P[G_P_AMB], P[G_MU_PST], P[G_A_PST])


@kernel
def m0_mode(x, u, P, q) -> None:
    """The discrete mode at (x, u) into the int array ``q`` (length N_MODE)."""
    for j in range(4):
        b = P_VALVE + j * N_PV
        i, va, xa = x[3 * j], x[3 * j + 1], x[3 * j + 2]
        q[Q_POWER + 2 * j] = PWM if u[j] > 0.0 else (DEMAG if i > 0.0 else OFF)
        q[Q_ARMATURE + 2 * j] = stop_mode(xa, va, P[G_X_LIM1], P[b + V_X_LIM2], P[G_C1], P[G_K1])
    v, xp = x[I_V_PST], x[I_X_PST]
    pst = stop_mode(xp, v, P[G_X_PST_LIM1], P[G_X_PST_LIM2], P[G_C_PST], P[G_K_PST_LIM])
    if v > 0.0:
        fr = 1
    elif v < 0.0:
        fr = -1
    else:
        F_other, F_max = piston_forces(x[I_M_CH], x[I_P_CH], 0.0, xp, pst, P)
        fr = STICK if abs(F_other) <= F_max else (1 if F_other > 0.0 else -1)
    q[Q_FRICTION] = fr
    q[Q_PISTON_STOP] = pst


@kernel
def m0_guards(x, u, q, P, g) -> None:
    """Guard functions for the frozen mode ``q`` into ``g`` (N_GUARDS; 1 where unused)."""
    fill(g, 1.0)
    for j in range(4):
        b = P_VALVE + j * N_PV
        g[GUARD_ARMATURE_STOPS + 3 * j], g[GUARD_ARMATURE_STOPS + 3 * j + 1] = stop_guards(
            x[3 * j + 2], x[3 * j + 1], P[G_X_LIM1], P[b + V_X_LIM2], P[G_C1], P[G_K1])
        if q[Q_POWER + 2 * j] == DEMAG:
            g[GUARD_DEMAG + 3 * j] = x[3 * j]
    fr, pst = q[Q_FRICTION], q[Q_PISTON_STOP]
    v, xp = x[I_V_PST], x[I_X_PST]
    if fr != STICK:
        g[GUARD_SLIP] = v * fr
    else:
        F_other, F_max = piston_forces(x[I_M_CH], x[I_P_CH], 0.0, xp, pst, P)
        g[GUARD_STICK] = F_max - abs(F_other)
    g[GUARD_PISTON_STOPS], g[GUARD_PISTON_STOPS + 1] = stop_guards(xp, v, P[G_X_PST_LIM1], P[G_X_PST_LIM2],
                                                                   P[G_C_PST], P[G_K_PST_LIM])


@kernel
def m0_reset(x, u, q, P, out) -> None:
    """Snap onto located switching surfaces (``q`` is the mode before the event) into ``out``.

    - a demagnetised current that reached 0 stays 0;
    - a reversing piston velocity is set to 0 (then the mode decides stick or slip);
    - an impact on a stop (free -> contact) ends with the velocity on the contact's slow
      manifold ``v = (F_ext - c delta) / (k + k_c)``: the stop's damper relaxes the
      impact in m/k_c ~ 1 ns, which the solver would otherwise resolve as numerical
      rebound.
    """
    copy_into(out, x)
    after = np.empty(N_MODE, np.int64)
    m0_mode(out, u, P, after)
    for j in range(4):
        r, b = 3 * j, P_VALVE + j * N_PV
        if q[Q_POWER + 2 * j] == DEMAG and out[r] <= 0.0:
            out[r] = 0.0
        stop = after[Q_ARMATURE + 2 * j]
        if q[Q_ARMATURE + 2 * j] == FREE and stop != FREE:
            i, xa = out[r], out[r + 2]
            c, x_lim2 = P[b + V_C], P[b + V_X_LIM2]
            Rel_x = P[G_REL] - min(xa, x_lim2) / c
            F_ext = P[b + V_N2] * i * i / (2.0 * Rel_x * Rel_x * c) - P[b + V_S] * (xa + P[b + V_X_0])
            if stop == SEAT:
                cc, kc, lim = P[G_C1], P[G_K1], P[G_X_LIM1]
            else:
                cc, kc, lim = P[G_C2], P[G_K2], x_lim2
            out[r + 1] = (F_ext - cc * (xa - lim)) / (kc + P[G_K])
    fr = q[Q_FRICTION]
    if fr != STICK and out[I_V_PST] * fr <= 0.0:
        out[I_V_PST] = 0.0
    m0_mode(out, u, P, after)
    pst = after[Q_PISTON_STOP]
    if q[Q_PISTON_STOP] == FREE and pst != FREE:
        xp = out[I_X_PST]
        F_other, _ = piston_forces(out[I_M_CH], out[I_P_CH], 0.0, xp, FREE, P)
        lim = P[G_X_PST_LIM1] if pst == SEAT else P[G_X_PST_LIM2]
        out[I_V_PST] = (F_other - P[G_C_PST] * (xp - lim)) / (P[G_K_PST_LIM] + P[G_K_PST])


@kernel
def valve(i: float, v: float, xa: float, m_d: float, ps: int, stop: int, P,
          b: int) -> tuple[float, float, float, float]:
    """Valve with constants at P[b:]: (di/dt, dv/dt, coil voltage term E [V], Rel(x) [A/Vs])."""
    c, N2, x_lim2 = P[b + V_C], P[b + V_N2], P[b + V_X_LIM2]
    g = 1.0 if xa < x_lim2 else 0.0  # the air gap ends at the stroke limit
    Rel_x = P[G_REL] - min(xa, x_lim2) / c
    if ps == PWM:
        E = P[G_U_SUP] * m_d - (P[b + V_R_COIL] + P[G_R_DS]) * i
    elif ps == DEMAG:
        E = P[G_U_SUP] - P[b + V_R_COIL] * i - P[G_U_BR]
    else:
        E = 0.0
    di = 0.0 if ps == OFF else -g * v * i / (Rel_x * c) + Rel_x * E / N2
    F_mag = N2 * i * i / (2.0 * Rel_x * Rel_x * c)
    if stop == SEAT:
        F_lim = P[G_C1] * (xa - P[G_X_LIM1]) + P[G_K1] * v
    elif stop == LIMIT:
        F_lim = P[G_C2] * (xa - x_lim2) + P[G_K2] * v
    else:
        F_lim = 0.0
    dv = (F_mag - P[b + V_S] * (xa + P[b + V_X_0]) - P[G_K] * v - F_lim) / P[b + V_M]
    return di, dv, E, Rel_x


@kernel
def area(xa: float, d: float, x_lim1: float) -> float:
    """Flow area of a valve with inlet diameter d [m^2] (eq. 25)."""
    if xa <= x_lim1:
        return 0.0
    s = xa - x_lim1
    return math.pi * d * s if s < d / 4.0 else math.pi * d * d / 4.0


@kernel
def area_slope(xa: float, d: float, x_lim1: float) -> float:
    """d area / d x [m]."""
    s = xa - x_lim1
    return math.pi * d if 0.0 < s < d / 4.0 else 0.0


@kernel
def valve_area(xa: float, P, b: int) -> tuple[float, float]:
    """(flow area [m^2], d area / d x [m]) of the valve with constants at P[b:]: eq. 25 times
    its area factor, at least its floor (models.faults; the identity when nominal)."""
    d, x_lim1, f = P[b + V_D], P[G_X_LIM1], P[b + V_AF]
    a = area(xa, d, x_lim1) * f
    if a < P[b + V_AMIN]:
        return P[b + V_AMIN], 0.0
    return a, area_slope(xa, d, x_lim1) * f


@kernel
def chamber(m_ch: float, p_ch: float, v: float, xp: float, A_l: float, A_e: float, fr: int,
            pst: int, P) -> tuple[float, float, float, float]:
    """(dm_ch, dp_ch, dv_pst, dx_pst) for geometric flow areas A_l, A_e [m^2], with the
    leak (effective area P[P_LEAK], chamber -> ambient like the exhaust) when there is one."""
    kappa, R, T_amb = P[G_KAPPA], P[G_R], P[G_T_AMB]
    V = chamber_volume(xp, P[G_V_D], P[G_A_PST])
    T_ch = p_ch * V / (m_ch * R)
    mdot_l = signed_flow(P[G_ALPHA] * A_l, P[G_P_SUP], P[G_T_SUP], p_ch, T_ch, kappa, R)
    mdot_e = signed_flow(P[G_ALPHA] * A_e, p_ch, T_ch, P[G_P_AMB], T_amb, kappa, R)
    T_l = P[G_T_SUP] if mdot_l >= 0.0 else T_ch
    T_e = T_ch if mdot_e >= 0.0 else T_amb
    dm = mdot_l - mdot_e
    H_out = T_e * mdot_e  # enthalpy leaving / (kappa R)
    if P[P_LEAK] > 0.0:
        mdot_k = signed_flow(P[P_LEAK], p_ch, T_ch, P[G_P_AMB], T_amb, kappa, R)
        dm -= mdot_k
        H_out += (T_ch if mdot_k >= 0.0 else T_amb) * mdot_k
    dp = (
        kappa * R * (T_l * mdot_l - H_out)
        - (kappa - 1.0) * P[G_K_HT] * P[G_A_HT] * (T_ch - T_amb)
        - kappa * p_ch * P[G_A_PST] * v
    ) / V
    if fr == STICK:
        return dm, dp, 0.0, 0.0
    F_other, F_max = piston_forces(m_ch, p_ch, v, xp, pst, P)
    return dm, dp, (F_other - fr * F_max) / P[G_M_PST], v


@kernel
def _areas(x, P) -> tuple[float, float]:
    A_l = 0.0
    A_e = 0.0
    for j in range(4):
        a, _ = valve_area(x[3 * j + 2], P, P_VALVE + j * N_PV)
        if j < 2:
            A_l += a
        else:
            A_e += a
    return A_l, A_e


@kernel
def m0_rhs(x, u, q, P, out) -> None:
    """Right-hand side for the frozen mode ``q`` into ``out``."""
    for j in range(4):
        v = x[3 * j + 1]
        di, dv, _, _ = valve(x[3 * j], v, x[3 * j + 2], u[j], q[Q_POWER + 2 * j], q[Q_ARMATURE + 2 * j], P,
                             P_VALVE + j * N_PV)
        out[3 * j], out[3 * j + 1], out[3 * j + 2] = di, dv, v
    A_l, A_e = _areas(x, P)
    out[I_M_CH], out[I_P_CH], out[I_V_PST], out[I_X_PST] = chamber(
        x[I_M_CH], x[I_P_CH], x[I_V_PST], x[I_X_PST], A_l, A_e, q[Q_FRICTION], q[Q_PISTON_STOP], P)


@kernel
def m0_jac(x, u, q, P, J) -> None:
    """Jacobian for the frozen mode ``q`` into ``J``: analytic valve blocks; the chamber and
    piston block by forward differences in (m_ch, p_ch, v_pst, x_pst, A_l, A_e), the flow
    areas' own slopes chained in analytically."""
    fill(J, 0.0)
    for j in range(4):
        r, b = 3 * j, P_VALVE + j * N_PV
        i, v, xa = x[r], x[r + 1], x[r + 2]
        ps, stop = q[Q_POWER + 2 * j], q[Q_ARMATURE + 2 * j]
        _, _, E, Rel_x = valve(i, v, xa, u[j], ps, stop, P, b)
        c, N2, m = P[b + V_C], P[b + V_N2], P[b + V_M]
        g = 1.0 if xa < P[b + V_X_LIM2] else 0.0
        if ps != OFF:
            dE_di = -(P[b + V_R_COIL] + P[G_R_DS]) if ps == PWM else -P[b + V_R_COIL]
            J[r, r] = -g * v / (Rel_x * c) + Rel_x * dE_di / N2
            J[r, r + 1] = -g * i / (Rel_x * c)
            J[r, r + 2] = g * (-v * i / (Rel_x * Rel_x * c * c) - E / (c * N2))
        if stop == SEAT:
            kc, cc = P[G_K1], P[G_C1]
        elif stop == LIMIT:
            kc, cc = P[G_K2], P[G_C2]
        else:
            kc, cc = 0.0, 0.0
        J[r + 1, r] = N2 * i / (Rel_x * Rel_x * c) / m
        J[r + 1, r + 1] = (-P[G_K] - kc) / m
        J[r + 1, r + 2] = (g * N2 * i * i / (c * c * Rel_x ** 3.0) - P[b + V_S] - cc) / m
        J[r + 2, r + 1] = 1.0
    fr, pst = q[Q_FRICTION], q[Q_PISTON_STOP]
    A_l, A_e = _areas(x, P)
    z = np.empty(6)  # the chamber block's arguments (m_ch, p_ch, v_pst, x_pst, A_l, A_e)
    for col in range(4):
        z[col] = x[I_M_CH + col]
    z[4], z[5] = A_l, A_e
    f0 = np.empty(4)
    f0[0], f0[1], f0[2], f0[3] = chamber(z[0], z[1], z[2], z[3], z[4], z[5], fr, pst, P)
    Jc = np.empty((4, 6))
    zj = np.empty(6)
    fj = np.empty(4)
    for col in range(6):
        h = 1e-7 * max(abs(z[col]), P[P_FD + col])
        copy_into(zj, z)
        zj[col] += h
        fj[0], fj[1], fj[2], fj[3] = chamber(zj[0], zj[1], zj[2], zj[3], zj[4], zj[5], fr, pst, P)
        for row in range(4):
            Jc[row, col] = (fj[row] - f0[row]) / h
    for row in range(4):
        for col in range(4):
            J[I_M_CH + row, I_M_CH + col] = Jc[row, col]
    for j in range(4):
        _, dA = valve_area(x[3 * j + 2], P, P_VALVE + j * N_PV)
        if dA:
            for row in range(4):
                J[I_M_CH + row, 3 * j + 2] = Jc[row, 4 if j < 2 else 5] * dA


KERNELS = Kernels("M0", rhs=m0_rhs, jac=m0_jac, mode=m0_mode, guards=m0_guards, reset=m0_reset, n_mode=N_MODE)
"""M0's kernel family (the compiled solver's view of the model)."""


# ---------------------------------------------------------------------- the model
def _x(x) -> np.ndarray:
    return as_vector(x, N_X, "x")


def _u(u) -> np.ndarray:
    return as_vector(u, 4, "u")


def _q(mode) -> np.ndarray:
    return as_vector(mode, N_MODE, "mode", np.int64)



@dataclass(frozen=True)
class M0:
    """The detailed hybrid model; see the module docstring for states and modes.

    ``faults``: the physical faults in effect (:mod:`epc_ros.models.faults`; None nominal).
    Their extra valve delays make ``dead_times``, which the stepper applies to the duty
    commands as for M1/M2 (None without them).
    """

    p: Parameters = field(default_factory=Parameters)
    d: Disturbances = field(default_factory=Disturbances)
    faults: ModelFaults | None = None
    name: str = "M0"
    state_names: tuple[str, ...] = STATE_NAMES
    structure: Structure = STRUCTURE
    P: np.ndarray = field(init=False, repr=False, compare=False)  # constants array (pack)
    _valves: np.ndarray = field(init=False, repr=False, compare=False)  # per-valve constants
    kernels: ClassVar[Kernels] = KERNELS
    output_index: ClassVar[tuple[int, int]] = (I_P_CH, I_X_PST)

    def __post_init__(self) -> None:
        p = self.p
        for v in VALVES:
            if p.Rel * p.mu0 * math.pi * p.valve(v, "d_arm") ** 2 / 4.0 <= p.valve(v, "x_lim2"):
                raise ParameterError(
                    f"Rel: the reluctance Rel(x_lim2) of valve {v} must stay > 0 "
                    f"(Rel mu0 A_arm > x_lim2)"
                )
        valves = _valve_constants(p)
        object.__setattr__(self, "_valves", valves)
        object.__setattr__(self, "P", pack(p, self.d, valves, self.faults))
        object.__setattr__(self, "dead_times", None if self.faults is None else self.faults.add_delays(None))
        atol = np.array([1e-4, 1e-3, 1e-7] * 4 + [1e-9, 10.0, 1e-5, 1e-7])
        object.__setattr__(self, "atol", atol)
        object.__setattr__(
            self, "guard_tol", np.array([1e-9, 1e-9, 1e-6] * 4 + [1e-7, 1e-2, 1e-9, 1e-9])
        )

    def with_disturbances(self, d: Disturbances) -> M0:
        return M0(self.p, d, faults=self.faults)

    # ------------------------------------------------------------------ state
    def initial_state(self) -> np.ndarray:
        """Engaged and exhausted: p_ch = p_amb, T_ch = T_amb, x_pst = 0, armatures seated.

        The seated armature sits at its static equilibrium on the seat, where the seat
        spring carries the return-spring pretension (x = x_lim1 - s x_0 / c1).
        """
        p, d = self.p, self.d
        x = np.zeros(N_X)
        for j, vd in enumerate(self._valves):
            x[3 * j + 2] = p.x_lim1 - vd.s * (vd.x_0 + p.x_lim1) / (p.c1 + vd.s)
        x[I_M_CH] = d.p_amb * p.V_d / (p.R * d.T_amb)
        x[I_P_CH] = d.p_amb
        return x

    def outputs(self, x: np.ndarray) -> tuple[float, float]:
        return float(x[I_P_CH]), float(x[I_X_PST])

    def T_ch(self, x: np.ndarray) -> float:
        """Chamber gas temperature [K] from the ideal gas law."""
        V = chamber_volume(float(x[I_X_PST]), self.p.V_d, self.p.A_pst)
        return float(x[I_P_CH] * V / (x[I_M_CH] * self.p.R))

    # ------------------------------------------------------------------ Python API
    def _piston_forces(self, m_ch: float, p_ch: float, v: float, xp: float, pst: int) -> tuple[float, float]:
        """(F_other, F_fr_max) on the piston [N]: all forces except friction, and the bound."""
        return piston_forces(float(m_ch), float(p_ch), float(v), float(xp), int(pst), self.P)

    def mode(self, x: np.ndarray, u: np.ndarray) -> Mode:
        q = np.empty(N_MODE, np.int64)
        m0_mode(_x(x), _u(u), self.P, q)
        return tuple(q.tolist())

    def guards(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray:
        g = np.empty(N_GUARDS)
        m0_guards(_x(x), _u(u), _q(mode), self.P, g)
        return g

    def reset(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray:
        """Snap onto located switching surfaces (``mode`` is the mode before the event);
        see :func:`m0_reset`."""
        out = np.empty(N_X)
        m0_reset(_x(x), _u(u), _q(mode), self.P, out)
        return out

    def rhs(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray:
        out = np.empty(N_X)
        m0_rhs(_x(x), _u(u), _q(mode), self.P, out)
        return out

    def jac(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray:
        """Jacobian for the frozen mode; see :func:`m0_jac`."""
        J = np.empty((N_X, N_X))
        m0_jac(_x(x), _u(u), _q(mode), self.P, J)
        return J
