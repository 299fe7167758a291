"""The emulated ECU's own fault handling around the position controller: communication
and plausibility monitors, their trouble codes (:mod:`epc_ros.ecu.dtc`) and the reactions.
Pure Python, no ROS: the controller node calls it, an offline loop can too.

Monitors (times on one monotonic clock [s], the caller's):

- **set-point timeout** (``U0101-87``, lost communication with the transmission controller,
  message missing): no set-point for ``setpoint_timeout``; checked on every plant sample and
  on :meth:`EcuSupervisor.check`, qualified at once (the timeout is the debouncing). It passes
  again after ``recovery_setpoints`` fresh set-points (counter debouncing);
- **measurement timeout** (``P0805-31``, clutch position sensor, no signal): no plant sample
  for ``measurement_timeout``, checked on :meth:`EcuSupervisor.check`; passes on the next
  samples as the set-point timeout does;
- **position out of range** (``P0806-29``) and **pressure out of range** (``P1900-29``): a sample
  outside the plausible band, counter-debounced (4 samples in a row qualify, 4 good ones pass).

Reactions:

- set-point timeout, ``timeout_reaction``: ``hold`` tracks the last set-point; ``safe_position``
  moves the set-point from the last one to ``safe_position`` at ``safe_speed`` and holds it
  there; ``exhaust`` overrides the duty cycles with (0, 0, 1, 1): both exhaust valves open, the
  piston returns to its engaged rest at x = 0 (EPC_MODEL.md). Tracking resumes on recovery
  (after ``exhaust`` from a reset law state);
- a measurement timeout or an implausible position closes all four valves (0, 0, 0, 0): the
  air stays in the chamber and the piston where it is; no closed loop on a sample that is
  missing or wrong. An implausible pressure alone is raised, and the loop goes on (the law
  needs the pressure only through its observer's correction).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..schema import ParameterError, spec, validate_settings
from .dtc import CodeSpec, Debounce, EventMemory, Report

Duty = Sequence[float] | np.ndarray
"""Duty cycles (sl, bl, se, be) in [0, 1]."""
REACTIONS = ("hold", "safe_position", "exhaust")
EXHAUST = (0.0, 0.0, 1.0, 1.0)
"""Duty cycles (sl, bl, se, be) of the exhaust reaction."""
CLOSED = (0.0, 0.0, 0.0, 0.0)
"""All valves closed: what a missing or implausible measurement leaves."""

SETPOINT_TIMEOUT, MEASUREMENT_TIMEOUT = "setpoint_timeout", "measurement_timeout"
POSITION_RANGE, PRESSURE_RANGE = "position_range", "pressure_range"
CODES = (
    CodeSpec(0xC10187, SETPOINT_TIMEOUT, "no set-point (epc/x_ref) within setpoint_timeout"),
    CodeSpec(0x080531, MEASUREMENT_TIMEOUT, "no plant sample within measurement_timeout"),
    CodeSpec(0x080629, POSITION_RANGE, "x_pst outside [x_plausible_min, x_plausible_max]"),
    CodeSpec(0x190029, PRESSURE_RANGE, "p_ch outside [p_plausible_min, p_plausible_max]"),
)
"""The codes (timeouts: their FDC step is set from ``recovery_setpoints``; ranges: 4 samples
qualify, 4 pass)."""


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
    x_plausible_min: float = spec(-0.006, "m", "any", "lowest plausible x_pst (the lower stop -5 mm, less 1 mm)")
    x_plausible_max: float = spec(0.031, "m", "any", "highest plausible x_pst (the upper stop 30 mm, plus 1 mm)")
    p_plausible_min: float = spec(1e4, "Pa", "nonneg", "lowest plausible absolute p_ch")
    p_plausible_max: float = spec(2.5e6, "Pa", "pos", "highest plausible absolute p_ch")

    def __post_init__(self) -> None:
        validate_settings(self)
        if not self.x_plausible_min < self.x_plausible_max:
            raise ParameterError(f"x_plausible_min={self.x_plausible_min!r} [m] must be < x_plausible_max")
        if not self.p_plausible_min < self.p_plausible_max:
            raise ParameterError(f"p_plausible_min={self.p_plausible_min!r} [Pa] must be < p_plausible_max")
        if not self.x_plausible_min <= self.safe_position <= self.x_plausible_max:
            raise ParameterError(f"safe_position={self.safe_position!r} [m] must lie within the plausible positions")


class EcuSupervisor:
    """Monitors, trouble codes and reactions; see the module docstring."""

    def __init__(self, params: EcuParams | None = None, *, timeouts: bool = True) -> None:
        self.memory = EventMemory(CODES)
        self.reconfigure(params or EcuParams())
        self.timeouts = timeouts
        """False: the timeout monitors are off (lockstep: set-points and samples come per step)."""
        self.last_setpoint: float | None = None
        self.last_sample: float | None = None
        self._x_ref: float | None = None
        self._fallback: tuple[float, float] | None = None  # (time, set-point) at the timeout
        self.needs_reset = False
        """True once an overriding reaction ended: the law should restart from the measurement."""

    def reconfigure(self, params: EcuParams) -> None:
        """New limits and reactions; the codes keep their states."""
        self.params = params
        step = -(-128 // params.recovery_setpoints)
        for name in (SETPOINT_TIMEOUT, MEASUREMENT_TIMEOUT):
            code = self.memory.codes[name]
            code.spec = replace(code.spec, debounce=Debounce(step, step))

    # -- inputs
    def setpoint(self, now: float, x_ref: float) -> None:
        """A set-point arrived at ``now``."""
        if self.timeouts and self.memory.active(SETPOINT_TIMEOUT):
            self.memory.report(SETPOINT_TIMEOUT, now, Report.PREPASSED)
            if not self.memory.active(SETPOINT_TIMEOUT):
                self._fallback = None
                self.needs_reset |= self.params.timeout_reaction == "exhaust"
        self.last_setpoint = now
        self._x_ref = x_ref

    def sample(self, now: float, p_ch: float, x_pst: float) -> None:
        """A plant sample arrived at ``now``: range monitors, and the set-point timeout."""
        p = self.params
        if self.timeouts and self.memory.active(MEASUREMENT_TIMEOUT):
            self.memory.report(MEASUREMENT_TIMEOUT, now, Report.PREPASSED)
            self.needs_reset |= not self.memory.active(MEASUREMENT_TIMEOUT)
        self.last_sample = now
        was = self.memory.active(POSITION_RANGE)
        self.memory.report(POSITION_RANGE, now, Report.PREPASSED if p.x_plausible_min <= x_pst <= p.x_plausible_max
                           else Report.PREFAILED)
        self.needs_reset |= was and not self.memory.active(POSITION_RANGE)
        self.memory.report(PRESSURE_RANGE, now, Report.PREPASSED if p.p_plausible_min <= p_ch <= p.p_plausible_max
                           else Report.PREFAILED)
        self._check_setpoint(now, x_pst)

    def check(self, now: float) -> None:
        """Timer: both timeouts (a stopped plant sends no samples to check on)."""
        if not self.timeouts:
            return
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
        m = self.memory
        if m.active(MEASUREMENT_TIMEOUT) or m.active(POSITION_RANGE):
            return CLOSED
        if m.active(SETPOINT_TIMEOUT) and self.params.timeout_reaction == "exhaust":
            return EXHAUST
        return None

    def update(self, now: float, duty: Duty, status: Any) -> None:
        """After each law update at ``now`` [s]: the law's ``duty`` cycles and its status
        (``PositionController.last``), for monitors that watch the law. None here yet."""

    def command(self, duty: Duty) -> Duty:
        """The duty cycles that go out for the law's ``duty``: an override, or ``duty``."""
        return self.override() or duty

    def take_reset(self) -> bool:
        """Whether the law should restart from the next measurement (read once)."""
        reset, self.needs_reset = self.needs_reset, False
        return reset
