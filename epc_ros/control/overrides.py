"""Rules that override the linearising law's sigma_v while tracking (the law has no model of
the friction band; these are what it would get wrong at its edge).

In order of precedence:

1. **early start** (with preview): a move the plan starts within the time the pressure needs to
   cross the friction band gets full flow now (:meth:`OverrideRules.early_start`);
2. **breakaway**: the set-point runs off faster than ``v_break`` while the piston is (still)
   slower, behind it: full flow in its direction (crosses the friction band and accelerates
   at the actuator's limit);
3. **no push back**: a moving reference gets no flow against its direction until the piston is
   ``e_reverse`` ahead of it (the reference catches up; with Coulomb friction a reversal costs
   the whole friction band and starts stick-slip hunting).
"""

from __future__ import annotations

import math

from ..models.m1 import M1
from ..models.m2 import M2Design
from .params import ControllerParams
from .preview import PreviewPlanner


class OverrideRules:
    """The rules of the module docstring on ``params``; ``model``: M2 as the controller models it,
    ``friction``: M1 for its sliding friction (the early start's band)."""

    def __init__(self, params: ControllerParams, model: M2Design, friction: M1) -> None:
        self.v_break, self.e_reverse, self.v_hold = params.v_break, params.e_reverse, params.v_hold
        self.model, self._friction = model, friction

    def apply(self, sigma: float, lo: float, hi: float, early: int, v_set: float, x_set: float, x_hat: float,
              v_hat: float, v_r: float, e_T: float) -> float:
        """sigma_v [kg/s] after the rules, from the law's clipped ``sigma`` in ``[lo, hi]``.

        ``early``: :meth:`early_start`'s verdict; ``v_set`` [m/s]: the set-point's rate, ``x_set`` [m]
        the set-point; ``x_hat`` [m], ``v_hat`` [m/s]: the observer's estimates; ``v_r`` [m/s]: the
        reference speed and ``e_T = x_T - x_r`` [m] the error the command will meet (both at the
        loop delay ahead).
        """
        if early:
            return hi if early > 0 else lo
        if abs(v_set) > self.v_break and (x_set - x_hat) * v_set > 0.0 and abs(v_hat) < abs(v_set):
            return hi if v_set > 0.0 else lo
        if abs(v_r) > self.v_hold and sigma * v_r < 0.0 and math.copysign(e_T, v_r) < self.e_reverse:
            return 0.0
        return sigma

    def early_start(self, plan: PreviewPlanner, flows: tuple[float, float, float, float], p_ch: float,
                    x_hat: float, v_hat: float) -> int:
        """+1 (-1) to open all load (exhaust) valves now, for a move up (down) that the plan starts
        within the time the pressure needs to cross the friction band; else 0.

        The crossing time is the band's half-width in pressure, M1's sliding friction
        ``F_fr(p_ch) / A_pst``, over M2's chamber rate at rest with all valves of that side open
        (``flows``: each valve's full flow at ``p_ch`` [kg/s]), capped at ``t_preview``. The rule is
        the breakaway rule applied that far ahead: the planned target then runs off faster than
        ``v_break`` and the piston, behind it, is slower.
        """
        if not plan.ready:
            return 0
        model = self.model
        dp_band = abs(self._friction.F_fr(p_ch, 1.0)) / model.A_pst  # at 1 m/s the sigmoid is saturated: sliding
        for side, sigma in ((1, flows[0] + flows[1]), (-1, flows[2] + flows[3])):
            rate = side * model.chamber_rate(p_ch, 0.0, x_hat, sigma)
            t_cross = min(dp_band / rate, plan.T) if rate > 0.0 else plan.T
            g, v_g = plan.ahead(t_cross)
            if side * v_g > self.v_break and side * (g - x_hat) > 0.0 and side * v_hat < side * v_g:
                return side
        return 0
