"""Reference shaping: x_r and its first three derivatives from the raw set-point, only as slow as the physics.

Two stages.

1. **Tracker** ``w`` (position, speed ``w'``, acceleration ``w''``): follows the set-point x_set with
   its rate as feedforward, within the speeds ``[v_lo, v_hi]`` the caller says the actuator can reach
   now (from M2 at the present pressure, :func:`epc_ros.models.m2.reachable_speed`) and the acceleration
   bound ``a_ref``. The set-point rate ``v_set`` is its mean slope over the last ``t_vset`` seconds; a
   rate above ``v_step`` is a step, not a ramp, and gets no feedforward. With ``e = w - x_set``:
   ``w'* = clip(v_set + c(e), v_lo, v_hi)``, ``w'' = clip(4 k (w'* - w'), -a_ref, a_ref)`` where
   ``c(e) = -sign(e) sqrt(2 a_b |e|)`` (the time-optimal braking curve, ``a_b = 0.8 a_ref``) and, inside
   the zone where that is steeper than ``k``, ``c(e) = -k e`` (double pole at ``-2k``, ``k = omega_track``).
   A feasible ramp is thus followed with no lag (w = x_set, w' = v_set); a faster one at the reachable
   speed, braking time-optimally onto the set-point.
2. **Smoothing** ``eps`` so that x_r'' stays continuous: ``x_r = w + eps`` where eps is the free response
   of ``(s + omega_ref)^3``, kicked by ``-delta w''`` whenever the tracker's acceleration changes. Then
   ``x_r''' = eps'''`` (w''' is 0 between changes). A change of w'' by ``da`` costs at most
   ``0.27 da / omega_ref^2`` of position.

``preview`` gives the reference a loop delay ahead (delay compensation), ``w_rate`` the tracker's speed
(the pressure hold is entered from a tracked reference only while the tracker holds still).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from ._kernels import track
from .lti import ZohLti

H_MAX = 5e-4
"""Longest integration step [s] of the tracker."""

BRAKE = 0.8
"""Braking acceleration of the tracker as a fraction of a_ref (the rest is margin for its speed loop)."""


class ReferenceShaper:
    """See the module docstring. ``omega_ref``, ``omega_track`` [rad/s]; ``a_ref`` [m/s^2];
    ``t_vset`` [s]; ``v_step`` [m/s]."""

    def __init__(self, omega_ref: float, omega_track: float = 40.0, a_ref: float = 4.0,
                 t_vset: float = 0.004, v_step: float = 0.5) -> None:
        w = float(omega_ref)
        self.omega = w
        self.k = float(omega_track)
        self.a_ref, self.a_brake = float(a_ref), BRAKE * float(a_ref)
        self.e_lin = 2.0 * self.a_brake / self.k**2  # |e| below which c(e) is linear
        self.t_vset, self.v_step = float(t_vset), float(v_step)
        self._coef = (w**3, 3.0 * w**2, 3.0 * w)
        A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-w**3, -3.0 * w**2, -3.0 * w]])
        self._lti = ZohLti(A, np.array([0.0, 0.0, w**3]), omega=w)
        self.reset(0.0)

    # ----------------------------------------------------------------- state
    def reset(self, x: float) -> None:
        """At rest at position ``x`` [m], the set-point history forgotten."""
        self.w, self.w_v, self.w_a = float(x), 0.0, 0.0
        self.eps = [0.0, 0.0, 0.0]
        self.v_set = 0.0
        self._clock = 0.0
        self._hist: deque[tuple[float, float]] = deque([(0.0, float(x))])

    @property
    def q(self) -> list[float]:
        """``[x_r, x_r', x_r'']`` [m, m/s, m/s^2]."""
        e = self.eps
        return [self.w + e[0], self.w_v + e[1], self.w_a + e[2]]

    @q.setter
    def q(self, value) -> None:
        """Put the reference at ``[x_r, x_r', x_r'']`` (the tracker there, no smoothing transient)."""
        self.w, self.w_v, self.w_a = (float(v) for v in value)
        self.eps = [0.0, 0.0, 0.0]

    def move_to(self, x: float) -> None:
        """Shift the reference to x_r = ``x`` [m], its derivatives kept (bumpless restart)."""
        self.w = float(x) - self.eps[0]

    @property
    def w_rate(self) -> float:
        """Speed of the tracker w [m/s]."""
        return self.w_v

    def jerk(self) -> float:
        """x_r''' [m/s^3] for the current state."""
        c, e = self._coef, self.eps
        return -c[0] * e[0] - c[1] * e[1] - c[2] * e[2]

    # ------------------------------------------------------------- stepping
    def advance(self, x_set: float, dt: float, v_lo: float = -math.inf, v_hi: float = math.inf) -> None:
        """Advance by ``dt`` [s] toward the set-point ``x_set`` [m] (its value at the end of the interval)
        with speeds in ``[v_lo, v_hi]`` [m/s] (``v_lo <= 0 <= v_hi``)."""
        if dt <= 0.0:
            return
        self._clock += dt
        h = self._hist
        h.append((self._clock, float(x_set)))
        while len(h) > 2 and h[1][0] <= self._clock - self.t_vset:
            h.popleft()
        t0, x0 = h[0]
        self.v_set = (x_set - x0) / (self._clock - t0) if self._clock > t0 else 0.0
        x_prev = h[-2][1]
        w, w_v, w_a = self._track(x_prev, x_set, dt, v_lo, v_hi)
        self.eps = self._lti.step(self.eps, (0.0,), dt)
        self.eps[2] -= w_a - self.w_a  # x_r'' stays continuous across the change of w''
        self.w, self.w_v, self.w_a = w, w_v, w_a

    def preview(self, x_set: float, dt: float, v_lo: float = -math.inf, v_hi: float = math.inf
                ) -> tuple[float, float, float, float]:
        """x_r and its first three derivatives ``dt`` [s] ahead with ``x_set`` held; the state is unchanged."""
        if dt <= 0.0:
            r = self.q
            return r[0], r[1], r[2], self.jerk()
        w, w_v, w_a = self._track(x_set, x_set, dt, v_lo, v_hi)
        e = self._lti.step(self.eps, (0.0,), dt)
        e[2] -= w_a - self.w_a
        c = self._coef
        return w + e[0], w_v + e[1], w_a + e[2], -c[0] * e[0] - c[1] * e[1] - c[2] * e[2]

    def _track(self, x_from: float, x_to: float, dt: float, v_lo: float, v_hi: float) -> tuple[float, float, float]:
        """The tracker's (w, w', w'') after ``dt`` [s], the set-point moving linearly from x_from to x_to."""
        v_ff = self.v_set if abs(self.v_set) <= self.v_step else 0.0
        v_ff = min(max(v_ff, v_lo), v_hi)
        return track(self.w, self.w_v, self.w_a, x_from, x_to, dt, v_ff, v_lo, v_hi, self.k, self.a_ref,
                     self.a_brake, self.e_lin, H_MAX)
