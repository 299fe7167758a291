"""The M2-based position controller: reference shaping, observers, the tracking law with its
override rules, the pressure hold, valve allocation (each in its own module; this composes them)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..models.m1 import M1
from ..models.m2 import M2Design
from ..models.parameters import Disturbances, Parameters
from .allocation import Pwm, ValveFlows, allocate_flows
from .hold import ENTERED, LEFT, PressureHold
from .law import TrackingLaw
from .observer import PistonObserver, PressureObserver
from .overrides import OverrideRules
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
        self.params = cp = params or ControllerParams()
        self.p = p = p or Parameters()
        self.d = d = d or Disturbances()
        model = M2Design(p, d)
        friction = M1(p, d)  # its sigmoid friction model, for the hold's trim and the early start
        self.m2 = model
        self.law = TrackingLaw(model, cp.lambda_c, cp.pole_shape, cp.lambda_i, cp.int_limit)
        self.rules = OverrideRules(cp, model, friction)
        self.hold = PressureHold(cp, model, friction)
        self.ref = ReferenceShaper(cp.omega_ref, cp.omega_track, cp.a_ref, cp.t_vset, cp.v_step)
        self.obs = PistonObserver(p, d, cp.omega_obs, cp.force_order)
        self.pobs = PressureObserver(p, d, cp.omega_p) if cp.omega_p > 0.0 else None
        self.pwm = Pwm(cp.pwm_period) if cp.pwm_period > 0.0 else None
        self._flows = ValveFlows(p, d)  # M1's valves fully open at a p_ch
        self._pred = DelayPredictor(p, d, cp.t_delay) if cp.t_delay > 0.0 else None
        self._plan = (PreviewPlanner(p, d, cp.t_preview, cp.v_margin, cp.v_ref_up, cp.v_ref_down)
                      if cp.t_preview > 0.0 else None)
        self._t: float | None = None
        self.reset(0.0, d.p_amb, 0.0)
        self._t = None  # the first update resets at its own sample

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
        self.law.reset()
        self.hold.reset(self._t)
        self._x_set = self._x_raw = x_pst if x_ref is None else float(x_ref)  # tracked (with preview: planned), given
        self._p_ch, self._x_meas = float(p_ch), float(x_pst)
        if self.pwm is not None:
            self.pwm.reset()
        if self._pred is not None:
            self._pred.reset()
        if self._plan is not None:
            self._plan.reset()
        self._early = 0  # OverrideRules.early_start's verdict of the last update
        self._v_bounds = (-self.params.v_ref_down, self.params.v_ref_up)  # reference speeds reachable now [m/s]
        # the last decision: duty cycles, sigma_v raw / clipped-or-overridden / applied [kg/s], saturated,
        # and the rest of its ControllerState (built on demand by `last`)
        self._duty: list[float] | None = None
        self._raw = self._applied = 0.0
        self._saturated = False
        self._record: tuple | None = None
        self._last: ControllerState | None = None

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
        if dt <= 0.0 and self._duty is not None:
            return np.array(self._duty)
        dt = min(max(dt, 0.0), self.params.dt_max)
        p_old, x_old = self._p_ch, self._x_meas
        if math.isfinite(p_ch) and math.isfinite(x_pst):
            self._p_ch, self._x_meas = float(p_ch), float(x_pst)
        if math.isfinite(x_ref):
            self._x_set = self._x_raw = float(x_ref)
        if dt > 0.0:
            if self._plan is not None:
                # the shaper tracks the plan over the previewed set-point, not the set-point itself
                self._plan.push(t, self._x_raw, x_ref_preview)
                self._x_set = self._plan.target()
            # measurements enter as the interval's mean (first-order hold): no half-sample lag
            p_mean = 0.5 * (p_old + self._p_ch)
            obs = self.obs
            if self.pobs is not None:
                # what acted at the plant: with the predictor, the commands t_delay earlier
                applied = self._applied if self._pred is None else self._pred.plant_input(t - dt, t)
                self.pobs.advance(p_mean, applied, obs.v_pst, obs.x_pst, dt)
            obs.advance(p_mean, 0.5 * (x_old + self._x_meas), dt)
            self._v_bounds = self._speed_bounds()
            self.ref.advance(self._x_set, dt, *self._v_bounds)
        self._t = t
        return self._decide(t, dt)

    @property
    def last(self) -> ControllerState | None:
        """What the last update saw and decided (None before the first)."""
        if self._last is None and self._record is not None:
            t, x_r, x_hat, v_hat, F_d, p_ch, delta_p, e_int, raw, sigma, applied, saturated, holding, p_star = (
                self._record)
            self._last = ControllerState(t, np.array(x_r), x_hat, v_hat, F_d, p_ch, delta_p, e_int, raw, sigma,
                                         applied, saturated, np.array(self._duty), holding, p_star)
        return self._last

    def lti_parts(self) -> list:
        """The parts that step an exact LTI discretisation (attribute ``_lti``): reference smoothing, observers."""
        return [part for part in (self.ref, self.obs, self.pobs) if part is not None]

    @property
    def sigma_v(self) -> float:
        """Last (clipped) sigma_v demand [kg/s]."""
        return self._record[9] if self._record is not None else 0.0

    @property
    def holding(self) -> bool:
        """In the pressure hold (:class:`~epc_ros.control.hold.PressureHold`)."""
        return self.hold.holding

    @holding.setter
    def holding(self, value: bool) -> None:
        self.hold.holding = bool(value)

    @property
    def p_star(self) -> float:
        """Hold pressure [Pa] balancing the load at the set-point: ``p_amb + (F_l1(x_set) + F_trim) / A_pst``."""
        return self.hold.p_star(self._x_set)

    # ---------------------------------------------------------------- internals
    def _speed_bounds(self) -> tuple[float, float]:
        """(v_lo, v_hi) [m/s]: the reference speeds the actuator can reach now.

        M2's :meth:`~epc_ros.models.m2.M2Design.reachable_speed` with all load / all exhaust valves at the
        observed p_ch and x_pst, times ``v_margin``, within ``[-v_ref_down, v_ref_up]``; while sigma_v was
        clipped in the direction of travel and the reference leads the piston by more than ``e_lead``,
        no faster than the piston moves now (the reference waits).
        """
        cp, m2, obs = self.params, self.m2, self.obs
        p_ch = self.pobs.q[0] if self.pobs is not None else self._p_ch
        x_hat, v_hat = obs.q[0], obs.q[1]
        q = self._flows(p_ch)
        up, down = m2.reachable_speeds(p_ch, x_hat, q[0] + q[1], q[2] + q[3])
        v_hi = min(cp.v_ref_up, cp.v_margin * max(up, 0.0))
        v_lo = -min(cp.v_ref_down, cp.v_margin * max(-down, 0.0))
        if self._saturated:
            lead = self.ref.q[0] - x_hat
            if self._raw > 0.0 and lead > cp.e_lead:
                v_hi = min(v_hi, max(v_hat, 0.0))
            if self._raw < 0.0 and lead < -cp.e_lead:
                v_lo = max(v_lo, min(v_hat, 0.0))
        return v_lo, v_hi

    def _decide(self, t: float, dt: float) -> np.ndarray:
        """The decision at ``t`` [s] after ``dt`` [s]: law or hold, rules, allocation; its record."""
        cp, obs, ref, hold = self.params, self.obs, self.ref, self.hold
        x_hat, v_hat, F_d = obs.x_pst, obs.v_pst, obs.F_d
        p_ch, delta_p = self._p_ch, 0.0
        if self.pobs is not None:
            p_ch, delta_p = self.pobs.q
        if self._plan is not None:
            self._early = self.rules.early_start(self._plan, self._flows(p_ch), p_ch, x_hat, v_hat)
        r0, r1, r2 = ref.q
        if cp.e_hold > 0.0:
            # the tracker has reached a set-point that holds still (and, with preview, no move starts early)
            arrived = abs(ref.w - self._x_set) < cp.e_hold and abs(ref.v_set) < cp.v_hold and not self._early
            change = hold.switch(t, arrived, r1, ref.w_rate, x_hat - r0, x_hat, self._x_set, v_hat, F_d, p_ch)
            if change:
                if change == ENTERED:
                    ref.q = (self._x_set, 0.0, 0.0)  # hold around the set-point itself
                elif change == LEFT:
                    ref.move_to(x_hat)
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
        holding = hold.holding
        if holding:
            sigma = raw = hold.sigma(t, self._x_set, p_T, e, x_T, dt, lo, hi)
            saturated = False
        else:
            raw = self.law.sigma(p_T, v_T, x_T, F_T, obs.dF_d, delta_p, rT)
            sigma = min(max(raw, lo), hi)
            saturated = sigma != raw
            sigma = self.rules.apply(sigma, lo, hi, self._early, ref.v_set, self._x_set, x_hat, v_hat, rT[1],
                                     x_T - rT[0])
            self.law.integrate(e, dt, raw, lo, hi)
        # on a ramp the shaper follows, no big-valve slivers: an M0 armature snaps fully open (stick-slip jumps)
        ramp = cp.v_hold < abs(ref.v_set) <= cp.v_step
        u = allocate_flows(flows, sigma, cp.sigma_deadband, cp.u_big_min if ramp else 0.0)
        if holding:
            # the hold pulses whole valves: a fractional duty may not lift an armature
            u = [float(math.ceil(v)) for v in u]
        if self.pwm is not None:
            u = self.pwm(t, np.array(u)).tolist()
        # M1's valve model (eq. 42-44): the flow is linear in the duty cycles
        applied = u[0] * flows[0] + u[1] * flows[1] + u[2] * flows[2] + u[3] * flows[3]
        if self._pred is not None:
            self._pred.record(t, applied)
        self._duty, self._raw, self._applied, self._saturated = u, raw, applied, saturated
        self._record = (t, (r0, r1, r2, r3), x_hat, v_hat, F_d, p_ch, delta_p, self.law.z, raw, sigma, applied,
                        saturated, holding, hold.p_star(self._x_set) if holding else math.nan)
        self._last = None
        return np.array(u)
