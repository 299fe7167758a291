"""Controller parameters: a frozen, validated dataclass overridable by field name.

The ROS controller node maps every field 1:1 to a ROS parameter of the same name.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..models.parameters import ParameterError, check_value
from ..models.parameters import spec as _p

POLE_SHAPES: tuple[str, ...] = ("triple", "butterworth")

T_PREVIEW_MAX = 0.2
"""Longest set-point preview [s] (``t_preview``)."""


@dataclass(frozen=True)
class ControllerParams:
    """Parameters of :class:`~epc_ros.control.controller.PositionController` (SI units)."""

    lambda_c: float = _p(100.0, "rad/s", "pos", "bandwidth of the designed x_pst error dynamics")
    pole_shape: str = _p("triple", "-", "shape", "error-dynamics poles: triple or butterworth")
    lambda_i: float = _p(0.0, "rad/s", "nonneg", "integral-action pole (0: no integrator on e)")
    omega_ref: float = _p(120.0, "rad/s", "pos",
                          "smoothing of the shaped reference: triple pole of its acceleration transients")
    omega_track: float = _p(40.0, "rad/s", "pos",
                            "shaped reference's gain toward the set-point near it (double pole at -2 omega_track)")
    a_ref: float = _p(4.0, "m/s^2", "pos", "largest acceleration of the shaped reference")
    v_margin: float = _p(1.0, "-", "pos",
                         "fraction of M2's reachable speed (full valves at the observed p_ch) the shaped reference"
                         " may use")
    t_vset: float = _p(0.004, "s", "pos", "window of the set-point rate estimate (the reference's speed feedforward)")
    e_lead: float = _p(1e-3, "m", "nonneg",
                       "lead of the shaped reference over the piston beyond which, while sigma_v is clipped, it moves"
                       " no faster than the piston")
    v_break: float = _p(0.01, "m/s", "pos",
                        "set-point speed above which a piston slower than the set-point, behind it, gets full flow"
                        " toward it (breakaway, time-optimal start)")
    e_reverse: float = _p(0.5e-3, "m", "nonneg",
                          "a moving reference gets valve flow against its direction only once the piston is this far"
                          " ahead")
    v_step: float = _p(0.5, "m/s", "pos", "set-point rates above this are steps: no speed feedforward")
    omega_obs: float = _p(300.0, "rad/s", "pos", "observer bandwidth (triple/double pole)")
    omega_p: float = _p(300.0, "rad/s", "nonneg", "pressure observer bandwidth (0: M2's chamber taken as exact)")
    force_order: int = _p(2, "-", "order", "lumped-force model of the observer: 0 none, 1 constant, 2 ramp")
    v_ref_up: float = _p(0.2, "m/s", "pos", "cap on the shaped reference's speed toward disengagement (x_pst rising)")
    v_ref_down: float = _p(0.2, "m/s", "pos", "cap on the shaped reference's speed toward engagement (x_pst falling)")
    int_limit: float = _p(0.01, "m s", "pos", "anti-windup bound of the integral of e")
    e_hold: float = _p(0.15e-3, "m", "nonneg",
                       "in-position window: pressure hold entered when |e| < e_hold at a steady reference (0: off)")
    e_hold_exit: float = _p(0.6e-3, "m", "pos",
                            "pressure hold left when |e| > e_hold_exit (> e_hold) or the set-point moves")
    v_hold: float = _p(2e-3, "m/s", "pos",
                       "reference (and, to enter the hold, piston) speed below which they count as steady")
    v_stuck: float = _p(0.3e-3, "m/s", "pos",
                        "|v_hat| below which the piston counts as stuck (enters the hold within e_hold_exit)")
    t_stuck: float = _p(0.03, "s", "pos", "time |v_hat| must stay below v_stuck for the piston to count as stuck")
    omega_hold: float = _p(20.0, "rad/s", "pos", "bandwidth of the hold's first-order p_ch loop")
    dp_hold: float = _p(4000.0, "Pa", "nonneg", "hold valves reopen at |p* - p_ch| > dp_hold, close below dp_hold / 4")
    t_dwell: float = _p(0.02, "s", "nonneg",
                        "hold valves stay closed at least this long before reopening"
                        " (M0's valves flow on 8-15 ms after closing)")
    e_trim: float = _p(0.05e-3, "m", "nonneg",
                       "deadband of the hold's position trim: integrates only while |e| > e_trim")
    tau_trim: float = _p(1.0, "s", "pos", "time constant of the hold's position trim (slower than the friction creep)")
    t_break: float = _p(0.5, "s", "nonneg",
                        "while stuck off the set-point, the hold's trim crosses half the friction band in at most"
                        " this time (breakaway by pressure; 0: off, the trim alone)")
    sigma_deadband: float = _p(0.0, "kg/s", "nonneg", "|sigma_v| below this gives all valves closed")
    u_big_min: float = _p(0.2, "-", "nonneg",
                          "on a set-point ramp, the smallest duty cycle given to a big valve (below: the small valve"
                          " alone); an M0 big valve snaps fully open from ~0.17")
    pwm_period: float = _p(0.0, "s", "nonneg", "on/off PWM period (0: fractional duty)")
    dt_max: float = _p(0.02, "s", "pos", "longest sample interval integrated; longer ones are clipped")
    t_delay: float = _p(0.0, "s", "nonneg",
                        "loop delay compensated (Smith predictor):"
                        " duty cycles act this long after their sample (0: off)")
    t_preview: float = dataclasses.field(default=0.0, metadata={
        "unit": "s", "check": "range", "range": (0.0, T_PREVIEW_MAX),
        "doc": "set-point preview: the controller is also given x_ref this long ahead and plans over it (0: off)"})

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            check = f.metadata["check"]
            if check == "shape":
                if value not in POLE_SHAPES:
                    raise ParameterError(
                        f"{f.name}: expected one of {', '.join(POLE_SHAPES)}, got {value!r}"
                    )
                continue
            if check == "order":
                if isinstance(value, bool) or value not in (0, 1, 2):
                    raise ParameterError(f"{f.name}: expected 0, 1 or 2, got {value!r}")
                continue
            if check == "range":
                check_value(f.name, value, f.metadata["unit"], "any")
                lo, hi = f.metadata["range"]
                if not lo <= value <= hi:
                    raise ParameterError(f"{f.name}={value!r} [{f.metadata['unit']}] is refused: must be in"
                                         f" [{lo:g}, {hi:g}]")
                continue
            check_value(f.name, value, f.metadata["unit"], check, verdict="refused")
        if not self.u_big_min < 1.0:
            raise ParameterError(f"u_big_min={self.u_big_min!r} [-] is refused: must be < 1")
        if self.e_hold_exit <= self.e_hold:
            raise ParameterError(f"e_hold_exit={self.e_hold_exit!r} [m] must be > e_hold={self.e_hold!r}")


def controller_fields() -> tuple[dataclasses.Field, ...]:
    """The fields of :class:`ControllerParams` (name, default, metadata unit/doc)."""
    return dataclasses.fields(ControllerParams)


def replace_params(params: ControllerParams, overrides: Mapping[str, Any]) -> ControllerParams:
    """A copy of ``params`` with ``overrides`` (name -> value) applied and validated."""
    known = {f.name: f for f in controller_fields()}
    unknown = sorted(set(overrides) - set(known))
    if unknown:
        raise ParameterError(f"unknown controller parameter: {', '.join(unknown)}")
    values: dict[str, Any] = {}
    for name, value in overrides.items():
        check = known[name].metadata["check"]
        if check == "shape" or isinstance(value, bool):
            values[name] = value
            continue
        if check == "order" and isinstance(value, float) and value.is_integer():
            value = int(value)
        if check == "order":
            values[name] = value
            continue
        try:
            values[name] = float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"{name}: expected a number, got {value!r}") from None
    return dataclasses.replace(params, **values)
