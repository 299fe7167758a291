"""The M2-based position controller as plain objects (no ROS): law, observer, allocation, PWM."""

from __future__ import annotations

from .allocation import Pwm, allocate, full_flows
from .closed_loop import ClosedLoopResult, figures, run_closed_loop, settling_time, switch_count
from .controller import ControllerState, PositionController
from .params import ControllerParams, replace_params
from .profiles import PROFILES, XRefProfile, clutch_engagement, clutch_ramps, step_5mm

__all__ = [
    "PROFILES", "ClosedLoopResult", "ControllerParams", "ControllerState", "PositionController",
    "Pwm", "XRefProfile", "allocate", "clutch_engagement", "clutch_ramps", "figures", "full_flows",
    "replace_params", "run_closed_loop", "settling_time", "step_5mm", "switch_count",
]
