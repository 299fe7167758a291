"""Hybrid stiff integrator: Rosenbrock-W 2(3) (Shampine & Reichelt, MATLAB ode23s).

Why this and not ``solve_ivp``: M0 has contact eigenvalues near 1e9 1/s and switches mode
(power stages, unilateral stops, stick/slip). Each step here

- freezes the model's discrete mode at the step start, so the Jacobian never straddles a
  mode boundary (a finite-difference Jacobian across one makes implicit solvers stall);
- is linearly implicit and L-stable: one Jacobian, one factorisation and three solves, no Newton loop,
  so a step costs the same every time (good for a real-time plant);
- is a W-method: second order with an approximate Jacobian;
- checks the mode at the step end; if a guard changed sign, the step is shortened by
  secant interpolation until it ends just past the switching surface (within the model's
  ``guard_tol``), then the model's ``reset`` snaps the state onto it.

:class:`Stepper` advances one model with the inputs held; it keeps its step size across
calls, so a plant timer calling ``advance_to(now, u)`` every tick loses no simulated time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..models.base import Model

_D = 1.0 / (2.0 + math.sqrt(2.0))
_E32 = 6.0 + math.sqrt(2.0)


class SolverError(RuntimeError):
    """The integrator could not make progress (step size underflow or non-finite state)."""


@dataclass(frozen=True)
class Step:
    """One accepted step from t0 to t0 + h, with what the dense output needs."""

    t0: float
    h: float
    x0: np.ndarray
    k1: np.ndarray
    k2: np.ndarray
    x1: np.ndarray

    def interpolate(self, t: np.ndarray) -> np.ndarray:
        """States at times ``t`` inside [t0, t0 + h] (ode23s dense output), shape (len(t), n)."""
        s = ((np.asarray(t) - self.t0) / self.h)[:, None]
        c1 = s * (1.0 - s) / (1.0 - 2.0 * _D)
        c2 = s * (s - 2.0 * _D) / (1.0 - 2.0 * _D)
        return self.x0 + self.h * (c1 * self.k1 + c2 * self.k2)


class Stepper:
    """Advances ``model`` in time with piecewise-constant inputs.

    rtol: relative tolerance; the model's ``atol`` gives the absolute ones per state.
    h_max: largest step [s]. Statistics: ``n_steps``, ``n_rejected``, ``n_events``.
    """

    def __init__(
        self,
        model: Model,
        x0: np.ndarray | None = None,
        t0: float = 0.0,
        *,
        rtol: float = 1e-4,
        h_max: float = 5e-3,
        h_init: float = 1e-6,
    ) -> None:
        self.model = model
        self.t = float(t0)
        self.x = np.array(model.initial_state() if x0 is None else x0, dtype=float)
        self.rtol = rtol
        self.h_max = h_max
        self.h = h_init
        self.n_steps = 0
        self.n_rejected = 0
        self.n_events = 0
        self._eye = np.eye(self.x.size)
        self._fsal: tuple | None = None
        self._last_x1: np.ndarray | None = None

    # ----------------------------------------------------------------- public
    def advance_to(self, t_end: float, u) -> np.ndarray:
        """Integrate to ``t_end`` with inputs ``u`` held; returns the state there."""
        u = np.asarray(u, dtype=float)
        while self.t < t_end:
            self.step(t_end, u)
        return self.x

    def advance(self, dt: float, u) -> np.ndarray:
        """Integrate by ``dt`` [s] with inputs ``u`` held."""
        return self.advance_to(self.t + dt, u)

    def step(self, t_limit: float, u: np.ndarray) -> Step:
        """Take one accepted step, not beyond ``t_limit``; returns it (for dense output)."""
        model, x0, t0 = self.model, self.x, self.t
        q0 = model.mode(x0, u)
        fsal = self._fsal
        if fsal is not None and fsal[0] is x0 and fsal[1] == q0 and fsal[2] is model and np.array_equal(fsal[3], u):
            f0 = fsal[4]  # f(x1) of the last step, same mode and inputs: first same as last
        else:
            f0 = model.rhs(x0, u, q0)
        J = model.jac(x0, u, q0)
        n = x0.size
        remaining = t_limit - t0
        h = min(self.h, self.h_max, remaining)
        if remaining - h < 1e-12 * max(1.0, abs(t_limit)):
            h = remaining
        located = False
        g0 = model.guards(x0, u, q0)
        lo_h, lo_g = 0.0, g0  # bracket of the first guard crossing: [lo_h, hi_h]
        hi_h, hi_g = 0.0, g0
        last_side = 0
        exhausted = False
        for _ in range(200):
            if h <= 1e-14 * max(1.0, abs(t0)):
                raise SolverError(f"{model.name}: step size underflow at t={t0:.9f} s")
            x1, k1, k2, f2, err = self._attempt(x0, u, q0, f0, J, h, n)
            if not err <= 1.0:  # also catches NaN
                self.n_rejected += 1
                h *= 0.25 if not math.isfinite(err) else max(0.2, 0.8 * err ** (-1.0 / 3.0))
                lo_h, lo_g, hi_h, last_side = 0.0, g0, 0.0, 0  # restart the bracket
                continue
            q1 = model.mode(x1, u)
            if q1 == q0:
                if not hi_h:
                    break
                lo_h, lo_g, side = h, model.guards(x1, u, q0), -1  # short of the crossing
            else:
                g1 = model.guards(x1, u, q0)
                crossed = (np.sign(g0) != np.sign(g1)) & (g0 != 0.0)
                if (
                    exhausted
                    or not crossed.any()
                    or np.all(np.abs(g1[crossed]) <= model.guard_tol[crossed])
                ):
                    self.n_events += 1
                    x1 = model.reset(x1, u, q0)
                    break
                hi_h, hi_g, side = h, g1, 1  # past the crossing, by more than its tolerance
            located = True
            self.n_rejected += 1
            if side == last_side or hi_h - lo_h < 1e-9 * hi_h:
                h = 0.5 * (lo_h + hi_h)
            else:
                h = self._secant(lo_h, lo_g, hi_h, hi_g, g0, model.guard_tol)
            last_side = side
            if hi_h - lo_h <= 1e-13 * max(1.0, abs(t0)):
                h, exhausted = hi_h, True  # bracket exhausted: accept the crossing as found
        else:
            raise SolverError(f"{model.name}: no acceptable step at t={t0:.9f} s")
        self._fsal = None if x1 is not self._last_x1 else (x1, q0, model, u.copy(), f2)
        step = Step(t0, h, x0, k1, k2, x1)
        self.t = t_limit if t_limit - (t0 + h) < 1e-12 * max(1.0, abs(t_limit)) else t0 + h
        self.x = x1
        self.n_steps += 1
        grow = 4.0 if err == 0.0 else min(4.0, max(0.2, 0.8 * err ** (-1.0 / 3.0)))
        if located:
            # After an event the dynamics change: restart cautiously.
            grow = min(grow, 1.0)
            self.h = max(h * grow, 1e-7)
        elif h == remaining and self.h > h:
            pass  # the limit, not the error, cut this step: keep the larger size
        else:
            self.h = h * grow
        return step

    # ----------------------------------------------------------------- internals
    def _attempt(self, x0, u, q0, f0, J, h, n):
        model = self.model
        eye = self._eye if self._eye.shape[0] == n else np.eye(n)
        Winv = np.linalg.inv(eye - (h * _D) * J)
        k1 = Winv @ f0
        f1 = model.rhs(x0 + 0.5 * h * k1, u, q0)
        k2 = Winv @ (f1 - k1) + k1
        x1 = x0 + h * k2
        if not np.all(np.isfinite(x1)):
            return x1, k1, k2, None, math.inf
        f2 = model.rhs(x1, u, q0)
        k3 = Winv @ (f2 - _E32 * (k2 - f1) - 2.0 * (k1 - f0))
        scale = model.atol + self.rtol * np.maximum(np.abs(x0), np.abs(x1))
        err = float(np.max(np.abs(h / 6.0 * (k1 - 2.0 * k2 + k3)) / scale))
        self._last_x1 = x1
        return x1, k1, k2, f2, err

    @staticmethod
    def _secant(lo_h, lo_g, hi_h, hi_g, g0, tol) -> float:
        """Step size aiming half a tolerance past the earliest guard crossing in the bracket."""
        crossed = (np.sign(g0) != np.sign(hi_g)) & (g0 != 0.0)
        a, b = lo_g[crossed], hi_g[crossed]
        target = -np.sign(g0[crossed]) * 0.5 * tol[crossed]
        with np.errstate(divide="ignore", invalid="ignore"):
            theta = np.where(a != b, (a - target) / (a - b), 0.5)
        theta = float(np.clip(np.min(theta), 0.02, 0.98))
        return lo_h + theta * (hi_h - lo_h)
