"""Valve coils of M1/M2 (beyond the paper): A1's ideal valves replaced by M0's switching law.

With ``valve_coils = 1`` each valve of M1/M2 is open or shut as its solenoid makes it, not as
its duty command is. The coil current follows M0's power stage (eq. 5, 23) with the armature
held at the seat (shut) or at the stroke limit (open), i.e. an RL circuit of inductance
``L = N^2 / Rel(x)`` (``Rel(x) = Rel - x / (mu0 A_arm)``):

- on (``m_d > 0``): ``L di/dt = m_d U_sup - (R_coil + r_DS) i`` (the averaged power stage);
- off (``m_d = 0``): ``L di/dt = U_sup - U_BR - R_coil i`` (fast demagnetisation) down to 0.

The armature snaps open once the magnetic force at the seat exceeds the spring pretension,
``i > i_pull = sqrt(2 mu0 A_arm s x_0) Rel / N``, and back once the force at the stroke limit
falls below the spring's, ``i < i_rel = sqrt(2 mu0 A_arm s (x_lim2 + x_0)) Rel(x_lim2) / N``
(eq. 6 at rest). The flow follows the armature after its travel time: ``td_off_v`` when
closing; ``td_on_v / sqrt(i_inf / i_pull - 1)`` when opening, with ``i_inf`` the current the
drive tends to (``td_on_v`` is the travel time at twice the pull-in current; a weak pull
moves the armature slowly, as in M0, where this law holds within 10 % from duty 0.17 to 1).
The dead-times thus become the armatures' travel times. An open valve passes its full
area (duty 1 in eq. 42-43), a shut one none. A held duty below ``i_pull / I_max`` (about
0.30 for the small valves, 0.17 for the big ones) therefore never opens the valve, one above
it opens it fully, later the closer it is; the closing delay grows with the current the
valve was on with. Fast PWM reaches the coil as its edges, as in M0.

Between command changes the current is an exponential in closed form, so, as with the
plain dead-times (:mod:`epc_ros.models.deadtime`), there are no new states: per valve the
stepper keeps the current at the last command change and the pending flow changes.
Every constant comes from M0's parameters (EPC_MODEL.md) and the supply voltage U_sup.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from .deadtime import T_SNAP, CommandDelay
from .parameters import VALVES, Disturbances, ParameterError, Parameters

COIL_SYMBOLS: tuple[str, ...] = tuple(
    f"{s}_{size}" for size in ("small", "big") for s in ("N", "R_coil", "d_arm", "s", "x_0", "x_lim2")
) + ("Rel", "mu0", "r_DS", "U_BR", "x_lim1")
"""The M0 parameters the coil law uses (size index of a model with ``valve_coils``)."""

RHO_MIN = 0.01
"""Smallest pull-in overdrive ``i_inf / i_pull - 1`` the travel law uses (at most 10 td_on)."""


@dataclass(frozen=True)
class Coil:
    """One valve's coil: inductances shut/open [H], on/off resistances [Ohm], full current,
    pull-in and release currents [A], off-state current target [A] (negative)."""

    L_shut: float
    L_open: float
    R_on: float
    R_off: float
    i_full: float
    i_pull: float
    i_rel: float
    i_demag: float

    def target(self, duty: float, is_open: bool) -> tuple[float, float]:
        """(current the coil tends to [A], time constant [s]) under ``duty``."""
        L = self.L_open if is_open else self.L_shut
        if duty > 0.0:
            return duty * self.i_full, L / self.R_on
        return self.i_demag, L / self.R_off


def coils(p: Parameters, d: Disturbances) -> tuple[Coil, ...]:
    """The four valves' coils (sl, bl, se, be) from M0's parameters at supply voltage d.U_sup."""
    out = []
    for v in VALVES:
        N, R_coil = p.valve(v, "N"), p.valve(v, "R_coil")
        mu_A = p.mu0 * math.pi * p.valve(v, "d_arm") ** 2 / 4.0
        s, x_0, x_lim2 = p.valve(v, "s"), p.valve(v, "x_0"), p.valve(v, "x_lim2")
        rel_shut = p.Rel - p.x_lim1 / mu_A
        rel_open = p.Rel - x_lim2 / mu_A
        if rel_open <= 0.0:
            raise ParameterError(f"valve {v}: Rel(x_lim2) = {rel_open:g} A/Vs must stay positive for the coil law")
        R_on = R_coil + p.r_DS
        out.append(Coil(
            L_shut=N * N / rel_shut,
            L_open=N * N / rel_open,
            R_on=R_on,
            R_off=R_coil,
            i_full=d.U_sup / R_on,
            i_pull=math.sqrt(2.0 * mu_A * s * max(x_0 + p.x_lim1, 0.0)) * rel_shut / N,
            i_rel=math.sqrt(2.0 * mu_A * s * max(x_0 + x_lim2, 0.0)) * rel_open / N,
            i_demag=(d.U_sup - p.U_BR) / R_coil,
        ))
    return tuple(out)


class ValveCoils(CommandDelay):
    """The four valves under the coil law; the interface of :class:`CommandDelay`.

    ``command(t, u)`` changes the coils' drive from ``t`` [s]; ``advance(t)`` applies the
    armature switches and flow changes due by ``t``; ``effective`` is 1 for a valve whose
    flow is open, else 0; ``next_change`` is the time of the next switch or flow change.
    """

    def __init__(self, coil: Sequence[Coil], td_on: Sequence[float], td_off: Sequence[float]) -> None:
        super().__init__(td_on, td_off)
        self.coil = tuple(coil)
        self._t0 = [0.0] * 4  # time of the last drive change or armature switch [s]
        self._i0 = [0.0] * 4  # coil current then [A]
        self._open = [False] * 4  # armature at the stroke limit
        self._t_switch = [math.inf] * 4  # time of the next armature switch under the drive [s]
        self._t_pull = [0.0] * 4  # time of the last pull-in [s]

    def set_coils(self, coil: Sequence[Coil]) -> None:
        """New coil constants (another U_sup) from the next drive change on."""
        self.coil = tuple(coil)

    def current(self, j: int, t: float) -> float:
        """Coil current of valve j at ``t`` [s] (no switch in between) [A]."""
        i_inf, tau = self.coil[j].target(self.commanded[j], self._open[j])
        i = i_inf + (self._i0[j] - i_inf) * math.exp(-(t - self._t0[j]) / tau)
        return max(i, 0.0) if self.commanded[j] <= 0.0 else i

    def command(self, t: float, u: Sequence[float]) -> None:
        """Duty commands ``u`` [-] drive the coils from ``t`` [s]."""
        for j in range(4):
            value = float(u[j])
            if value == self.commanded[j]:
                continue
            self._switch_until(j, t)
            self._i0[j], self._t0[j] = self.current(j, t), t
            self.commanded[j] = value
            self._plan(j)

    def advance(self, t: float) -> None:
        """Apply the armature switches and flow changes due at or before ``t`` [s]."""
        for j in range(4):
            self._switch_until(j, t)
        super().advance(t)

    @property
    def next_change(self) -> float:
        return min(super().next_change, min(self._t_switch))

    # ------------------------------------------------------------- internals
    def _plan(self, j: int) -> None:
        """Time of valve j's next armature switch under its present drive."""
        c, i0 = self.coil[j], self._i0[j]
        i_inf, tau = c.target(self.commanded[j], self._open[j])
        t_sw = math.inf
        if not self._open[j] and self.commanded[j] > 0.0 and i_inf > c.i_pull:
            t_sw = self._t0[j] + (tau * math.log((i_inf - i0) / (i_inf - c.i_pull)) if i0 < c.i_pull else 0.0)
        elif self._open[j] and i_inf < c.i_rel:
            t_sw = self._t0[j] + (tau * math.log((i0 - i_inf) / (c.i_rel - i_inf)) if i0 > c.i_rel else 0.0)
        self._t_switch[j] = t_sw

    def _switch_until(self, j: int, t: float) -> None:
        """Carry out valve j's armature switches due by ``t`` (within T_SNAP)."""
        while self._t_switch[j] <= t + T_SNAP:
            t_sw = self._t_switch[j]
            c = self.coil[j]
            opening = not self._open[j]
            self._i0[j], self._t0[j] = (c.i_pull if opening else c.i_rel), t_sw
            self._open[j] = opening
            if opening:  # travel time: td_on at twice the pull-in current, longer the weaker the pull
                i_inf = self.commanded[j] * c.i_full
                self._queue(j, t_sw + self.td_on[j] / math.sqrt(max(i_inf / c.i_pull - 1.0, RHO_MIN)), 1.0)
                self._t_pull[j] = t_sw
            else:  # back no longer than it has been out (released on its way out, it turns early)
                self._queue(j, t_sw + min(self.td_off[j], t_sw - self._t_pull[j]), 0.0)
            self._plan(j)



__all__ = ["COIL_SYMBOLS", "Coil", "ValveCoils", "coils"]
