"""The M2-based position controller: reference shaping, observers, linearising law, friction rules, allocation."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..models.m1 import M1
from ..models.m2 import chamber_rate, flow_for_rate, lie_derivatives, load_pressure, reachable_speed
from ..models.parameters import Disturbances, Parameters
from .allocation import Pwm, ValveFlows, allocate_flows
from .law import error_polynomial, linearising_sigma
from .observer import PistonObserver, PressureObserver
from .params import ControllerParams
from .predictor import DelayPredictor
from .preview import PreviewPlanner
from .reference import ReferenceShaper


@dataclass(frozen=True)
class ControllerState:
    """What one update saw and decided (for logging).

    x_r: shaped reference and its derivatives [m, m/s, m/s^2, m/s^3]; x_hat, v_hat, F_d_hat:
    observer estimates [m, m/s, N]; p_hat [Pa], delta_p [Pa/s]: pressure observer;
    e_int: integral of the tracking error [m s];
    sigma_v: demand after clipping, sigma_v_raw: before,
    sigma_applied: what the duty cycles give by M1's valve model [kg/s]; saturated: clipped or not;
    holding: in the pressure hold; p_star: its pressure target [Pa] (NaN outside the hold).
    """

    t: float
    x_r: np.ndarray
    x_hat: float
    v_hat: float
    F_d_hat: float
    p_hat: float
    delta_p: float
    e_int: float
    sigma_v_raw: float
    sigma_v: float
    sigma_applied: float
    saturated: bool
    duty: np.ndarray
    holding: bool = False
    p_star: float = math.nan


class PositionController:
    """Tracks a set-point x_ref [m] with x_pst from the measurements p_ch [Pa] and x_pst [m].

    ``p``, ``d`` are the controller's model of the plant (M2, M1's valves). Call
    :meth:`reset` once, then :meth:`update` at every new measurement (any, even irregular,
    sample times); it returns the four duty cycles to hold until the next call.
    """

    def __init__(
        self, params: ControllerParams | None = None, p: Parameters | None = None, d: Disturbances | None = None
    ) -> None:
        self.params = params or ControllerParams()
        self.p = p or Parameters()
        self.d = d or Disturbances()
        cp = self.params
        poly = error_polynomial(cp.lambda_c, cp.pole_shape, cp.lambda_i)
        self.coef = tuple(float(c) for c in poly[1:])
        self.ref = ReferenceShaper(cp.omega_ref, cp.omega_track, cp.a_ref, cp.t_vset, cp.v_step)
        self.obs = PistonObserver(self.p, self.d, cp.omega_obs, cp.force_order)
        self.pobs = PressureObserver(self.p, self.d, cp.omega_p) if cp.omega_p > 0.0 else None
        self.pwm = Pwm(cp.pwm_period) if cp.pwm_period > 0.0 else None
        self._friction = M1(self.p, self.d)  # its sigmoid friction model, for the hold's trim
        self._flows = ValveFlows(self.p, self.d)  # M1's valves fully open at a p_ch
        self._pred = DelayPredictor(self.p, self.d, cp.t_delay) if cp.t_delay > 0.0 else None
        self._plan = (PreviewPlanner(self.p, self.d, cp.t_preview, cp.v_margin, cp.v_ref_up, cp.v_ref_down)
                      if cp.t_preview > 0.0 else None)
        self._pre = 0  # preview: +1 / -1 while a move is started early (friction-band crossing), else 0
        self._hold_up = self._hold_down = False  # the reference limited to the plant's speed (saturation)
        self._v_bounds = (-cp.v_ref_down, cp.v_ref_up)  # reference speeds reachable now [m/s]
        self._t: float | None = None
        self._x_set = 0.0  # the set-point the shaper tracks (with preview: the planned target)
        self._x_raw = 0.0  # the set-point as given
        self._p_ch = self.d.p_amb
        self._x_meas = 0.0
        self.e_int = 0.0
        self.holding = False
        self.F_trim = 0.0
        self._valves_open = False
        self._t_closed = -math.inf  # when the hold last closed its valves
        self.last: ControllerState | None = None

    # ------------------------------------------------------------------ public
    def reset(self, t: float, p_ch: float, x_pst: float, x_ref: float | None = None) -> None:
        """Start at time ``t`` [s], at rest at the measured ``p_ch`` [Pa], ``x_pst`` [m].

        The reference starts at ``x_pst`` (so a distant set-point is approached smoothly).
        """
        self._t = float(t)
        self.ref.reset(x_pst)
        self.obs.reset(x_pst)
        if self.pobs is not None:
            self.pobs.reset(p_ch)
        self.e_int = 0.0
        self.holding = False
        self.F_trim = 0.0
        self._valves_open = False
        self._x_break: float | None = None  # x_hat [m] where the hold's breakaway started (None: none under way)
        self._F_break = 0.0  # F_trim [N] it started from
        self._break_side = 0  # side of the set-point the hold's breakaways start from (0: none yet)
        self._t_closed = -math.inf
        self._t_moving = self._t
        self._x_set = self._x_raw = x_pst if x_ref is None else float(x_ref)
        self._p_ch, self._x_meas = float(p_ch), float(x_pst)
        if self.pwm is not None:
            self.pwm.reset()
        if self._pred is not None:
            self._pred.reset()
        if self._plan is not None:
            self._plan.reset()
        self._pre = 0
        self._hold_up = self._hold_down = False
        self.last = None

    def update(self, t: float, p_ch: float, x_pst: float, x_ref: float, x_ref_preview: float = math.nan
               ) -> np.ndarray:
        """Duty cycles ``[m_d_sl, m_d_bl, m_d_se, m_d_be]`` for measurements taken at ``t`` [s].

        ``x_ref_preview`` [m]: the set-point ``t_preview`` ahead, ``x_ref(t + t_preview)`` (used only
        with ``t_preview > 0``; NaN: none, the last one or else x_ref stands in). A non-finite
        measurement or set-point is ignored (the last one is held); a sample time not after the
        previous one repeats the last decision.
        """
        if self._t is None:
            self.reset(t, p_ch, x_pst)
        assert self._t is not None  # set by reset
        t = float(t)
        dt = t - self._t
        if dt <= 0.0 and self.last is not None:
            return self.last.duty.copy()
        dt = min(max(dt, 0.0), self.params.dt_max)
        p_old, x_old = self._p_ch, self._x_meas
        if math.isfinite(p_ch) and math.isfinite(x_pst):
            self._p_ch, self._x_meas = float(p_ch), float(x_pst)
        if math.isfinite(x_ref):
            self._x_set = self._x_raw = float(x_ref)
        if self._plan is not None and dt > 0.0:
            # the shaper tracks the plan over the previewed set-point, not the set-point itself
            self._plan.push(t, self._x_raw, x_ref_preview)
            self._x_set = self._plan.target()
        if dt > 0.0:
            # measurements enter as the interval's mean (first-order hold): no half-sample lag
            if self.pobs is not None:
                if self._pred is not None:  # what acted at the plant: the commands t_delay earlier
                    applied = self._pred.plant_input(t - dt, t)
                else:
                    applied = self.last.sigma_applied if self.last is not None else 0.0
                self.pobs.advance(0.5 * (p_old + self._p_ch), applied, self.obs.v_pst, self.obs.x_pst, dt)
            self.obs.advance(0.5 * (p_old + self._p_ch), 0.5 * (x_old + self._x_meas), dt)
            sat = self.last.saturated if self.last is not None else False
            raw = self.last.sigma_v_raw if self.last is not None else 0.0
            self._hold_up, self._hold_down = sat and raw > 0.0, sat and raw < 0.0
            self._v_bounds = self._speed_bounds()
            self.ref.advance(self._x_set, dt, *self._v_bounds)
        self._t = t
        return self._decide(t, dt)

    def _speed_bounds(self) -> tuple[float, float]:
        """(v_lo, v_hi) [m/s]: the reference speeds the actuator can reach now.

        M2's :func:`~epc_ros.models.m2.reachable_speed` with all load / all exhaust valves at the
        observed p_ch and x_pst, times ``v_margin``, within ``[-v_ref_down, v_ref_up]``; while sigma_v is
        clipped in the direction of travel and the reference leads the piston by more than ``e_lead``,
        no faster than the piston moves now (the reference waits).
        """
        cp, p, d, obs = self.params, self.p, self.d, self.obs
        p_ch = self.pobs.p_ch if self.pobs is not None else self._p_ch
        q = self._flows(p_ch)
        up = reachable_speed(p, d, p_ch, obs.x_pst, q[0] + q[1])
        down = reachable_speed(p, d, p_ch, obs.x_pst, q[2] + q[3])
        v_hi = min(cp.v_ref_up, cp.v_margin * max(up, 0.0))
        v_lo = -min(cp.v_ref_down, cp.v_margin * max(-down, 0.0))
        lead = self.ref.q[0] - obs.x_pst
        if self._hold_up and lead > cp.e_lead:
            v_hi = min(v_hi, max(obs.v_pst, 0.0))
        if self._hold_down and lead < -cp.e_lead:
            v_lo = max(v_lo, min(obs.v_pst, 0.0))
        return v_lo, v_hi

    def lti_parts(self) -> list:
        """The parts that step an exact LTI discretisation (attribute ``_lti``): reference smoothing, observers."""
        return [part for part in (self.ref, self.obs, self.pobs) if part is not None]

    @property
    def sigma_v(self) -> float:
        """Last (clipped) sigma_v demand [kg/s]."""
        return self.last.sigma_v if self.last else 0.0

    # ---------------------------------------------------------------- internals
    def _decide(self, t: float, dt: float) -> np.ndarray:
        # the hot path: Python floats throughout, numpy only for the returned and logged arrays
        cp, p, d = self.params, self.p, self.d
        obs = self.obs
        x_hat, v_hat, F_d = obs.x_pst, obs.v_pst, obs.F_d
        p_ch, delta_p = self._p_ch, 0.0
        if self.pobs is not None:
            p_ch, delta_p = self.pobs.p_ch, self.pobs.delta_p
        if self._plan is not None:
            self._pre = self._pre_start(p_ch, x_hat, v_hat)
        if cp.e_hold > 0.0:
            self._switch_hold(p_ch, x_hat)
        ref = self.ref
        r0, r1, r2 = ref.q
        r3 = ref.jerk()
        e = x_hat - r0
        # what the new command will meet: the state and reference t_delay ahead (Smith predictor)
        if self._pred is not None:
            p_T, v_T, x_T, F_T = self._pred.predict(t, p_ch, v_hat, x_hat, F_d, obs.dF_d, delta_p)
            rT = ref.preview(self._x_set, cp.t_delay, *self._v_bounds)
        else:
            p_T, v_T, x_T, F_T = p_ch, v_hat, x_hat, F_d
            rT = (r0, r1, r2, r3)
        flows = self._flows(p_T)  # each valve fully open at p_T: bounds, allocation, applied flow
        lo, hi = min(flows[2] + flows[3], 0.0), max(flows[0] + flows[1], 0.0)
        if self.holding:
            sigma = raw = self._hold_sigma(p_T, delta_p, e, x_T, dt, lo, hi)
            saturated = False
        else:
            a, Lf3, LgLf2 = lie_derivatives(p, d, p_T, v_T, x_T, F_T, obs.dF_d, delta_p)
            errors = (a - rT[2], v_T - rT[1], x_T - rT[0], self.e_int)
            raw, _ = linearising_sigma(self.coef, errors, rT[3], Lf3, LgLf2)
            sigma = min(max(raw, lo), hi)
            saturated = sigma != raw
            moving = abs(rT[1]) > cp.v_hold
            v_set = ref.v_set
            if self._pre:
                # preview: a move is coming; its pressure needs this long to cross the friction band
                sigma = hi if self._pre > 0 else lo
            elif abs(v_set) > cp.v_break and (self._x_set - x_hat) * v_set > 0.0 and abs(v_hat) < abs(v_set):
                # breakaway: the set-point runs off faster than v_break while the piston is (still) slow:
                # full flow in its direction (crosses the friction band and accelerates at the actuator's limit)
                sigma = hi if v_set > 0.0 else lo
            elif moving and sigma * rT[1] < 0.0 and math.copysign(x_T - rT[0], rT[1]) < cp.e_reverse:
                # no push back against the travel within e_reverse: the moving reference catches up (with
                # Coulomb friction a reversal costs the whole friction band and starts stick-slip hunting)
                sigma = 0.0
            if cp.lambda_i > 0.0 and dt > 0.0:
                # conditional integration: freeze while saturated in the direction e would push
                pushes_out = (raw > hi and e < 0.0) or (raw < lo and e > 0.0)
                if not pushes_out:
                    self.e_int = min(max(self.e_int + e * dt, -cp.int_limit), cp.int_limit)
        # on a ramp the shaper follows, no big-valve slivers: an M0 armature snaps fully open (stick-slip jumps)
        ramp = cp.v_hold < abs(ref.v_set) <= cp.v_step
        u = allocate_flows(flows, sigma, cp.sigma_deadband, cp.u_big_min if ramp else 0.0)
        if self.holding:
            # the hold pulses whole valves: a fractional duty may not lift an armature
            u = [float(math.ceil(v)) for v in u]
        if self.pwm is not None:
            u = self.pwm(t, np.array(u)).tolist()
        # M1's valve model (eq. 42-44): the flow is linear in the duty cycles
        applied = u[0] * flows[0] + u[1] * flows[1] + u[2] * flows[2] + u[3] * flows[3]
        if self._pred is not None:
            self._pred.record(t, applied)
        duty = np.array(u)
        self.last = ControllerState(
            t, np.array((r0, r1, r2, r3)), x_hat, v_hat, F_d, p_ch, delta_p, self.e_int, raw, sigma, applied,
            saturated, duty, self.holding, self.p_star if self.holding else math.nan,
        )
        return duty.copy()

    def _switch_hold(self, p_ch: float, x_hat: float) -> None:
        """Enter the pressure hold at a steady reference with |e| < e_hold, or once the reference has
        arrived and the piston is stuck (|v_hat| < v_stuck for t_stuck) within e_hold_exit of the set-point;
        leave it at |e| > e_hold_exit or when the set-point moves.

        Entry is bumpless in pressure: F_trim starts so that p* equals the present p_ch (it thus
        carries what the observer's F_d has learnt: load error, friction). Exit is bumpless in
        position: the shaped reference restarts at x_hat (e = 0) with its derivatives kept.
        """
        assert self._t is not None  # set by update
        cp = self.params
        ref = self.ref
        r = ref.q
        e = x_hat - r[0]
        # the tracker has reached a set-point that holds still (and, with preview, no move starts early)
        arrived = abs(ref.w - self._x_set) < cp.e_hold and abs(ref.v_set) < cp.v_hold and not self._pre
        steady = abs(r[1]) < cp.v_hold and arrived
        # stuck near the set-point: tracking would only stick-slip around it (Coulomb friction)
        if abs(self.obs.v_pst) >= cp.v_stuck:
            self._t_moving = self._t
        stuck = (
            arrived
            and self._t - self._t_moving >= cp.t_stuck
            and abs(x_hat - self._x_set) < cp.e_hold_exit
        )
        if self.holding:
            holding = arrived and abs(e) < cp.e_hold_exit
        else:
            # entry from the tracked reference only while w holds still: on a slow ramp the exit
            # restarts the reference at x_hat at rest, which looked steady, so the hold was
            # re-entered and left every other sample (valve chatter, seen on M0 with loop delay)
            holding = (steady and abs(e) < cp.e_hold and abs(self.ref.w_rate) < cp.v_hold) or stuck
        if holding and not self.holding:
            # load error = what the observer's F_d holds beyond M1's friction at v_hat
            # (the friction model is trusted only as far as the observed F_d shows such a force)
            F_fr = self._friction.F_fr(p_ch, self.obs.v_pst)
            F_fr = min(max(F_fr, min(0.0, -self.obs.F_d)), max(0.0, -self.obs.F_d))
            self.F_trim = -self.obs.F_d - F_fr
            self._valves_open = False
            self._x_break, self._break_side = None, 0
            ref.q = (self._x_set, 0.0, 0.0)  # hold around the set-point itself
        elif self.holding and not holding:
            ref.move_to(x_hat)
        self.holding = holding

    def _pre_start(self, p_ch: float, x_hat: float, v_hat: float) -> int:
        """Preview: +1 (-1) to open all load (exhaust) valves now, for a move up (down) that the plan
        starts within the time the pressure needs to cross the friction band; else 0.

        The crossing time is the band's half-width in pressure, M1's sliding friction
        ``F_fr(p_ch) / A_pst``, over M2's chamber rate at rest with all valves of that side open,
        capped at ``t_preview``. The rule is the breakaway rule applied that far ahead: the planned
        target then runs off faster than ``v_break`` and the piston, behind it, is slower.
        """
        plan = self._plan
        assert plan is not None  # called with preview only
        if not plan.ready:
            return 0
        cp, p, d = self.params, self.p, self.d
        dp_band = abs(self._friction.F_fr(p_ch, 1.0)) / p.A_pst  # at 1 m/s the sigmoid is saturated: sliding
        q = self._flows(p_ch)
        for side, sigma in ((1, q[0] + q[1]), (-1, q[2] + q[3])):
            rate = side * chamber_rate(p, d, p_ch, 0.0, x_hat, sigma)
            t_cross = min(dp_band / rate, plan.T) if rate > 0.0 else plan.T
            g, v_g = plan.ahead(t_cross)
            if side * v_g > cp.v_break and side * (g - x_hat) > 0.0 and side * v_hat < side * v_g:
                return side
        return 0

    @property
    def p_star(self) -> float:
        """Hold pressure [Pa] balancing the load at the set-point: ``p_amb + (F_l1(x_set) + F_trim) / A_pst``."""
        return load_pressure(self.p, self.d, self._x_set, self.F_trim)

    def _hold_sigma(
        self, p_ch: float, delta_p: float, e: float, x_hat: float, dt: float, lo: float, hi: float
    ) -> float:
        """sigma_v [kg/s] of the pressure hold: first-order p_ch loop to p* through M2's chamber.

        The trim F_trim [N] integrates the position error outside the deadband e_trim with time
        constant tau_trim (``F_trim' = -dF_l1(x_set) dz(e) / tau_trim``). A piston stuck
        (|v_hat| < v_stuck for t_stuck) with |e| > e_hold breaks away by pressure: the trim then
        moves at least at the friction band's half-width per t_break (an error of 0.3 mm is 1/9
        of M0's band at 8 mm, which the creep rate alone takes 10 s to cross) until the piston has
        come half-way, and then returns to where it started (the piston stops as the pressure
        does; pushing on overshot by M0's stick-slip step, about 0.2 mm, and made M1 creep on).
        Breakaways start only from the side of the set-point the first one did (no hunting). The valves open when
        |p* - p_ch| > dp_hold and close again below dp_hold / 4, but not within t_dwell of closing (a
        valve's after-flow and the loop delay would make the hold chase its own overshoot: a load/exhaust
        limit cycle, seen on M0 at 3 mm with 3 ms delay). ``lo`` <= 0 <= ``hi``: the sigma_v bounds.
        """
        assert self._t is not None  # set by update
        cp, p, d = self.params, self.p, self.d
        e_dz = math.copysign(max(abs(e) - cp.e_trim, 0.0), e)
        rate = p.dF_l1(self._x_set) * e_dz / cp.tau_trim
        x_break = self._x_break
        breaking = x_break is not None
        side = 1 if e > 0.0 else -1
        if x_break is not None and abs(x_hat - x_break) > 0.5 * abs(x_break - self._x_set):
            # it broke away and is half-way there: back to the trim it started from (the piston
            # stops as the pressure returns: no overshoot, whatever the friction law)
            self._x_break, self.F_trim, rate = None, self._F_break, 0.0
        elif cp.t_break > 0.0 and (breaking or (
                abs(e) > cp.e_hold and self._t - self._t_moving >= cp.t_stuck and self._break_side in (0, side))):
            # stuck outside the in-position window: cross the friction band (M1's sliding friction
            # at p_ch, each side) in t_break, not at the creep rate of an error far inside it
            band = abs(self._friction.F_fr(p_ch, 1.0))
            rate = math.copysign(max(abs(rate), band / cp.t_break), e)
            if not breaking:
                self._x_break, self._F_break, self._break_side = x_hat, self.F_trim, side
        self.F_trim -= rate * dt
        dp = self.p_star - p_ch
        if self._valves_open:
            self._valves_open = abs(dp) > 0.25 * cp.dp_hold
            if not self._valves_open:
                self._t_closed = self._t
        else:  # after closing, let the pressure settle first (valve after-flow, loop delay)
            self._valves_open = abs(dp) > cp.dp_hold and self._t - self._t_closed >= cp.t_dwell
        if not self._valves_open:
            return 0.0
        sigma = flow_for_rate(p, d, p_ch, 0.0, x_hat, cp.omega_hold * dp)
        return min(max(sigma, lo), hi)
