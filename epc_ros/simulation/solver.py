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

The method, the event finder and the stepping loop are compiled with numba
(:mod:`epc_ros.simulation.rosenbrock`), once per model family, and call the model's compiled
kernels (its :class:`~epc_ros.models.base.Kernels`) directly: one :meth:`Stepper.advance_to`
is one call into compiled code per span of held inputs, whatever the number of steps.
:class:`Stepper` advances one model with the inputs held; it keeps its step size across
calls, so a plant timer calling ``advance_to(now, u)`` every tick loses no simulated time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models.base import Model, as_vector
from ..models.deadtime import CommandDelay
from ..models.input_stage import input_stage
from . import rosenbrock as rb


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
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.empty((t.size, self.x0.size))
        for m, tm in enumerate(t):
            rb.dense(float(tm), self.t0, self.h, self.x0, self.k1, self.k2, out[m])
        return out


@dataclass
class SolverState:
    """Everything the compiled stepper keeps between calls (see rosenbrock's docstring).

    x: state; sf: [t, h, rtol, h_max]; si: [n_steps, n_rejected, n_events, fsal valid];
    f_last, u_last, q_last: first-same-as-last record; the rest are work arrays.
    """

    x: np.ndarray
    sf: np.ndarray
    si: np.ndarray
    f_last: np.ndarray
    u_last: np.ndarray
    q_last: np.ndarray
    ws: np.ndarray
    J: np.ndarray
    LU: np.ndarray
    piv: np.ndarray
    gs: np.ndarray
    q0: np.ndarray
    q1: np.ndarray

    @classmethod
    def new(cls, x: np.ndarray, n_mode: int, n_guards: int, t0: float, h: float, rtol: float,
            h_max: float) -> SolverState:
        n = x.size
        n_q = n_mode
        sf = np.zeros(rb.N_SF)
        sf[rb.S_T], sf[rb.S_H], sf[rb.S_RTOL], sf[rb.S_HMAX] = t0, h, rtol, h_max
        return cls(
            x=x, sf=sf, si=np.zeros(rb.N_SI, np.int64), f_last=np.zeros(n), u_last=np.zeros(4),
            q_last=np.zeros(n_q, np.int64), ws=np.zeros((rb.N_WS, n)), J=np.zeros((n, n)),
            LU=np.zeros((n, n)), piv=np.zeros(n, np.int64), gs=np.zeros((rb.N_GS, n_guards)),
            q0=np.zeros(n_q, np.int64), q1=np.zeros(n_q, np.int64),
        )


_NO_GRID = np.zeros(0)
_NO_OUT = np.zeros((0, 0))
_NO_BUDGET = np.iinfo(np.int64).max


class Stepper:
    """Advances ``model`` in time with piecewise-constant inputs.

    rtol: relative tolerance; the model's ``atol`` gives the absolute ones per state.
    h_max: largest step [s]. Statistics: ``n_steps``, ``n_rejected``, ``n_events``.
    ``model`` may be replaced between calls by one with the same states (the plant swaps
    in a model with new disturbances). A model with valve dead-times or coils gets an input
    stage in front of it (:mod:`epc_ros.models.input_stage`): each call records its ``u`` as
    commanded from ``t`` on, and the steps split where a valve's flow changes.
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
        x = np.array(model.initial_state() if x0 is None else x0, dtype=float).ravel()
        if x.size != len(model.state_names):
            raise ValueError(f"x0 has {x.size} values, {model.name} has {len(model.state_names)} states")
        self._s = SolverState.new(x, model.kernels.n_mode, len(model.guard_tol), float(t0), h_init, rtol,
                                  h_max)
        self._stage: CommandDelay | None = None
        self._u_cmd = np.zeros(4)  # the duty commands of the last call
        self.model = model

    # ----------------------------------------------------------------- state
    @property
    def model(self) -> Model:
        return self._model

    @model.setter
    def model(self, model: Model) -> None:
        if len(model.state_names) != self._s.x.size:
            raise ValueError(f"{model.name} has {len(model.state_names)} states, the stepper {self._s.x.size}")
        self._model = model
        self._solver = rb.solver_for(model.kernels)
        self._P = np.ascontiguousarray(model.P, dtype=float)
        self._atol = np.ascontiguousarray(model.atol, dtype=float)
        self._gtol = np.ascontiguousarray(model.guard_tol, dtype=float)
        s = self._s
        if self._gtol.size != s.gs.shape[1]:
            s.gs = np.zeros((rb.N_GS, self._gtol.size))
        if model.kernels.n_mode != s.q0.size:
            s.q0, s.q1, s.q_last = (np.zeros(model.kernels.n_mode, np.int64) for _ in range(3))
        s.si[rb.C_FSAL] = 0  # f(x) of the old model does not carry over
        self._stage = input_stage(model, self._stage, self._u_cmd)

    @property
    def x(self) -> np.ndarray:
        """The state at ``t`` (a copy)."""
        return self._s.x.copy()

    @x.setter
    def x(self, value: np.ndarray) -> None:
        self._s.x[:] = np.asarray(value, dtype=float)  # (numpy refuses a wrong length)
        self._s.si[rb.C_FSAL] = 0

    @property
    def t(self) -> float:
        return float(self._s.sf[rb.S_T])

    @property
    def h(self) -> float:
        """Step size the next step starts with [s]."""
        return float(self._s.sf[rb.S_H])

    @property
    def rtol(self) -> float:
        return float(self._s.sf[rb.S_RTOL])

    @property
    def h_max(self) -> float:
        return float(self._s.sf[rb.S_HMAX])

    @property
    def n_steps(self) -> int:
        return int(self._s.si[rb.C_STEPS])

    @property
    def n_rejected(self) -> int:
        return int(self._s.si[rb.C_REJECTED])

    @property
    def n_events(self) -> int:
        return int(self._s.si[rb.C_EVENTS])

    # ----------------------------------------------------------------- public
    def advance_to(self, t_end: float, u, *, max_steps: int | None = None) -> np.ndarray:
        """Integrate to ``t_end`` with inputs ``u`` held, in at most ``max_steps`` solver
        steps (None: no bound); returns the state there.

        On :class:`SolverError` (also a spent step budget) ``x`` and ``t`` are those of the
        last accepted step, short of ``t_end``: finite, and a valid start for another call.
        """
        self.run(t_end, u, max_steps=max_steps)
        return self.x

    def hold_to(self, t: float) -> None:
        """Move the time to ``t`` [s] keeping the state (a span the solver could not
        integrate, held by a real-time plant)."""
        self._s.sf[rb.S_T] = float(t)
        self._s.si[rb.C_FSAL] = 0

    def advance(self, dt: float, u) -> np.ndarray:
        """Integrate by ``dt`` [s] with inputs ``u`` held."""
        return self.advance_to(self.t + dt, u)

    def run(self, t_end: float, u, grid: np.ndarray = _NO_GRID, k: int = 0, out: np.ndarray = _NO_OUT,
            *, max_steps: int | None = None) -> int:
        """Integrate to ``t_end`` with ``u`` held (at most ``max_steps`` steps), writing the
        dense output at the grid points ``grid[k:]`` it passes into ``out[k:]``; returns
        the next grid index."""
        s = self._s
        u = as_vector(u, 4, "u")  # the four duty cycles
        if grid.size and (out.shape != (grid.size, s.x.size) or not 0 <= k <= grid.size):
            raise ValueError(f"out must have shape ({grid.size}, {s.x.size}) and 0 <= k <= {grid.size}")
        budget = _NO_BUDGET if max_steps is None else int(max_steps)
        self._u_cmd = u
        stage = self._stage
        t_end = float(t_end)
        if stage is None:
            return self._run(t_end, u, grid, k, out, budget, max_steps)
        stage.command(self.t, u)
        n0 = self.n_steps
        while True:
            t_stop = stage.span(self.t, t_end)
            left = budget if max_steps is None else max(budget - (self.n_steps - n0), 0)
            k = self._run(t_stop, stage.effective, grid, k, out, left, max_steps)
            if t_stop == t_end:
                return k

    def _run(self, t_end: float, u: np.ndarray, grid: np.ndarray, k: int, out: np.ndarray,
             budget: int, max_steps: int | None) -> int:
        """One compiled ``run`` with ``u`` held, at most ``budget`` steps (``max_steps``: for the message)."""
        s = self._s
        status, k = self._solver.run(self._P, self._atol, self._gtol, s.x, s.sf, s.si, s.f_last, s.u_last,
                                     s.q_last, u, t_end, s.ws, s.J, s.LU, s.piv, s.gs, s.q0, s.q1, grid, k,
                                     out, budget)
        if status != rb.OK:
            self._fail(status, max_steps)
        return k

    def step(self, t_limit: float, u) -> Step:
        """Take one accepted step, not beyond ``t_limit`` (nor a delayed command's taking
        effect); returns it (for dense output)."""
        s = self._s
        u = as_vector(u, 4, "u")  # the four duty cycles
        t0 = self.t
        t_limit = float(t_limit)
        self._u_cmd = u
        if self._stage is not None:
            self._stage.command(t0, u)
            t_limit = self._stage.span(t0, t_limit)
            u = self._stage.effective.copy()
        status, h = self._solver.step(self._P, self._atol, self._gtol, s.x, s.sf, s.si, s.f_last, s.u_last,
                                      s.q_last, u, t_limit, s.ws, s.J, s.LU, s.piv, s.gs, s.q0, s.q1)
        if status != rb.OK:
            self._fail(status, None)
        return Step(t0, h, s.ws[rb.W_X0].copy(), s.ws[rb.W_K1].copy(), s.ws[rb.W_K2].copy(), self.x)

    def _fail(self, status: int, max_steps: int | None) -> None:
        what = {rb.UNDERFLOW: "step size underflow", rb.NO_STEP: "no acceptable step",
                rb.BUDGET: f"step budget of {max_steps} solver steps spent"}[status]
        raise SolverError(f"{self._model.name}: {what} at t={self.t:.9f} s")
