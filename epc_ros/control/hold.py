"""The pressure hold: at a set-point that holds still, the controller stops tracking x_pst and
holds the chamber pressure at p* instead (a piston in Coulomb friction would only stick-slip
around the set-point under position control).

A state machine:

- **tracking** -> **holding** at a steady reference with ``|e| < e_hold``, or once the reference
  has arrived and the piston is stuck (``|v_hat| < v_stuck`` for ``t_stuck``) within
  ``e_hold_exit`` of the set-point. Entry is bumpless in pressure: the trim F_trim starts so that
  p* equals the present p_ch (it carries what the observer's F_d has learnt: load error, friction).
- **holding** -> **tracking** at ``|e| > e_hold_exit`` or when the set-point moves (the caller
  restarts its reference at x_hat: bumpless in position).
- Inside the hold the valves are **closed** or **open** (first-order p_ch loop to p* through
  M2's chamber), and a **breakaway** by pressure may be under way (:meth:`PressureHold.sigma`).
"""

from __future__ import annotations

import math

from ..models.m1 import M1
from ..models.m2 import M2Design
from .params import ControllerParams

ENTERED, LEFT = 1, -1
"""What :meth:`PressureHold.switch` reports (0: no change)."""


class PressureHold:
    """The hold's state machine (module docstring); ``model``: M2 as the controller models it,
    ``friction``: M1 for its sigmoid friction law (the trim's start and the breakaway's rate)."""

    def __init__(self, params: ControllerParams, model: M2Design, friction: M1) -> None:
        self.cp, self.model, self._friction = params, model, friction
        self.reset(0.0)

    def reset(self, t: float) -> None:
        """Tracking at ``t`` [s], the piston counted as moving, no breakaway history."""
        self.holding = False
        self.F_trim = 0.0  # [N]
        self.valves_open = False
        self.x_break: float | None = None  # x_hat [m] where the breakaway started (None: none under way)
        self._F_break = 0.0  # F_trim [N] it started from
        self._break_side = 0  # side of the set-point the breakaways start from (0: none yet)
        self._t_closed = -math.inf  # when the valves last closed [s]
        self._t_moving = float(t)  # when |v_hat| was last >= v_stuck [s]

    def p_star(self, x_set: float) -> float:
        """Hold pressure [Pa] balancing the load at the set-point: ``p_amb + (F_l1(x_set) + F_trim) / A_pst``."""
        return self.model.load_pressure(x_set, self.F_trim)

    def switch(self, t: float, arrived: bool, v_r: float, w_rate: float, e: float, x_hat: float, x_set: float,
               v_hat: float, F_d: float, p_ch: float) -> int:
        """Enter or leave the hold at sample time ``t`` [s]; :data:`ENTERED`, :data:`LEFT` or 0.

        ``arrived``: the reference's tracker has reached a set-point that holds still; ``v_r``,
        ``w_rate`` [m/s]: the reference's and its tracker's speed; ``e = x_hat - x_r`` [m];
        ``x_hat`` [m], ``v_hat`` [m/s], ``F_d`` [N]: the observer's estimates; ``p_ch`` [Pa].
        """
        cp = self.cp
        if abs(v_hat) >= cp.v_stuck:
            self._t_moving = t
        if self.holding:
            holding = arrived and abs(e) < cp.e_hold_exit
        else:
            # entry from the tracked reference only while its tracker holds still: on a slow ramp the
            # exit restarts the reference at x_hat at rest, which looked steady, so the hold was
            # re-entered and left every other sample (valve chatter, seen on M0 with loop delay)
            steady = abs(v_r) < cp.v_hold and arrived
            stuck = arrived and t - self._t_moving >= cp.t_stuck and abs(x_hat - x_set) < cp.e_hold_exit
            holding = (steady and abs(e) < cp.e_hold and abs(w_rate) < cp.v_hold) or stuck
        if holding == self.holding:
            return 0
        self.holding = holding
        if not holding:
            return LEFT
        # load error = what the observer's F_d holds beyond M1's friction at v_hat
        # (the friction model is trusted only as far as the observed F_d shows such a force)
        F_fr = self._friction.F_fr(p_ch, v_hat)
        F_fr = min(max(F_fr, min(0.0, -F_d)), max(0.0, -F_d))
        self.F_trim = -F_d - F_fr
        self.valves_open = False
        self.x_break, self._break_side = None, 0
        return ENTERED

    def sigma(self, t: float, x_set: float, p_ch: float, e: float, x_hat: float, dt: float, lo: float, hi: float
              ) -> float:
        """sigma_v [kg/s] of the hold over ``dt`` [s]: first-order p_ch loop to p* through M2's chamber.

        The trim F_trim [N] integrates the position error outside the deadband e_trim with time
        constant tau_trim (``F_trim' = -dF_l1(x_set) dz(e) / tau_trim``). A piston stuck
        (|v_hat| < v_stuck for t_stuck) with |e| > e_hold breaks away by pressure: the trim then
        moves at least at the friction band's half-width per t_break (an error of 0.3 mm is 1/9
        of M0's band at 8 mm, which the creep rate alone takes 10 s to cross) until the piston has
        come half-way, and then returns to where it started (the piston stops as the pressure
        does; pushing on overshot by M0's stick-slip step, about 0.2 mm, and made M1 creep on).
        Breakaways start only from the side of the set-point the first one did (no hunting). The valves
        open when |p* - p_ch| > dp_hold and close again below dp_hold / 4, but not within t_dwell of
        closing (a valve's after-flow and the loop delay would make the hold chase its own overshoot:
        a load/exhaust limit cycle, seen on M0 at 3 mm with 3 ms delay). ``p_ch`` [Pa], ``x_hat`` [m]:
        the (predicted) state; ``lo`` <= 0 <= ``hi``: the sigma_v bounds [kg/s].
        """
        cp = self.cp
        e_dz = math.copysign(max(abs(e) - cp.e_trim, 0.0), e)
        rate = self.model.dF_l1(x_set) * e_dz / cp.tau_trim
        x_break = self.x_break
        breaking = x_break is not None
        side = 1 if e > 0.0 else -1
        if x_break is not None and abs(x_hat - x_break) > 0.5 * abs(x_break - x_set):
            # it broke away and is half-way there: back to the trim it started from (the piston
            # stops as the pressure returns: no overshoot, whatever the friction law)
            self.x_break, self.F_trim, rate = None, self._F_break, 0.0
        elif cp.t_break > 0.0 and (breaking or (
                abs(e) > cp.e_hold and t - self._t_moving >= cp.t_stuck and self._break_side in (0, side))):
            # stuck outside the in-position window: cross the friction band (M1's sliding friction
            # at p_ch, each side) in t_break, not at the creep rate of an error far inside it
            band = abs(self._friction.F_fr(p_ch, 1.0))
            rate = math.copysign(max(abs(rate), band / cp.t_break), e)
            if not breaking:
                self.x_break, self._F_break, self._break_side = x_hat, self.F_trim, side
        self.F_trim -= rate * dt
        dp = self.p_star(x_set) - p_ch
        if self.valves_open:
            self.valves_open = abs(dp) > 0.25 * cp.dp_hold
            if not self.valves_open:
                self._t_closed = t
        else:  # after closing, let the pressure settle first (valve after-flow, loop delay)
            self.valves_open = abs(dp) > cp.dp_hold and t - self._t_closed >= cp.t_dwell
        if not self.valves_open:
            return 0.0
        sigma = self.model.flow_for_rate(p_ch, 0.0, x_hat, cp.omega_hold * dp)
        return min(max(sigma, lo), hi)
