"""The emulated ECU's own fault handling around the position controller: communication
and plausibility monitors, their trouble codes (:mod:`epc_ros.ecu.dtc`) and the reactions.
No ROS: the controller node calls it, an offline loop can too.

Monitors (times on one monotonic clock [s], the caller's):

- **set-point timeout** (``U0101-87``, lost communication with the transmission controller,
  message missing): no set-point for ``setpoint_timeout``; checked on every plant sample and
  on :meth:`EcuSupervisor.check`, qualified at once (the timeout is the debouncing). It passes
  again after ``recovery_setpoints`` fresh set-points (counter debouncing);
- **measurement timeout** (``P0805-31``, clutch position sensor, no signal): no plant sample
  for ``measurement_timeout``, checked on :meth:`EcuSupervisor.check`; passes on the next
  samples as the set-point timeout does;
- **position out of range** (``P0806-29``) and **pressure out of range** (``P1900-29``): a sample
  outside the plausible band, counter-debounced (4 samples in a row qualify, 4 good ones pass);
- **rate** (``P0806-27``, ``P1900-27``) and **frozen** (``P0806-2A``, ``P1900-2A``) on every sample
  (:mod:`epc_ros.ecu.monitors`; what must move is set by :meth:`EcuSupervisor.update`);
- **flow monitors** (``P1901``-``P1908``: valves stuck closed, clogged, stuck open, a leak, the
  supply low or lost, a side's flow low) on every :meth:`EcuSupervisor.update`, from the chamber's
  mass balance (:mod:`epc_ros.ecu.residuals`).

The numeric parts run compiled (:mod:`epc_ros.ecu._kernels`: the Kalman update, what must move, the flow
monitors' verdicts); the codes only see the reports that change them.

Reactions:

- set-point timeout, ``timeout_reaction``: ``hold`` tracks the last set-point; ``safe_position``
  moves the set-point from the last one to ``safe_position`` at ``safe_speed`` and holds it
  there; ``exhaust`` overrides the duty cycles with (0, 0, 1, 1): both exhaust valves open, the
  piston returns to its engaged rest at x = 0 (EPC_MODEL.md). Tracking resumes on recovery
  (after ``exhaust`` from a reset law state);
- a measurement timeout or a position out of range, too fast or frozen closes all four valves
  (0, 0, 0, 0): the air stays in the chamber and the piston where it is; no closed loop on a
  sample that is missing or wrong. A pressure code stops the flow monitors, and the loop goes on
  (the law needs the pressure only through its observer's correction);
- degraded modes (:meth:`EcuSupervisor.command`): a lost supply closes the load valves; a valve
  stuck closed or clogged has its flow area moved to the other valve of its side (docs/ecu.md).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..models.parameters import VALVES, Disturbances, Parameters
from ..schema import ParameterError, spec, validate_settings
from ._kernels import flow_diagnose, model_constants, must_move, signal_monitors
from .dtc import CodeSpec, Debounce, EventMemory, Report, TroubleCode
from .monitors import rate_bounds
from .residuals import FlowEstimator

Duty = Sequence[float] | np.ndarray
"""Duty cycles (sl, bl, se, be) in [0, 1]."""
REACTIONS = ("hold", "safe_position", "exhaust")
EXHAUST = (0.0, 0.0, 1.0, 1.0)
"""Duty cycles (sl, bl, se, be) of the exhaust reaction."""
CLOSED = (0.0, 0.0, 0.0, 0.0)
"""All valves closed: what a missing or implausible measurement leaves."""

SETPOINT_TIMEOUT, MEASUREMENT_TIMEOUT = "setpoint_timeout", "measurement_timeout"
POSITION_RANGE, PRESSURE_RANGE = "position_range", "pressure_range"
POSITION_RATE, PRESSURE_RATE = "position_rate", "pressure_rate"
POSITION_FROZEN, PRESSURE_FROZEN = "position_frozen", "pressure_frozen"
LEAK, SUPPLY_LOW, SUPPLY_LOST = "chamber_leak", "supply_low", "supply_lost"
LOAD_FLOW_LOW, EXHAUST_FLOW_LOW = "load_flow_low", "exhaust_flow_low"
VALVE_FAULTS = ("stuck_closed", "stuck_open", "clogged")


def valve_code(valve: str, fault: str) -> str:
    """The name of a valve's code: ``valve_code("sl", "stuck_closed")`` -> ``"sl_stuck_closed"``."""
    return f"{valve}_{fault}"


_VALVE_FTB = {"stuck_closed": 0x73, "stuck_open": 0x72, "clogged": 0x92}
_VALVE_TEXT = {"stuck_closed": "passes (almost) nothing when commanded open (flow factor < theta_closed)",
               "stuck_open": "passes its flow when commanded closed (an unexplained path of its area)",
               "clogged": "passes less than theta_clogged of its flow (flow factor in [theta_closed, theta_clogged))"}
SIGNAL_CODES = (POSITION_RANGE, PRESSURE_RANGE, POSITION_RATE, PRESSURE_RATE, POSITION_FROZEN, PRESSURE_FROZEN)
"""The signal monitors' codes, in the order :func:`~epc_ros.ecu._kernels.signal_monitors` takes them."""
SENSOR_SIGNAL_CODES = (POSITION_RANGE, POSITION_RATE, POSITION_FROZEN)
"""The position sensor's codes: each closes the valves (the law has no usable x_pst)."""
PRESSURE_SIGNAL_CODES = (PRESSURE_RANGE, PRESSURE_RATE, PRESSURE_FROZEN)
"""The pressure sensor's codes: each suspends the flow monitors (their mass balance needs p_ch)."""
CODES = (
    CodeSpec(0xC10187, SETPOINT_TIMEOUT, "no set-point (epc/x_ref) within setpoint_timeout"),
    CodeSpec(0x080531, MEASUREMENT_TIMEOUT, "no plant sample within measurement_timeout"),
    CodeSpec(0x080629, POSITION_RANGE, "x_pst outside [x_plausible_min, x_plausible_max]"),
    CodeSpec(0x190029, PRESSURE_RANGE, "p_ch outside [p_plausible_min, p_plausible_max]"),
    CodeSpec(0x080627, POSITION_RATE, "|dx_pst/dt| above what the actuator can do (rate_margin x M2's fastest stroke)"),
    CodeSpec(0x190027, PRESSURE_RATE, "|dp_ch/dt| above what the valves can do (rate_margin x M2's chamber bound)"),
    CodeSpec(0x08062A, POSITION_FROZEN, "x_pst frozen (within x_frozen_band) while the pressure force must move it"),
    CodeSpec(0x19002A, PRESSURE_FROZEN, "p_ch frozen (within p_frozen_band) while the commanded valves must change it"),
    *(CodeSpec(((0x1901 + j) << 8) | _VALVE_FTB[fault], valve_code(v, fault), f"valve {v} {_VALVE_TEXT[fault]}")
      for j, v in enumerate(VALVES) for fault in VALVE_FAULTS),
    CodeSpec(0x190592, LEAK, "the chamber loses air to ambient through a path of area >= leak_area"),
    CodeSpec(0x190692, SUPPLY_LOW, "both load valves pass less than theta_clogged: supply pressure low"),
    CodeSpec(0x190693, SUPPLY_LOST, "a load valve's flow reversed or both pass nothing: supply lost"),
    CodeSpec(0x190792, LOAD_FLOW_LOW, "the commanded load valves' net flow below theta_clogged of M1's (not yet "
             "isolated: a load valve, the supply, or an exhaust path)"),
    CodeSpec(0x190892, EXHAUST_FLOW_LOW, "the commanded exhaust valves' net outflow below theta_clogged of M1's "
             "(not yet isolated: an exhaust valve, or an inflow path)"),
)
"""The codes (timeouts: their FDC step is set from ``recovery_setpoints``; ranges: 4 samples
qualify, 4 pass; rates: ``rate_samples``; frozen: ``frozen_samples``; flow monitors:
``residual_samples``)."""
FLOW_CODES = (*(valve_code(v, f) for v in VALVES for f in VALVE_FAULTS), LEAK, SUPPLY_LOW, SUPPLY_LOST,
              LOAD_FLOW_LOW, EXHAUST_FLOW_LOW)
"""The flow monitors' codes, in the order :func:`~epc_ros.ecu._kernels.flow_diagnose` takes them."""


def dtc_text(number: int) -> str:
    """A 3-byte UDS trouble code as read out in a workshop: ``0xC10187`` -> ``U0101-87``."""
    high = number >> 8
    return f"{'PCBU'[high >> 14]}{(high >> 12) & 3}{high & 0xFFF:03X}-{number & 0xFF:02X}"


def _choice(value: str, choices: tuple[str, ...], doc: str) -> Any:
    return spec(value, "-", choices, doc)


@dataclass(frozen=True)
class EcuParams:
    """Monitor limits and reactions (SI units; 1:1 ROS parameters of ``epc_controller``)."""

    setpoint_timeout: float = spec(0.03, "s", "nonneg", "no set-point (epc/x_ref) this long raises U0101-87 "
                                   "(0: not monitored; default three periods of a 100 Hz stream)")
    timeout_reaction: str = _choice("hold", REACTIONS, "on a set-point timeout: hold the last set-point, move to "
                                    "safe_position at safe_speed, or exhaust the chamber")
    safe_position: float = spec(0.0, "m", "any", "where timeout_reaction safe_position moves the piston (0: engaged)")
    safe_speed: float = spec(0.01, "m/s", "pos", "set-point speed towards safe_position")
    recovery_setpoints: int = spec(4, "-", "count", "fresh set-points (or samples) after a timeout before it passes")
    measurement_timeout: float = spec(0.05, "s", "nonneg", "no plant sample this long raises P0805-31 and "
                                      "closes the valves (0: not monitored)")
    stall_limit: float = spec(0.01, "s", "pos", "a gap this long between the ECU's own activations (samples, "
                              "set-points, checks) is its own stall: that time does not count towards the timeouts")
    x_plausible_min: float = spec(-0.006, "m", "any", "lowest plausible x_pst (the lower stop -5 mm, less 1 mm)")
    x_plausible_max: float = spec(0.031, "m", "any", "highest plausible x_pst (the upper stop 30 mm, plus 1 mm)")
    p_plausible_min: float = spec(1e4, "Pa", "nonneg", "lowest plausible absolute p_ch")
    p_plausible_max: float = spec(2.5e6, "Pa", "pos", "highest plausible absolute p_ch")
    p_sup_max: float = spec(1.0e6, "Pa", "pos", "highest supply pressure the rate bounds assume (absolute)")
    rate_margin: float = spec(2.0, "-", "pos", "rate bounds: this times the model's fastest stroke and pressure rate")
    rate_samples: int = spec(3, "-", "count", "samples in a row beyond a rate bound that raise its code")
    rate_dt_min: float = spec(1e-3, "s", "nonneg", "shortest interval a rate is taken over (samples received in a "
                              "burst each carry a plant step's change: the plant's step)")
    x_frozen_band: float = spec(0.0, "m", "nonneg", "x_pst within this of where it stood counts as frozen "
                                "(0: bit-identical; one sensor resolution step)")
    p_frozen_band: float = spec(0.0, "Pa", "nonneg", "p_ch within this counts as frozen (0: bit-identical)")
    frozen_samples: int = spec(20, "-", "count", "frozen samples in a row, while it must move, that raise the code "
                               "(more than M0's valve delays, up to 15 ms, while p_ch may stand still)")
    frozen_force: float = spec(200.0, "N", "nonneg", "x_pst must move: the pressure force beyond the clutch load "
                               "exceeds the friction bound by this")
    frozen_dp: float = spec(2e4, "Pa/s", "pos", "p_ch must move: M2's pressure rate under the commanded valves "
                            "exceeds this")
    flow_monitors: str = _choice("off", ("on", "off"), "the mass-balance monitors of valves, leak and supply: on "
                                 "where the ECU's model (M1's valves, the operating point) matches the plant "
                                 "(not M0's valves)")
    flow_q: float = spec(0.5, "1/sqrt(s)", "pos", "random-walk intensity of the flow factors (how fast they follow)")
    flow_r: float = spec(1e-8, "kg", "pos", "std of one interval's chamber mass balance error")
    flow_sigma_known: float = spec(0.2, "-", "pos", "a flow factor with a std below this is known (its monitors "
                                   "report)")
    theta_closed: float = spec(0.25, "-", "pos", "a valve's flow factor below this: stuck closed (a load valve's "
                               "below half a lost supply's factor, or both load valves below it: supply lost)")
    theta_clogged: float = spec(0.6, "-", "pos", "a valve's flow factor below this: clogged (both load valves: "
                                "supply low)")
    theta_side: float = spec(0.9, "-", "pos", "the commanded side's net flow below this share of M1's raises its "
                             "flow code (load_flow_low, exhaust_flow_low)")
    stuck_open_area: float = spec(0.5, "-", "pos", "an unexplained path of this many small-valve areas or more is "
                                  "a valve stuck open (below: a leak)")
    leak_area: float = spec(5e-8, "m^2", "pos", "smallest unexplained path to ambient raised as a leak")
    residual_samples: int = spec(10, "-", "count", "flow monitor reports in a row that raise (or pass) its code")

    def __post_init__(self) -> None:
        validate_settings(self)
        if not self.x_plausible_min < self.x_plausible_max:
            raise ParameterError(f"x_plausible_min={self.x_plausible_min!r} [m] must be < x_plausible_max")
        if not self.p_plausible_min < self.p_plausible_max:
            raise ParameterError(f"p_plausible_min={self.p_plausible_min!r} [Pa] must be < p_plausible_max")
        if not self.x_plausible_min <= self.safe_position <= self.x_plausible_max:
            raise ParameterError(f"safe_position={self.safe_position!r} [m] must lie within the plausible positions")
        if not self.theta_closed < self.theta_clogged:
            raise ParameterError(f"theta_closed={self.theta_closed!r} must be < theta_clogged={self.theta_clogged!r}")


class EcuSupervisor:
    """Monitors, trouble codes and reactions; see the module docstring.

    ``p``, ``d``: the controller's model of the plant (the bounds and the flow monitors use it).
    """

    def __init__(self, params: EcuParams | None = None, *, timeouts: bool = True, p: Parameters | None = None,
                 d: Disturbances | None = None) -> None:
        self.memory = m = EventMemory(CODES)
        codes = m.codes
        self._setpoint_code, self._measurement_code = codes[SETPOINT_TIMEOUT], codes[MEASUREMENT_TIMEOUT]
        self._supply_lost_code = codes[SUPPLY_LOST]
        self._sensor_codes = tuple(codes[n] for n in SENSOR_SIGNAL_CODES)
        self._pressure_codes = tuple(codes[n] for n in PRESSURE_SIGNAL_CODES)
        self._degraded = tuple((codes[valve_code(v, "stuck_closed")], codes[valve_code(v, "clogged")]) for v in VALVES)
        self._signal_index = np.array([m.index[n] for n in SIGNAL_CODES], dtype=np.int64)
        self._flow_index = np.array([m.index[n] for n in FLOW_CODES], dtype=np.int64)
        self._reports = np.zeros(len(CODES), dtype=np.int64)  # the compiled monitors' reports by code index
        self.p, self.d = p or Parameters(), d or Disturbances()
        self.flow: FlowEstimator | None = None
        self.reconfigure(params or EcuParams())
        self.timeouts = timeouts
        """False: the timeout monitors are off (lockstep: set-points and samples come per step)."""
        self.last_setpoint: float | None = None
        self.last_sample: float | None = None
        self._x_ref: float | None = None
        self._fallback: tuple[float, float] | None = None  # (time, set-point) at the timeout
        self._measured: tuple[float, float] | None = None  # the last sample's (p_ch, x_pst)
        self._active_at: float | None = None  # the last activation (setpoint, sample, check)
        self.stalls = 0
        """Activations that came more than ``stall_limit`` after the one before (the ECU's own stalls)."""
        self.needs_reset = False
        """True once an overriding reaction ended: the law should restart from the measurement."""

    def reconfigure(self, params: EcuParams) -> None:
        """New limits and reactions; the codes keep their states."""
        self.params = params
        step = -(-128 // params.recovery_setpoints)
        for name in (SETPOINT_TIMEOUT, MEASUREMENT_TIMEOUT):
            self._debounce(name, Debounce(step, step))
        for names, n in (((POSITION_RATE, PRESSURE_RATE), params.rate_samples),
                         ((POSITION_FROZEN, PRESSURE_FROZEN), params.frozen_samples),
                         (FLOW_CODES, params.residual_samples)):
            for name in names:
                self._debounce(name, Debounce(-(-128 // n), -(-128 // n)))
        self._limits = np.array((params.flow_sigma_known, params.theta_side, params.theta_closed,
                                 params.theta_clogged, params.stuck_open_area, params.leak_area))
        self.set_model(self.p, self.d)

    def set_model(self, p: Parameters, d: Disturbances) -> None:
        """The controller's model of the plant changed (e.g. its disturbances): new bounds, flow monitors restart."""
        self.p, self.d = p, d
        self._areas = tuple(p.A_eff(v) for v in VALVES)
        self._model = model_constants(p, d)
        par = self.params
        bounds = rate_bounds(p, d, par.p_sup_max, par.rate_margin)
        self._signal_limits = np.array((par.x_plausible_min, par.x_plausible_max, par.p_plausible_min,
                                        par.p_plausible_max, bounds.v_max, bounds.dp_max, par.rate_dt_min,
                                        par.x_frozen_band, par.p_frozen_band))
        self._signals = np.full(6, np.nan)  # the rate and frozen monitors' state (signal_monitors)
        self.x_must_move = self.p_must_move = False
        """What the frozen monitors expect of the next sample (set by :meth:`update`): x_pst, p_ch must move."""
        self.x_still = self.p_still = False
        """The last sample's x_pst, p_ch stayed within their frozen bands (frozen, or at rest)."""
        self.flow = FlowEstimator(p, d, par.flow_q, par.flow_r) if par.flow_monitors == "on" else None
        self._theta = np.zeros((par.residual_samples, 5))  # the flow factors over the debouncing window
        self._n = 0

    def _debounce(self, name: str, debounce: Debounce) -> None:
        self.memory.set_debounce(name, debounce)

    # -- inputs
    def _activate(self, now: float) -> None:
        """Every entry at ``now``: after an own stall (a gap beyond ``stall_limit``, e.g. the process
        was not scheduled) the silence timers move on by the gap. The stream's messages of that
        time are still queued behind the stall; a timeout is what the ECU saw while it ran."""
        if self.timeouts and self._active_at is not None and now - self._active_at > self.params.stall_limit:
            gap = now - self._active_at
            self.stalls += 1
            if self.last_setpoint is not None:
                self.last_setpoint += gap
            if self.last_sample is not None:
                self.last_sample += gap
        self._active_at = now

    def setpoint(self, now: float, x_ref: float) -> None:
        """A set-point arrived at ``now``."""
        self._activate(now)
        if self.timeouts and self._setpoint_code.active:
            self.memory.report(SETPOINT_TIMEOUT, now, Report.PREPASSED)
            if not self.memory.active(SETPOINT_TIMEOUT):
                self._fallback = None
                self.needs_reset |= self.params.timeout_reaction == "exhaust"
        self.last_setpoint = now
        self._x_ref = x_ref

    def sample(self, now: float, p_ch: float, x_pst: float) -> None:
        """A plant sample arrived at ``now``: range, rate and frozen monitors, and the set-point timeout."""
        self._activate(now)
        m = self.memory
        if self.timeouts and self._measurement_code.active:
            m.report(MEASUREMENT_TIMEOUT, now, Report.PREPASSED)
            self.needs_reset |= not self._measurement_code.active
        self.last_sample = now
        self._measured = (p_ch, x_pst)
        n, self.x_still, self.p_still = signal_monitors(
            self._signals, self._signal_limits, now, p_ch, x_pst, self.x_must_move, self.p_must_move,
            self._signal_index, m.fdc, m.active_flags, m.step_failed, m.step_passed, m.jump, self._reports)
        if n:  # a code changes
            was_x, was_p = _any_active(self._sensor_codes), _any_active(self._pressure_codes)
            m.apply(now, self._reports)
            self.needs_reset |= was_x and not _any_active(self._sensor_codes)
            if was_p and not _any_active(self._pressure_codes) and self.flow is not None:
                self.flow.reset()  # its last interval spans the bad samples
                self._n = 0
        self._check_setpoint(now, x_pst)

    def update(self, now: float, duty: Duty, status: Any) -> None:
        """After a law update at ``now``: ``duty`` (sl, bl, se, be) the duty cycles finally commanded (held
        until the next update), ``status`` the controller's :class:`~epc_ros.control.controller.ControllerState`
        (its v_hat, x_hat; None: at rest at the sample). Sets what the frozen monitors expect and runs the flow
        monitors."""
        if self._measured is None:
            return
        p_ch, x_pst = self._measured
        par, model = self.params, self._model
        u = u0, u1, u2, u3 = duty if type(duty) is tuple else tuple(float(v) for v in duty)
        v_hat, x_hat = (0.0, x_pst) if status is None else (float(status.v_hat), float(status.x_hat))
        self.x_must_move, self.p_must_move = must_move(model, p_ch, x_pst, v_hat, x_hat, u0, u1, u2, u3,
                                                       par.frozen_force, par.frozen_dp)
        if self.flow is None:
            return
        if _any_active(self._pressure_codes) or _any_active(self._sensor_codes):
            self.flow.reset()
            self._n = 0
            return
        if self.x_still or self.p_still:
            self.flow.skip(now, p_ch, x_pst, u)  # a frozen sensor would upset the mass balance
            return
        est, m = self.flow, self.memory
        est.update(now, p_ch, x_pst, u)
        # the flow monitors' reports from the flow factors at p_ch (docs/ecu.md, which faults can be told apart)
        if flow_diagnose(est.theta, est.P, est.phi, self._theta, self._n, p_ch, est.model, self._limits,
                         self._flow_index, m.fdc, m.active_flags, m.step_failed, m.step_passed, m.jump, self._reports):
            m.apply(now, self._reports)
        self._n += 1

    def check(self, now: float) -> None:
        """Timer: both timeouts (a stopped plant sends no samples to check on)."""
        if not self.timeouts:
            return
        self._activate(now)
        t = self.params.measurement_timeout
        if t > 0.0 and self.last_sample is not None and now - self.last_sample > t:
            self.memory.report(MEASUREMENT_TIMEOUT, now, Report.FAILED)
        self._check_setpoint(now, None)

    def _check_setpoint(self, now: float, x_pst: float | None) -> None:
        t = self.params.setpoint_timeout
        if not self.timeouts or t <= 0.0 or self.last_setpoint is None or now - self.last_setpoint <= t:
            return
        if not self.memory.active(SETPOINT_TIMEOUT):  # (again, after a clear)
            self.memory.report(SETPOINT_TIMEOUT, now, Report.FAILED)
        if self._fallback is None:
            start = self._x_ref if self._x_ref is not None else x_pst
            self._fallback = (now, 0.0 if start is None else start)

    # -- outputs
    def x_ref(self, now: float, x_pst: float) -> float:
        """The set-point the law tracks at ``now`` [m] (the measurement until one arrived)."""
        p = self.params
        if self._fallback is not None and p.timeout_reaction == "safe_position":
            t0, x0 = self._fallback
            step = p.safe_speed * max(0.0, now - t0)
            return max(x0 - step, p.safe_position) if x0 > p.safe_position else min(x0 + step, p.safe_position)
        return x_pst if self._x_ref is None else self._x_ref

    def override(self) -> tuple[float, float, float, float] | None:
        """Duty cycles that replace the law's now, or None."""
        if self._measurement_code.active or _any_active(self._sensor_codes):
            return CLOSED
        if self._setpoint_code.active and self.params.timeout_reaction == "exhaust":
            return EXHAUST
        return None

    def command(self, duty_law: Duty) -> tuple[float, float, float, float]:
        """The duty cycles (sl, bl, se, be) to command for the law's ``duty_law``: the override if any, else the
        law's with the degraded modes applied (docs/ecu.md): a lost supply closes the load valves; a valve
        stuck closed or clogged has its flow moved to the other valve of its side."""
        override = self.override()
        return self.degraded(duty_law) if override is None else override

    def degraded(self, duty_law: Duty) -> tuple[float, float, float, float]:
        """The law's duty cycles (sl, bl, se, be) with the degraded modes applied (:meth:`command` without the
        override)."""
        u0, u1, u2, u3 = duty_law.tolist() if isinstance(duty_law, np.ndarray) else (float(v) for v in duty_law)
        if self._supply_lost_code.active:
            u0 = u1 = 0.0
        for closed, clogged in self._degraded:
            if closed.active or clogged.active:
                break
        else:
            return u0, u1, u2, u3
        f = [self._flow_factor(j) for j in range(len(VALVES))]
        if any(v < 1.0 for v in f):
            a = self._areas
            u0, u1 = reallocate(u0, u1, a[0], a[1], f[0], f[1])
            u2, u3 = reallocate(u2, u3, a[2], a[3], f[2], f[3])
        return u0, u1, u2, u3

    def _flow_factor(self, j: int) -> float:
        """The share of its flow valve ``j`` (of VALVES) passes as the codes say: 0 stuck closed, its estimate if
        clogged, else 1."""
        closed, clogged = self._degraded[j]
        if closed.active:
            return 0.0
        if clogged.active and self.flow is not None:
            return min(max(float(self.flow.theta[j]), self.params.theta_closed), 1.0)
        return 1.0

    def take_reset(self) -> bool:
        """Whether the law should restart from the next measurement (read once)."""
        reset, self.needs_reset = self.needs_reset, False
        return reset


def _any_active(codes: tuple[TroubleCode, ...]) -> bool:
    for c in codes:
        if c.active:
            return True
    return False


def reallocate(u_small: float, u_big: float, A_small: float, A_big: float, f_small: float, f_big: float
               ) -> tuple[float, float]:
    """Duty cycles of one side's (small, big) valves that pass the flow area ``u_small A_small + u_big A_big``
    [m^2] the law asked for when they pass only ``f_small``, ``f_big`` of theirs: the small valve first (as
    the allocation does), the rest on the big one, each at most fully open."""
    demand = u_small * A_small + u_big * A_big
    small = min(1.0, demand / (f_small * A_small)) if f_small > 0.0 else 0.0
    rest = demand - small * f_small * A_small
    big = min(1.0, rest / (f_big * A_big)) if f_big > 0.0 else 0.0
    return small, big
