"""Controller parameters: a frozen, validated dataclass overridable by field name.

The ROS controller node maps every field 1:1 to a ROS parameter of the same name.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..schema import ParameterError, build, spec, validate_settings

POLE_SHAPES: tuple[str, ...] = ("triple", "butterworth")

T_PREVIEW_MAX = 0.2
"""Longest set-point preview [s] (``t_preview``)."""
T_DELAY_MAX = 0.1
"""Longest loop delay compensated [s] (``t_delay``): the predictor integrates over it in 1 ms
steps on every update (0.1 s: about 0.5 ms per update; 1e6 s hung the controller)."""


@dataclass(frozen=True)
class ControllerParams:
    """Parameters of :class:`~epc_ros.control.controller.PositionController` (SI units)."""

    lambda_c: float = spec(100.0, "rad/s", "pos", "bandwidth of the designed x_pst error dynamics")
    pole_shape: str = spec("triple", "-", POLE_SHAPES, "error-dynamics poles: triple or butterworth")
    lambda_i: float = spec(0.0, "rad/s", "nonneg", "integral-action pole (0: no integrator on e)")
    omega_ref: float = spec(120.0, "rad/s", "pos",
                            "smoothing of the shaped reference: triple pole of its acceleration transients")
    omega_track: float = spec(40.0, "rad/s", "pos",
                              "shaped reference's gain toward the set-point near it (double pole at -2 omega_track)")
    a_ref: float = spec(4.0, "m/s^2", "pos", "largest acceleration of the shaped reference")
    v_margin: float = spec(1.0, "-", "pos",
                           "fraction of M2's reachable speed (full valves at the observed p_ch) the shaped reference"
                           " may use")
    t_vset: float = spec(0.004, "s", "pos", "window of the set-point rate estimate (the reference's speed feedforward)")
    e_lead: float = spec(1e-3, "m", "nonneg",
                         "lead of the shaped reference over the piston beyond which, while sigma_v is clipped, it moves"
                         " no faster than the piston")
    v_break: float = spec(0.01, "m/s", "pos",
                          "set-point speed above which a piston slower than the set-point, behind it, gets full flow"
                          " toward it (breakaway, time-optimal start)")
    e_reverse: float = spec(0.5e-3, "m", "nonneg",
                            "a moving reference gets valve flow against its direction only once the piston is this far"
                            " ahead")
    v_step: float = spec(0.5, "m/s", "pos", "set-point rates above this are steps: no speed feedforward")
    omega_obs: float = spec(300.0, "rad/s", "pos", "observer bandwidth (triple/double pole)")
    omega_p: float = spec(300.0, "rad/s", "nonneg", "pressure observer bandwidth (0: M2's chamber taken as exact)")
    force_order: int = spec(2, "-", (0, 2), "lumped-force model of the observer: 0 none, 1 constant, 2 ramp")
    v_ref_up: float = spec(0.2, "m/s", "pos", "cap on the shaped reference's speed toward disengagement (x_pst rising)")
    v_ref_down: float = spec(0.2, "m/s", "pos", "cap on the shaped reference's speed toward engagement (x_pst falling)")
    int_limit: float = spec(0.01, "m s", "pos", "anti-windup bound of the integral of e")
    e_hold: float = spec(0.15e-3, "m", "nonneg",
                         "in-position window: pressure hold entered when |e| < e_hold at a steady reference (0: off)")
    e_hold_exit: float = spec(0.6e-3, "m", "pos",
                              "pressure hold left when |e| > e_hold_exit (> e_hold) or the set-point moves")
    v_hold: float = spec(2e-3, "m/s", "pos",
                         "reference (and, to enter the hold, piston) speed below which they count as steady")
    v_stuck: float = spec(0.3e-3, "m/s", "pos",
                          "|v_hat| below which the piston counts as stuck (enters the hold within e_hold_exit)")
    t_stuck: float = spec(0.03, "s", "pos",
                          "time |v_hat| must stay below v_stuck for the piston to count as stuck")
    omega_hold: float = spec(20.0, "rad/s", "pos", "bandwidth of the hold's first-order p_ch loop")
    dp_hold: float = spec(4000.0, "Pa", "nonneg",
                          "hold valves reopen at |p* - p_ch| > dp_hold, close below dp_hold / 4")
    t_dwell: float = spec(0.02, "s", "nonneg",
                          "hold valves stay closed at least this long before reopening"
                          " (M0's valves flow on 8-15 ms after closing)")
    e_trim: float = spec(0.05e-3, "m", "nonneg",
                         "deadband of the hold's position trim: integrates only while |e| > e_trim")
    tau_trim: float = spec(1.0, "s", "pos",
                           "time constant of the hold's position trim (slower than the friction creep)")
    t_break: float = spec(0.5, "s", "nonneg",
                          "while stuck off the set-point, the hold's trim crosses half the friction band in at most"
                          " this time (breakaway by pressure; 0: off, the trim alone)")
    sigma_deadband: float = spec(0.0, "kg/s", "nonneg", "|sigma_v| below this gives all valves closed")
    u_big_min: float = spec(0.2, "-", "nonneg",
                            "on a set-point ramp, the smallest duty cycle given to a big valve (below: the small valve"
                            " alone); an M0 big valve snaps fully open from ~0.17")
    pwm_period: float = spec(0.0, "s", "nonneg", "on/off PWM period (0: fractional duty)")
    dt_max: float = spec(0.02, "s", "pos", "longest sample interval integrated; longer ones are clipped")
    t_delay: float = spec(0.0, "s", (0.0, T_DELAY_MAX),
                          "loop delay compensated (Smith predictor):"
                          " duty cycles act this long after their sample (0: off)")
    t_preview: float = spec(0.0, "s", (0.0, T_PREVIEW_MAX),
                            "set-point preview: the controller is also given x_ref this long ahead and plans over it"
                            " (0: off)")

    def __post_init__(self) -> None:
        validate_settings(self)
        if not self.u_big_min < 1.0:
            raise ParameterError(f"u_big_min={self.u_big_min!r} [-] is refused: must be < 1")
        if self.e_hold_exit <= self.e_hold:
            raise ParameterError(f"e_hold_exit={self.e_hold_exit!r} [m] must be > e_hold={self.e_hold!r}")


def replace_params(params: ControllerParams, overrides: Mapping[str, Any]) -> ControllerParams:
    """A copy of ``params`` with ``overrides`` (name -> value) applied and validated."""
    return build(ControllerParams, overrides, params, noun="controller parameter")
