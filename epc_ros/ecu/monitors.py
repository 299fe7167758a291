"""Signal plausibility monitors of the ECU: rate of change beyond what the actuator can do, and a
measurement frozen while the valves are commanded so that it must move: their bounds here, their
checks per sample compiled (:func:`~epc_ros.ecu._kernels.signal_monitors`). No ROS.

The bounds come from the controller's model (M2 with M1's valves, EPC_MODEL.md):

- position rate: M2's :func:`~epc_ros.models.m2.reachable_speed` with all load (or all exhaust)
  valves fully open, p_ch on the load curve, at the highest supply pressure ``p_sup_max``,
  the largest over the stroke, times ``rate_margin``;
- pressure rate: M2's chamber equation with the largest valve flow (all load valves open into
  the smallest chamber at p_amb, or all exhaust valves open at p_sup_max) plus the compression
  by the piston at that speed, times ``rate_margin``.

The margin covers what the sustained-speed bound leaves out: the piston leaving the friction
band faster than it can keep up (stick-slip jumps), measurement noise over one sample.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models.clutch import chamber_volume
from ..models.m2 import load_pressure, reachable_speed
from ..models.orifice import signed_flow
from ..models.parameters import Disturbances, Parameters

X_SAMPLES = 71
"""Positions over the stroke at which the speed bound is evaluated."""


@dataclass(frozen=True)
class RateBounds:
    """Largest plausible |dx_pst/dt| [m/s] and |dp_ch/dt| [Pa/s] (margin included)."""

    v_max: float
    dp_max: float


def rate_bounds(p: Parameters, d: Disturbances, p_sup_max: float, margin: float) -> RateBounds:
    """The bounds (module docstring) for the model ``p``, ``d`` at supply ``max(p_sup_max, d.p_sup)`` [Pa]."""
    p_sup = max(p_sup_max, d.p_sup)
    T, kappa, R = d.T_amb, p.kappa, p.R
    A_load = p.A_eff("sl") + p.A_eff("bl")
    A_exh = p.A_eff("se") + p.A_eff("be")
    v = 0.0
    for x in np.linspace(p.x_pst_lim1, p.x_pst_lim2, X_SAMPLES):
        p_ch = min(max(load_pressure(p, d, float(x)), 1.01 * d.p_amb), 0.99 * p_sup)
        up = A_load * signed_flow(1.0, p_sup, T, p_ch, T, kappa, R)
        down = -A_exh * signed_flow(1.0, p_ch, T, d.p_amb, T, kappa, R)
        v = max(v, abs(reachable_speed(p, d, p_ch, float(x), up)), abs(reachable_speed(p, d, p_ch, float(x), down)))
    V_min = chamber_volume(p.x_pst_lim1, p.V_d, p.A_pst)
    sigma = max(A_load * signed_flow(1.0, p_sup, T, d.p_amb, T, kappa, R),
                A_exh * signed_flow(1.0, p_sup, T, d.p_amb, T, kappa, R))
    dp = p.n_pol * (R * T * sigma + p_sup * p.A_pst * v) / V_min
    return RateBounds(margin * v, margin * dp)
