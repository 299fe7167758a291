"""Set-point preview: the controller's plan over the set-point it knows ``t_preview`` ahead.

In AMT clutch control the transmission controller plans the clutch trajectory, so the set-point
ahead is known. With ``t_preview = T > 0`` the controller gets, at each sample t, besides
``x_ref(t)`` also ``x_ref(t + T)``; :class:`PreviewPlanner` keeps those values of the last T
seconds, i.e. the set-point over ``(t, t + T]`` at the sample resolution, and makes of it

- the **planned target** ``g(t)`` that the reference shaper tracks instead of x_ref(t):
  ``g = (x_ref + y_b) / 2`` where ``y_b`` is the set-point run *backward* in time from
  ``x_ref(t + T)`` through a rate limiter at the speeds the actuator reaches at each position
  (M2's :func:`~epc_ros.models.m2.reachable_speed` with all load / all exhaust valves at the load
  pressure :func:`~epc_ros.models.m2.load_pressure`, times ``v_margin``, within the caps
  ``v_ref_up`` / ``v_ref_down``). Where the set-point moves no faster than that, ``y_b = x_ref``
  and ``g = x_ref``: a feasible ramp is tracked with no lead. Where it is faster, ``y_b`` leaves
  early (it arrives on time at the actuator's speed) and ``g`` halfway between: the piston, which
  the shaper then holds to the reachable speed, starts before the set-point and ends after it,
  with the error split about evenly before and after (an error mean near zero on the
  speed-limited arc, the optimality condition of min integral of (x - x_ref)^2 subject to a
  speed bound), instead of all of it after (a purely causal tracker) or all before (a plain
  time shift);
- the planned target and its speed **ahead** (:meth:`PreviewPlanner.ahead`): the controller
  starts a move early by the time its pressure needs to cross the friction band
  (:meth:`epc_ros.control.overrides.OverrideRules.early_start`).

A plain time shift of the reference (tracking ``x_ref(t + T)``) would make the piston lead on
every ramp, also on the feasible ones: the plan does not.
"""

from __future__ import annotations

import bisect
import math
from collections import deque

from ..models.m2 import M2Design
from ..models.parameters import Disturbances, Parameters
from .allocation import ValveFlows

N_SPEED = 141
"""Points of the speed table over the piston's travel (x_pst_lim1 .. x_pst_lim2)."""


class PreviewPlanner:
    """The set-point over the preview window and the planned target ``g`` (module docstring).

    ``t_preview`` [s] > 0; ``v_margin`` [-], ``v_up``, ``v_down`` [m/s] > 0 as the reference shaper's.
    """

    def __init__(self, p: Parameters, d: Disturbances, t_preview: float, v_margin: float = 1.0,
                 v_up: float = math.inf, v_down: float = math.inf) -> None:
        self.T = float(t_preview)
        flows, m2 = ValveFlows(p, d), M2Design(p, d)
        lo_x, hi_x = p.x_pst_lim1, p.x_pst_lim2
        self._x0, self._dx = lo_x, (hi_x - lo_x) / (N_SPEED - 1)
        self._v_hi: list[float] = []
        self._v_lo: list[float] = []
        for k in range(N_SPEED):
            x = lo_x + k * self._dx
            p_ch = m2.load_pressure(x)
            q = flows(p_ch)
            up = m2.reachable_speed(p_ch, x, q[0] + q[1])
            down = m2.reachable_speed(p_ch, x, q[2] + q[3])
            # a floor of 1 mm/s: a plan that never arrives is no plan (the shaper limits the speed anyway)
            self._v_hi.append(max(min(v_up, v_margin * up), 1e-3))
            self._v_lo.append(-max(min(v_down, v_margin * -down), 1e-3))
        self.reset()

    def reset(self) -> None:
        """Forget the window (a new start)."""
        self._s: deque[float] = deque()  # times of the previewed set-points [s]
        self._r: deque[float] = deque()  # the previewed set-points [m]
        self._y: deque[float] = deque()  # the backward rate-limited set-point there [m]
        self._t = -math.inf
        self._r_now = math.nan
        self._y_now = math.nan

    @property
    def ready(self) -> bool:
        """Whether a set-point has been pushed since the last reset."""
        return bool(self._s)

    def speeds(self, x: float) -> tuple[float, float]:
        """``(v_lo, v_hi)`` [m/s] of the plan at position ``x`` [m] (linear in the table)."""
        u = (x - self._x0) / self._dx
        k = min(max(int(u), 0), N_SPEED - 2)
        f = min(max(u - k, 0.0), 1.0)
        lo, hi = self._v_lo, self._v_hi
        return lo[k] + f * (lo[k + 1] - lo[k]), hi[k] + f * (hi[k + 1] - hi[k])

    def _limit(self, r: float, y_next: float, h: float) -> float:
        """The backward rate limiter's value ``h`` [s] before ``y_next`` [m], toward ``r`` [m]."""
        v_lo, v_hi = self.speeds(y_next)
        return min(max(r, y_next - v_hi * h), y_next - v_lo * h)

    def push(self, t: float, x_ref: float, x_ahead: float) -> None:
        """At sample time ``t`` [s]: the set-point ``x_ref`` now and ``x_ahead`` at ``t + T`` [m].

        A non-finite ``x_ahead`` (none received yet) counts as ``x_ref``. Updates the backward
        rate limiter from the new end until it meets its previous values (then nothing before changes).
        """
        s, r, y = self._s, self._r, self._y
        while s and s[0] <= t:
            s.popleft()
            r.popleft()
            y.popleft()
        if not math.isfinite(x_ahead):
            x_ahead = r[-1] if r else x_ref
        t_end = t + self.T
        if s and t_end <= s[-1]:  # time did not advance past the window's end: refresh the end value
            s.pop()
            r.pop()
            y.pop()
        s.append(t_end)
        r.append(float(x_ahead))
        y.append(float(x_ahead))
        # the hot loop of _limit, inlined (up to t_preview / dt samples per update while the window changes)
        x0, dx, top = self._x0, self._dx, N_SPEED - 2
        lo_t, hi_t = self._v_lo, self._v_hi
        y_next, s_next = y[-1], s[-1]
        for i in range(len(s) - 2, -1, -1):
            u = (y_next - x0) / dx
            k = min(max(int(u), 0), top)
            f = min(max(u - k, 0.0), 1.0)
            h = s_next - s[i]
            v_lo = lo_t[k] + f * (lo_t[k + 1] - lo_t[k])
            v_hi = hi_t[k] + f * (hi_t[k + 1] - hi_t[k])
            value = min(max(r[i], y_next - v_hi * h), y_next - v_lo * h)
            if value == y[i]:
                break
            y[i] = value
            y_next, s_next = value, s[i]
        self._t = t
        self._r_now = float(x_ref)
        self._y_now = self._limit(x_ref, y[0], s[0] - t)

    def target(self) -> float:
        """The planned target ``g(t)`` [m] at the last :meth:`push`."""
        return 0.5 * (self._r_now + self._y_now)

    def ahead(self, tau: float) -> tuple[float, float]:
        """``(g, g')`` [m, m/s]: the planned target and its speed ``tau`` [s] (0 <= tau <= T) after the
        last :meth:`push` (nearest previewed sample at or before ``t + tau``, speed toward the next)."""
        s, r, y = self._s, self._r, self._y
        i = bisect.bisect_right(s, self._t + tau + 1e-12)  # the first previewed sample after t + tau
        if i >= len(s):
            return 0.5 * (r[-1] + y[-1]), 0.0
        g_i = 0.5 * (r[i] + y[i])
        g_prev, s_prev = (0.5 * (r[i - 1] + y[i - 1]), s[i - 1]) if i > 0 else (self.target(), self._t)
        return g_prev, (g_i - g_prev) / (s[i] - s_prev)
