"""Reference filter: smooth x_r and its first three derivatives from a step set-point.

Two stages: a rate limiter moves an intermediate set-point w toward x_set at no more than
``v_up`` (x rising) / ``v_down`` (x falling) [m/s] and stops while the valves are saturated
in the direction of travel (saturation awareness: the reference waits for the plant); then
the linear filter ``(s + omega)^3`` with state ``[x_r, x_r', x_r'']`` and
``x_r''' = omega^3 (w - x_r) - 3 omega^2 x_r' - 3 omega x_r''`` (unit DC gain, no overshoot).
``preview`` gives the reference a loop delay ahead (delay compensation), ``w_rate`` the speed of
w (the pressure hold is entered from a tracked reference only while w holds still).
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
        self.w_rate = 0.0  # speed of w over the last interval [m/s]

    def reset(self, x: float) -> None:
        """At rest at position ``x`` [m]."""
        self.q = [float(x), 0.0, 0.0]
        self.w = float(x)
        self.w_rate = 0.0

    def jerk(self) -> float:
        """x_r''' [m/s^3] for the current state."""
        return self._jerk(self.q, self.w)

    def _jerk(self, q: list[float], w: float) -> float:
        c = self._coef
        return c[0] * (w - q[0]) - c[1] * q[1] - c[2] * q[2]

    def advance(self, x_set: float, dt: float, hold_up: bool = False, hold_down: bool = False) -> None:
        """Advance by ``dt`` [s] toward ``x_set`` [m]; ``hold_up``/``hold_down`` stop w rising/falling."""
        w_new = self._limited(x_set, dt, hold_up, hold_down)
        # w ramps linearly over the interval: its mean enters the zero-order-hold filter
        self.q = self._lti.step(self.q, (0.5 * (self.w + w_new),), dt)
        self.w_rate = (w_new - self.w) / dt if dt > 0.0 else 0.0
        self.w = w_new

    def preview(
        self, x_set: float, dt: float, hold_up: bool = False, hold_down: bool = False
    ) -> tuple[float, float, float, float]:
        """x_r and its first three derivatives ``dt`` [s] ahead with ``x_set`` held; the state is unchanged."""
        w_new = self._limited(x_set, dt, hold_up, hold_down)
        q = self._lti.step(self.q, (0.5 * (self.w + w_new),), dt)
        return q[0], q[1], q[2], self._jerk(q, w_new)

    def _limited(self, x_set: float, dt: float, hold_up: bool, hold_down: bool) -> float:
        """The rate limiter's w after ``dt`` [s] toward ``x_set`` [m]."""
        w_old = self.w
        step = x_set - w_old
        if step > 0.0:
            return w_old if hold_up else w_old + min(step, self.v_up * dt)
        return w_old if hold_down else w_old + max(step, -self.v_down * dt)

    def derivatives(self) -> np.ndarray:
        """``[x_r, x_r', x_r'', x_r''']`` [m, m/s, m/s^2, m/s^3]."""
        return np.array([self.q[0], self.q[1], self.q[2], self.jerk()])
