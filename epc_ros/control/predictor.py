"""Compensation of the loop delay (Smith-predictor style) on M2's model.

In the real-time loop a duty cycle computed from the sample stamped ``s`` acts at the plant
only at about ``s + T`` (transport, and the plant applying it from its next grid point). The
controller then knows what the plant receives in between: the commands of the last ``T``
seconds, still in flight. :class:`DelayPredictor` keeps that history of the applied sigma_v
(what the duty cycles give by M1's valve model), and

- :meth:`DelayPredictor.plant_input` gives the pressure observer the sigma_v that actually
  acted over a sample interval: the command history shifted by T (without this the observer
  sees a command T too early and its delta_p absorbs the difference);
- :meth:`DelayPredictor.predict` integrates M2 (``[p_ch, v_pst, x_pst]``, the estimated
  lumped force ``F_d + dF_d tau`` and pressure rate delta_p held) over the in-flight
  commands from now to ``now + T``: the state the new command will meet. The law is applied to
  that state and to the reference previewed by T, so the loop sees no delay as long as M2 and
  T are right.
"""

from __future__ import annotations

import math
from collections import deque

from ..models.m2 import M2Design
from ..models.parameters import Disturbances, Parameters

H_MAX = 1e-3
"""Longest step [s] of the prediction's Heun (RK2) integration."""


class DelayPredictor:
    """The in-flight commands over the loop delay ``t_delay`` [s] (> 0) and M2's prediction over it."""

    def __init__(self, p: Parameters, d: Disturbances, t_delay: float) -> None:
        self.p, self.d = p, d
        self._m2 = M2Design(p, d)
        self.T = float(t_delay)
        self._hist: deque[tuple[float, float]] = deque([(-math.inf, 0.0)])

    def reset(self) -> None:
        """Valves closed before the first command."""
        self._hist = deque([(-math.inf, 0.0)])

    def record(self, t: float, sigma_v: float) -> None:
        """The command stamped ``t`` [s] gives ``sigma_v`` [kg/s] from ``t + T`` on; drops what no
        later call needs (the commands that acted before ``t - T``)."""
        h = self._hist
        h.append((t, sigma_v))
        horizon = t - self.T
        while len(h) > 1 and h[1][0] <= horizon:
            h.popleft()

    def _pieces(self, a: float, b: float) -> list[tuple[float, float]]:
        """``(duration [s], sigma_v)`` of the command history over [a, b], in order."""
        h = self._hist
        out = []
        for i, (t_i, s_i) in enumerate(h):
            t_next = h[i + 1][0] if i + 1 < len(h) else math.inf
            lo, hi = max(a, t_i), min(b, t_next)
            if hi > lo:
                out.append((hi - lo, s_i))
        return out

    def plant_input(self, t0: float, t1: float) -> float:
        """Mean sigma_v [kg/s] acting at the plant over [t0, t1] (t1 > t0; the commands T earlier)."""
        return sum([dur * s for dur, s in self._pieces(t0 - self.T, t1 - self.T)]) / (t1 - t0)

    def predict(
        self, t: float, p_ch: float, v_pst: float, x_pst: float, F_d: float, dF_d: float, delta_p: float
    ) -> tuple[float, float, float, float]:
        """``(p_ch, v_pst, x_pst, F_d)`` [Pa, m/s, m, N] at ``t + T`` from the estimates at ``t``."""
        m2 = self._m2

        def rhs(pc: float, v: float, x: float, F: float, sigma: float) -> tuple[float, float]:
            return m2.chamber_rate(pc, v, x, sigma) + delta_p, m2.piston_accel(pc, v, x, F)

        pc, v, x, F = p_ch, v_pst, x_pst, F_d
        for dur, sigma in self._pieces(t - self.T, t):
            n = max(1, math.ceil(dur / H_MAX - 1e-9))
            h = dur / n
            for _ in range(n):
                dp1, dv1 = rhs(pc, v, x, F, sigma)
                pe, ve, xe, Fe = pc + h * dp1, v + h * dv1, x + h * v, F + h * dF_d
                dp2, dv2 = rhs(pe, ve, xe, Fe, sigma)
                pc, x = pc + 0.5 * h * (dp1 + dp2), x + 0.5 * h * (v + ve)
                v, F = v + 0.5 * h * (dv1 + dv2), Fe
        return pc, v, x, F
