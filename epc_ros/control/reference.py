"""Reference filter: smooth x_r and its first three derivatives from a step set-point.

Two stages: a rate limiter moves an intermediate set-point w toward x_set at no more than
``v_up`` (x rising) / ``v_down`` (x falling) [m/s] and stops while the valves are saturated
in the direction of travel (saturation awareness: the reference waits for the plant); then
the linear filter ``(s + omega)^3`` with state ``[x_r, x_r', x_r'']`` and
``x_r''' = omega^3 (w - x_r) - 3 omega^2 x_r' - 3 omega x_r''`` (unit DC gain, no overshoot).
"""

from __future__ import annotations

import math

import numpy as np

from .lti import ZohLti


class ReferenceFilter:
    """See the module docstring. ``omega`` [rad/s]; ``v_up``, ``v_down`` [m/s] (inf: no limit)."""

    def __init__(self, omega: float, v_up: float = math.inf, v_down: float = math.inf) -> None:
        w = float(omega)
        self.omega = w
        self.v_up, self.v_down = float(v_up), float(v_down)
        self._coef = (w**3, 3.0 * w**2, 3.0 * w)
        A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-w**3, -3.0 * w**2, -3.0 * w]])
        self._lti = ZohLti(A, np.array([0.0, 0.0, w**3]), omega=w)
        self.q = [0.0, 0.0, 0.0]  # [x_r, x_r', x_r'']: Python floats (the hot path avoids tiny numpy arrays)
        self.w = 0.0

    def reset(self, x: float) -> None:
        """At rest at position ``x`` [m]."""
        self.q = [float(x), 0.0, 0.0]
        self.w = float(x)

    def jerk(self) -> float:
        """x_r''' [m/s^3] for the current state."""
        c, q = self._coef, self.q
        return c[0] * (self.w - q[0]) - c[1] * q[1] - c[2] * q[2]

    def advance(self, x_set: float, dt: float, hold_up: bool = False, hold_down: bool = False) -> None:
        """Advance by ``dt`` [s] toward ``x_set`` [m]; ``hold_up``/``hold_down`` stop w rising/falling."""
        w_old = self.w
        step = x_set - w_old
        if step > 0.0:
            w_new = w_old if hold_up else w_old + min(step, self.v_up * dt)
        else:
            w_new = w_old if hold_down else w_old + max(step, -self.v_down * dt)
        # w ramps linearly over the interval: its mean enters the zero-order-hold filter
        self.q = self._lti.step(self.q, (0.5 * (w_old + w_new),), dt)
        self.w = w_new

    def derivatives(self) -> np.ndarray:
        """``[x_r, x_r', x_r'', x_r''']`` [m, m/s, m/s^2, m/s^3]."""
        return np.array([self.q[0], self.q[1], self.q[2], self.jerk()])
