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
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .base import Mode, Structure, fd_jacobian
from .orifice import signed_flow
from .parameters import VALVES, Disturbances, ParameterError, Parameters

I_M_CH, I_P_CH, I_V_PST, I_X_PST = 12, 13, 14, 15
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
    disturbances=("U_sup", "p_sup", "T_sup", "p_amb", "T_amb"),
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


@dataclass(frozen=True)
class M0:
    """The detailed hybrid model; see the module docstring for states and modes."""

    p: Parameters = field(default_factory=Parameters)
    d: Disturbances = field(default_factory=Disturbances)
    name: str = "M0"
    state_names: tuple[str, ...] = STATE_NAMES
    structure: Structure = STRUCTURE

    def __post_init__(self) -> None:
        p = self.p
        for v in VALVES:
            if p.Rel * p.mu0 * math.pi * p.valve(v, "d_arm") ** 2 / 4.0 <= p.valve(v, "x_lim2"):
                raise ParameterError(
                    f"Rel: the reluctance Rel(x_lim2) of valve {v} must stay > 0 "
                    f"(Rel mu0 A_arm > x_lim2)"
                )
        valves = tuple(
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
        object.__setattr__(self, "_valves", valves)
        atol = np.array([1e-4, 1e-3, 1e-7] * 4 + [1e-9, 10.0, 1e-5, 1e-7])
        object.__setattr__(self, "atol", atol)
        object.__setattr__(
            self, "guard_tol", np.array([1e-9, 1e-9, 1e-6] * 4 + [1e-7, 1e-2, 1e-9, 1e-9])
        )
        object.__setattr__(self, "_fd_scale", np.array([1e-6, 1e3, 1e-3, 1e-6, 1e-10, 1e-10]))

    def with_disturbances(self, d: Disturbances) -> M0:
        return M0(self.p, d)

    # ------------------------------------------------------------------ state
    def initial_state(self) -> np.ndarray:
        """Engaged and exhausted: p_ch = p_amb, T_ch = T_amb, x_pst = 0, armatures seated.

        The seated armature sits at its static equilibrium on the seat, where the seat
        spring carries the return-spring pretension (x = x_lim1 - s x_0 / c1).
        """
        p, d = self.p, self.d
        x = np.zeros(16)
        for j, vd in enumerate(self._valves):
            x[3 * j + 2] = p.x_lim1 - vd.s * (vd.x_0 + p.x_lim1) / (p.c1 + vd.s)
        x[I_M_CH] = d.p_amb * p.V_d / (p.R * d.T_amb)
        x[I_P_CH] = d.p_amb
        return x

    def outputs(self, x: np.ndarray) -> tuple[float, float]:
        return float(x[I_P_CH]), float(x[I_X_PST])

    def T_ch(self, x: np.ndarray) -> float:
        """Chamber gas temperature [K] from the ideal gas law."""
        V = self.p.V_d + x[I_X_PST] * self.p.A_pst
        return float(x[I_P_CH] * V / (x[I_M_CH] * self.p.R))

    # ------------------------------------------------------------------ modes
    def _piston_forces(self, m_ch: float, p_ch: float, v: float, xp: float, pst: int) -> tuple[float, float]:
        """(F_other, F_fr_max) on the piston [N]: all forces except friction, and the bound."""
        p, d = self.p, self.d
        dp = p_ch - d.p_amb
        F_lim = 0.0
        if pst == 1:
            F_lim = p.c_pst * (xp - p.x_pst_lim1) + p.k_pst_lim * v
        elif pst == 2:
            F_lim = p.c_pst * (xp - p.x_pst_lim2) + p.k_pst_lim * v
        F_other = (
            dp * p.A_pst + p.s_hsp * (p.x_hsp0 - xp) - p.k_pst * v - F_lim - p.F_l(xp)
        )
        return F_other, p.mu_pst * abs(dp) * p.A_pst

    @staticmethod
    def _stop_guards(x: float, v: float, lo: float, hi: float, c: float, k: float) -> tuple[float, float]:
        """(g_lo, g_hi): contact with the lower stop iff g_lo < 0, with the upper iff g_hi > 0."""
        a, b = x - lo, x - hi
        tau = k / c
        return max(a, a + tau * v), min(b, b + tau * v)

    def _stop_mode(self, x: float, v: float, lo: float, hi: float, c: float, k: float) -> int:
        g_lo, g_hi = self._stop_guards(x, v, lo, hi, c, k)
        return SEAT if g_lo < 0.0 else (LIMIT if g_hi > 0.0 else FREE)

    def mode(self, x: np.ndarray, u: np.ndarray) -> Mode:
        p = self.p
        q: list[int] = []
        xs = x.tolist()
        for j, vd in enumerate(self._valves):
            i, va, xa = xs[3 * j : 3 * j + 3]
            q.append(PWM if u[j] > 0.0 else (DEMAG if i > 0.0 else OFF))
            q.append(self._stop_mode(xa, va, p.x_lim1, vd.x_lim2, p.c1, p.k1))
        v, xp = xs[I_V_PST], xs[I_X_PST]
        pst = self._stop_mode(xp, v, p.x_pst_lim1, p.x_pst_lim2, p.c_pst, p.k_pst_lim)
        if v > 0.0:
            fr = 1
        elif v < 0.0:
            fr = -1
        else:
            F_other, F_max = self._piston_forces(x[I_M_CH], x[I_P_CH], 0.0, xp, pst)
            fr = STICK if abs(F_other) <= F_max else (1 if F_other > 0.0 else -1)
        q.append(fr)
        q.append(pst)
        return tuple(q)

    def guards(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray:
        p = self.p
        g = np.ones(16)
        xs = x.tolist()
        for j, vd in enumerate(self._valves):
            i, va, xa = xs[3 * j : 3 * j + 3]
            g[3 * j], g[3 * j + 1] = self._stop_guards(xa, va, p.x_lim1, vd.x_lim2, p.c1, p.k1)
            if mode[2 * j] == DEMAG:
                g[3 * j + 2] = i
        fr, pst = mode[8], mode[9]
        v, xp = xs[I_V_PST], xs[I_X_PST]
        if fr != STICK:
            g[12] = v * fr
        else:
            F_other, F_max = self._piston_forces(x[I_M_CH], x[I_P_CH], 0.0, xp, pst)
            g[13] = F_max - abs(F_other)
        g[14], g[15] = self._stop_guards(xp, v, p.x_pst_lim1, p.x_pst_lim2, p.c_pst, p.k_pst_lim)
        return g

    def reset(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray:
        """Snap onto located switching surfaces (``mode`` is the mode before the event).

        - a demagnetised current that reached 0 stays 0;
        - a reversing piston velocity is set to 0 (then :meth:`mode` decides stick or slip);
        - an impact on a stop (free -> contact) ends with the velocity on the contact's slow
          manifold ``v = (F_ext - c delta) / (k + k_c)``: the stop's damper relaxes the
          impact in m/k_c ~ 1 ns, which the solver would otherwise resolve as numerical
          rebound.
        """
        p = self.p
        x = x.copy()
        after = self.mode(x, u)
        for j, vd in enumerate(self._valves):
            r = 3 * j
            if mode[2 * j] == DEMAG and x[r] <= 0.0:
                x[r] = 0.0
            stop = after[2 * j + 1]
            if mode[2 * j + 1] == FREE and stop != FREE:
                i, xa = x[r], x[r + 2]
                Rel_x = p.Rel - min(xa, vd.x_lim2) / vd.c
                F_ext = vd.N2 * i * i / (2.0 * Rel_x * Rel_x * vd.c) - vd.s * (xa + vd.x_0)
                c, k, lim = (p.c1, p.k1, p.x_lim1) if stop == SEAT else (p.c2, p.k2, vd.x_lim2)
                x[r + 1] = (F_ext - c * (xa - lim)) / (k + p.k)
        fr = mode[8]
        if fr != STICK and x[I_V_PST] * fr <= 0.0:
            x[I_V_PST] = 0.0
        pst = self.mode(x, u)[9]
        if mode[9] == FREE and pst != FREE:
            xp = x[I_X_PST]
            F_other, _ = self._piston_forces(x[I_M_CH], x[I_P_CH], 0.0, xp, FREE)
            lim = p.x_pst_lim1 if pst == SEAT else p.x_pst_lim2
            x[I_V_PST] = (F_other - p.c_pst * (xp - lim)) / (p.k_pst_lim + p.k_pst)
        return x

    # ------------------------------------------------------------------ dynamics
    def _valve(self, j: int, i: float, v: float, xa: float, m_d: float, ps: int, stop: int):
        """Valve j: (di/dt, dv/dt, coil voltage term E [V], Rel(x) [A/Vs]) for the frozen mode."""
        p, vd = self.p, self._valves[j]
        g = 1.0 if xa < vd.x_lim2 else 0.0  # the air gap ends at the stroke limit
        Rel_x = p.Rel - min(xa, vd.x_lim2) / vd.c
        if ps == PWM:
            E = self.d.U_sup * m_d - (vd.R_coil + p.r_DS) * i
        elif ps == DEMAG:
            E = self.d.U_sup - vd.R_coil * i - p.U_BR
        else:
            E = 0.0
        di = 0.0 if ps == OFF else -g * v * i / (Rel_x * vd.c) + Rel_x * E / vd.N2
        F_mag = vd.N2 * i * i / (2.0 * Rel_x * Rel_x * vd.c)
        if stop == SEAT:
            F_lim = p.c1 * (xa - p.x_lim1) + p.k1 * v
        elif stop == LIMIT:
            F_lim = p.c2 * (xa - vd.x_lim2) + p.k2 * v
        else:
            F_lim = 0.0
        dv = (F_mag - vd.s * (xa + vd.x_0) - p.k * v - F_lim) / vd.m
        return di, dv, E, Rel_x

    def _area(self, j: int, xa: float) -> float:
        """Flow area of valve j [m^2] (eq. 25)."""
        d = self._valves[j].d
        if xa <= self.p.x_lim1:
            return 0.0
        s = xa - self.p.x_lim1
        return math.pi * d * s if s < d / 4.0 else math.pi * d * d / 4.0

    def _dArea(self, j: int, xa: float) -> float:
        d = self._valves[j].d
        s = xa - self.p.x_lim1
        return math.pi * d if 0.0 < s < d / 4.0 else 0.0

    def _chamber(self, m_ch: float, p_ch: float, v: float, xp: float, A_l: float, A_e: float,
                 fr: int, pst: int) -> tuple[float, float, float, float]:
        """(dm_ch, dp_ch, dv_pst, dx_pst) for geometric flow areas A_l, A_e [m^2]."""
        p, d = self.p, self.d
        kappa, R = p.kappa, p.R
        V = p.V_d + xp * p.A_pst
        T_ch = p_ch * V / (m_ch * R)
        mdot_l = signed_flow(p.alpha * A_l, d.p_sup, d.T_sup, p_ch, T_ch, kappa, R)
        mdot_e = signed_flow(p.alpha * A_e, p_ch, T_ch, d.p_amb, d.T_amb, kappa, R)
        T_l = d.T_sup if mdot_l >= 0.0 else T_ch
        T_e = T_ch if mdot_e >= 0.0 else d.T_amb
        dm = mdot_l - mdot_e
        dp = (
            kappa * R * (T_l * mdot_l - T_e * mdot_e)
            - (kappa - 1.0) * p.k_ht * p.A_ht * (T_ch - d.T_amb)
            - kappa * p_ch * p.A_pst * v
        ) / V
        if fr == STICK:
            return dm, dp, 0.0, 0.0
        F_other, F_max = self._piston_forces(m_ch, p_ch, v, xp, pst)
        return dm, dp, (F_other - fr * F_max) / p.m_pst, v

    def rhs(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray:
        out = [0.0] * 16
        A_l = A_e = 0.0
        xs = x.tolist()
        for j in range(4):
            i, v, xa = xs[3 * j], xs[3 * j + 1], xs[3 * j + 2]
            di, dv, _, _ = self._valve(j, i, v, xa, u[j], mode[2 * j], mode[2 * j + 1])
            out[3 * j], out[3 * j + 1], out[3 * j + 2] = di, dv, v
            if j < 2:
                A_l += self._area(j, xa)
            else:
                A_e += self._area(j, xa)
        out[12:16] = self._chamber(xs[12], xs[13], xs[14], xs[15], A_l, A_e, mode[8], mode[9])
        return np.array(out)

    def jac(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray:
        """Jacobian for the frozen mode: analytic valve blocks, chamber by differences."""
        p = self.p
        J = np.zeros((16, 16))
        xs = x.tolist()
        A_l = A_e = 0.0
        for j, vd in enumerate(self._valves):
            i, v, xa = xs[3 * j], xs[3 * j + 1], xs[3 * j + 2]
            ps, stop = mode[2 * j], mode[2 * j + 1]
            _, _, E, Rel_x = self._valve(j, i, v, xa, u[j], ps, stop)
            c, N2, r = vd.c, vd.N2, 3 * j
            g = 1.0 if xa < vd.x_lim2 else 0.0
            if ps != OFF:
                dE_di = -(vd.R_coil + p.r_DS) if ps == PWM else -vd.R_coil
                J[r, r] = -g * v / (Rel_x * c) + Rel_x * dE_di / N2
                J[r, r + 1] = -g * i / (Rel_x * c)
                J[r, r + 2] = g * (-v * i / (Rel_x * Rel_x * c * c) - E / (c * N2))
            kc, cc = {SEAT: (p.k1, p.c1), LIMIT: (p.k2, p.c2)}.get(stop, (0.0, 0.0))
            J[r + 1, r] = N2 * i / (Rel_x * Rel_x * c) / vd.m
            J[r + 1, r + 1] = (-p.k - kc) / vd.m
            J[r + 1, r + 2] = (g * N2 * i * i / (c * c * Rel_x ** 3) - vd.s - cc) / vd.m
            J[r + 2, r + 1] = 1.0
            if j < 2:
                A_l += self._area(j, xa)
            else:
                A_e += self._area(j, xa)
        fr, pst = mode[8], mode[9]
        z = np.array(xs[12:16] + [A_l, A_e])

        def chamber(y: np.ndarray) -> np.ndarray:
            return np.array(self._chamber(y[0], y[1], y[2], y[3], y[4], y[5], fr, pst))

        Jc = fd_jacobian(chamber, z, chamber(z), self._fd_scale)
        J[12:16, 12:16] = Jc[:, :4]
        for j in range(4):
            dA = self._dArea(j, xs[3 * j + 2])
            if dA:
                J[12:16, 3 * j + 2] = Jc[:, 4 if j < 2 else 5] * dA
        return J
