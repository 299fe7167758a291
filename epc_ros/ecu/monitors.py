"""Signal plausibility monitors of the ECU: rate of change beyond what the actuator can do, and a
measurement frozen while the valves are commanded so that it must move. Pure Python, no ROS.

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
from .dtc import Report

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


class RateMonitor:
    """|dy/dt| between two samples against ``bound`` [unit/s]: PREFAILED above, else PREPASSED.

    The interval counts as at least ``dt_min`` [s]: samples received in a burst (their receipt
    times close together) each still carry a plant step's change.
    """

    def __init__(self, bound: float, dt_min: float) -> None:
        self.bound = bound
        self.dt_min = dt_min
        self._last: tuple[float, float] | None = None

    def check(self, t: float, y: float) -> Report | None:
        """The report for sample ``y`` at ``t`` [s] (None: the first sample)."""
        last, self._last = self._last, (t, y)
        if last is None:
            return None
        dt = max(t - last[0], self.dt_min)
        return Report.PREFAILED if abs(y - last[1]) > self.bound * dt else Report.PREPASSED


class FrozenMonitor:
    """A measurement that stays within ``band`` (0: bit-identical) of where it froze while it must move.

    :meth:`check` per sample: PREFAILED when it did not leave the band although :attr:`must_move`
    (set by the caller from the commanded valves and the model before the sample), PREPASSED when
    it left the band (the band restarts there), None otherwise (a hold: no evidence either way).
    """

    def __init__(self, band: float) -> None:
        self.band = band
        self.must_move = False
        self.still = False
        """The last sample stayed within the band (frozen, or at rest: a sample cannot tell)."""
        self._ref: float | None = None

    def check(self, y: float) -> Report | None:
        self.still = self._ref is not None and abs(y - self._ref) <= self.band
        if not self.still:
            self._ref = y
            return Report.PREPASSED
        return Report.PREFAILED if self.must_move else None
