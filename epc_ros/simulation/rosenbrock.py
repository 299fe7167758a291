"""The compiled core of the hybrid stepper: Rosenbrock-W 2(3) with frozen modes and events.

Split the way scipy's ``OdeSolver`` splits, as plain scalar Python compiled with numba
(``njit``, ``cache=True``; every function's ``.py_func`` is its readable reference):

- :func:`attempt`: one Rosenbrock attempt of size h from the step start, returning a named
  :data:`Attempt` (end state, stages, f at the end, scaled error norm);
- :func:`dense`: the attempt's interpolant (ode23s dense output);
- :func:`find_event`: the event finder: the first guard crossing is bracketed in the step
  size and rooted by secant (aimed half a guard tolerance past the surface), falling back
  to bisection;
- the model's reset (e.g. ``m0_reset``), applied once a crossing is located;
- :func:`step` and :func:`run`: one accepted step, and steps up to a time with dense output
  on a grid.

The solver state is a small set of arrays (:class:`epc_ros.simulation.solver.SolverState`):
``x``; ``sf = [t, h, rtol, h_max]``; ``si = [n_steps, n_rejected, n_events, fsal]``; and
the first-same-as-last record (``f_last``, ``u_last``, ``q_last``: f at the step end, valid
while the mode and inputs stay those it was computed with). Work arrays live in ``ws``
(rows ``W_*``), the Jacobian and its LU factors in ``J``/``LU``, guard values in ``gs``.

Model dispatch: the solver is compiled once per model family. :func:`attempt`, :func:`step`
and :func:`run` are templates calling the model's kernels by the names ``model_mode``,
``model_rhs``, ``model_jac``, ``model_guards`` and ``model_reset``; :func:`solver_for`
binds them to one :class:`~epc_ros.models.base.Kernels` and compiles the copies (cached on
disk as ``run__M0``, ``run__M1``, ...), keeping one :data:`Solver` per family name. The
calls are static, as direct calls are: no dispatch at run time, and a process compiles or
loads only the families it steps.
"""

from __future__ import annotations

import math
import types
from collections import namedtuple

from ..models._jit import copy_into, kernel
from ..models.base import Kernels

D = 1.0 / (2.0 + math.sqrt(2.0))
E32 = 6.0 + math.sqrt(2.0)

# Scalar state sf, counters si.
S_T, S_H, S_RTOL, S_HMAX = range(4)
N_SF = 4
C_STEPS, C_REJECTED, C_EVENTS, C_FSAL = range(4)
N_SI = 4
# Rows of the work array ws (shape (N_WS, n)).
W_X0, W_X1, W_K1, W_K2, W_K3, W_F0, W_F1, W_F2, W_TMP, W_RES = range(10)
N_WS = 10
# Rows of the guard array gs (shape (N_GS, n_guards)).
G_G0, G_G1, G_LO, G_HI = range(4)
N_GS = 4
# run()/step() status (BUDGET: run() took max_steps steps and stopped short of t_end).
OK, UNDERFLOW, NO_STEP, BUDGET = 0, 1, 2, 3

Attempt = namedtuple("Attempt", ["x1", "k1", "k2", "f2", "err"])
"""One Rosenbrock attempt: end state, stages k1 and k2 (dense output), f(x1), error norm
(inf if x1 is not finite, NaN if the error is)."""


# ---------------------------------------------------------------------- the model's kernels
def _unbound(*args: object) -> None:
    raise RuntimeError("attempt, step and run are templates: call those of solver_for(kernels)")


# Bound per family by solver_for (the templates below call them by these names).
model_mode = model_rhs = model_jac = model_guards = model_reset = _unbound


# ---------------------------------------------------------------------- linear algebra
@kernel
def lu_factor(A, LU, piv) -> bool:
    """LU factors of A with partial pivoting into LU, piv; False if A is singular."""
    n = A.shape[0]
    if LU is not A:
        copy_into(LU, A)
    for k in range(n):
        p = k
        big = abs(LU[k, k])
        for i in range(k + 1, n):
            a = abs(LU[i, k])
            if a > big:
                big, p = a, i
        piv[k] = p
        if big == 0.0:
            return False
        if p != k:
            for j in range(n):
                LU[k, j], LU[p, j] = LU[p, j], LU[k, j]
        inv = 1.0 / LU[k, k]
        for i in range(k + 1, n):
            LU[i, k] *= inv
            f = LU[i, k]
            if f != 0.0:
                for j in range(k + 1, n):
                    LU[i, j] -= f * LU[k, j]
    return True


@kernel
def lu_solve(LU, piv, b, out) -> None:
    """Solve A out = b with the factors of :func:`lu_factor` (b and out may be one array)."""
    n = LU.shape[0]
    if out is not b:
        copy_into(out, b)
    for k in range(n):
        p = piv[k]
        if p != k:
            out[k], out[p] = out[p], out[k]
    for i in range(n):
        s = out[i]
        for j in range(i):
            s -= LU[i, j] * out[j]
        out[i] = s
    for i in range(n - 1, -1, -1):
        s = out[i]
        for j in range(i + 1, n):
            s -= LU[i, j] * out[j]
        out[i] = s / LU[i, i]


# ---------------------------------------------------------------------- the method
def attempt(P, q0, u, h, rtol, atol, J, LU, piv, ws):
    """One Rosenbrock-W 2(3) attempt of size h from ws[W_X0] with f0 = ws[W_F0] and the
    Jacobian J frozen (ode23s, Shampine & Reichelt 1997): W = I - h d J, then
    ``W k1 = f0``, ``W (k2 - k1) = f(x0 + h/2 k1) - k1``, ``x1 = x0 + h k2``,
    ``W k3 = f(x1) - e32 (k2 - f1) - 2 (k1 - f0)``, error ``h/6 (k1 - 2 k2 + k3)``."""
    n = J.shape[0]
    x0, x1, k1, k2, k3 = ws[W_X0], ws[W_X1], ws[W_K1], ws[W_K2], ws[W_K3]
    f0, f1, f2, tmp = ws[W_F0], ws[W_F1], ws[W_F2], ws[W_TMP]
    hd = h * D
    for i in range(n):
        for j in range(n):
            LU[i, j] = (1.0 if i == j else 0.0) - hd * J[i, j]
    if not lu_factor(LU, LU, piv):
        return Attempt(x1, k1, k2, f2, math.inf)
    lu_solve(LU, piv, f0, k1)
    for i in range(n):
        tmp[i] = x0[i] + 0.5 * h * k1[i]
    model_rhs(tmp, u, q0, P, f1)
    for i in range(n):
        tmp[i] = f1[i] - k1[i]
    lu_solve(LU, piv, tmp, k2)
    finite = True
    for i in range(n):
        k2[i] += k1[i]
        x1[i] = x0[i] + h * k2[i]
        if not math.isfinite(x1[i]):
            finite = False
    if not finite:
        return Attempt(x1, k1, k2, f2, math.inf)
    model_rhs(x1, u, q0, P, f2)
    for i in range(n):
        tmp[i] = f2[i] - E32 * (k2[i] - f1[i]) - 2.0 * (k1[i] - f0[i])
    lu_solve(LU, piv, tmp, k3)
    err = 0.0
    nan = False
    for i in range(n):
        scale = atol[i] + rtol * max(abs(x0[i]), abs(x1[i]))
        e = abs(h / 6.0 * (k1[i] - 2.0 * k2[i] + k3[i])) / scale
        if e != e:
            nan = True
        elif e > err:
            err = e
    return Attempt(x1, k1, k2, f2, math.nan if nan else err)


@kernel
def dense(t, t0, h, x0, k1, k2, out) -> None:
    """State at t in [t0, t0 + h] from the step's interpolant (ode23s dense output)."""
    s = (t - t0) / h
    c1 = s * (1.0 - s) / (1.0 - 2.0 * D)
    c2 = s * (s - 2.0 * D) / (1.0 - 2.0 * D)
    for i in range(x0.size):
        out[i] = x0[i] + h * (c1 * k1[i] + c2 * k2[i])


@kernel
def _sign(a: float) -> float:
    if a > 0.0:
        return 1.0
    if a < 0.0:
        return -1.0
    return a  # 0.0 or NaN


@kernel
def crossed(g0, g1, j) -> bool:
    """Whether guard j changed sign from g0 to g1 (and did not start on its surface)."""
    return _sign(g0[j]) != _sign(g1[j]) and g0[j] != 0.0


@kernel
def within_tolerance(g0, g1, tol) -> bool:
    """True if no guard crossed, or every crossed one ended within its tolerance."""
    for j in range(g0.size):
        if crossed(g0, g1, j) and not abs(g1[j]) <= tol[j]:
            return False
    return True


@kernel
def find_event(lo_h, lo_g, hi_h, hi_g, g0, tol, side, last_side) -> float:
    """Next trial step size inside the bracket [lo_h, hi_h] of the first guard crossing.

    Secant on the crossed guards, aiming half a tolerance past the surface (theta clipped
    to [0.02, 0.98] of the bracket); bisection when the same side was hit twice running or
    the bracket is already tight."""
    if side == last_side or hi_h - lo_h < 1e-9 * hi_h:
        return 0.5 * (lo_h + hi_h)
    theta = math.inf
    for j in range(g0.size):
        if not crossed(g0, hi_g, j):
            continue
        a, b = lo_g[j], hi_g[j]
        target = -_sign(g0[j]) * 0.5 * tol[j]
        th = (a - target) / (a - b) if a != b else 0.5
        if th != th or theta != theta:
            theta = math.nan
        elif th < theta:
            theta = th
    if theta == math.inf:
        theta = math.nan  # no crossed guard: numpy's min of an empty set would fail too
    if theta == theta:
        theta = min(max(theta, 0.02), 0.98)
    return lo_h + theta * (hi_h - lo_h)


@kernel
def _equal(a, b) -> bool:
    """Elementwise equality of two arrays of one size (modes, inputs)."""
    for j in range(a.size):
        if a[j] != b[j]:
            return False
    return True


def step(P, atol, gtol, x, sf, si, f_last, u_last, q_last, u, t_limit, ws, J, LU, piv, gs, q0, q1):
    """Take one accepted step from (sf[S_T], x), not beyond t_limit; returns (status, h).

    After it: ws[W_X0] holds the step start, ws[W_K1], ws[W_K2] the accepted stages (for
    :func:`dense`), x the new state (after any reset), sf[S_T] the new time."""
    t0 = sf[S_T]
    x0, f0 = ws[W_X0], ws[W_F0]
    copy_into(x0, x)
    model_mode(x0, u, P, q0)
    if si[C_FSAL] != 0 and _equal(q0, q_last) and _equal(u, u_last):
        copy_into(f0, f_last)  # f(x1) of the last step, same mode and inputs: first same as last
    else:
        model_rhs(x0, u, q0, P, f0)
    model_jac(x0, u, q0, P, J)
    remaining = t_limit - t0
    h = min(sf[S_H], sf[S_HMAX], remaining)
    if remaining - h < 1e-12 * max(1.0, abs(t_limit)):
        h = remaining
    located = False
    g0, g1, lo_g, hi_g = gs[G_G0], gs[G_G1], gs[G_LO], gs[G_HI]
    model_guards(x0, u, q0, P, g0)
    lo_h, hi_h = 0.0, 0.0  # bracket of the first guard crossing: [lo_h, hi_h]
    copy_into(lo_g, g0)
    copy_into(hi_g, g0)
    last_side = 0
    exhausted = False
    reset = False
    err = 0.0
    rtol = sf[S_RTOL]
    ok = False
    for _ in range(200):
        if h <= 1e-14 * max(1.0, abs(t0)):
            return UNDERFLOW, h
        res = attempt(P, q0, u, h, rtol, atol, J, LU, piv, ws)
        err = res.err
        if not err <= 1.0:  # also catches NaN
            si[C_REJECTED] += 1
            h *= 0.25 if not math.isfinite(err) else max(0.2, 0.8 * err ** (-1.0 / 3.0))
            lo_h, hi_h, last_side = 0.0, 0.0, 0  # restart the bracket
            copy_into(lo_g, g0)
            continue
        model_mode(res.x1, u, P, q1)
        if _equal(q1, q0):
            if not hi_h:
                ok = True
                break
            lo_h, side = h, -1  # short of the crossing
            model_guards(res.x1, u, q0, P, lo_g)
        else:
            model_guards(res.x1, u, q0, P, g1)
            if exhausted or within_tolerance(g0, g1, gtol):
                si[C_EVENTS] += 1
                reset = True
                ok = True
                break
            hi_h, side = h, 1  # past the crossing, by more than its tolerance
            copy_into(hi_g, g1)
        located = True
        si[C_REJECTED] += 1
        h = find_event(lo_h, lo_g, hi_h, hi_g, g0, gtol, side, last_side)
        last_side = side
        if hi_h - lo_h <= 1e-13 * max(1.0, abs(t0)):
            h, exhausted = hi_h, True  # bracket exhausted: accept the crossing as found
    if not ok:
        return NO_STEP, h
    x1 = ws[W_X1]
    if reset:
        model_reset(x1, u, q0, P, x)
        si[C_FSAL] = 0
    else:
        copy_into(x, x1)
        copy_into(f_last, ws[W_F2])
        copy_into(u_last, u)
        copy_into(q_last, q0)
        si[C_FSAL] = 1
    sf[S_T] = t_limit if t_limit - (t0 + h) < 1e-12 * max(1.0, abs(t_limit)) else t0 + h
    si[C_STEPS] += 1
    grow = 4.0 if err == 0.0 else min(4.0, max(0.2, 0.8 * err ** (-1.0 / 3.0)))
    if located:
        # After an event the dynamics change: restart cautiously.
        grow = min(grow, 1.0)
        sf[S_H] = max(h * grow, 1e-7)
    elif h == remaining and sf[S_H] > h:
        pass  # the limit, not the error, cut this step: keep the larger size
    else:
        sf[S_H] = h * grow
    return OK, h


def run(P, atol, gtol, x, sf, si, f_last, u_last, q_last, u, t_end, ws, J, LU, piv, gs, q0, q1,
        grid, k, out, max_steps):
    """Step until sf[S_T] >= t_end with inputs u held, at most max_steps steps (then
    status BUDGET, x and sf[S_T] at the last accepted step); returns (status, k).

    Dense output: grid points grid[k], grid[k+1], ... passed by a step are written to
    out[k], ... (interpolated; a point on the step end gets the end state after any reset);
    k is the index of the next grid point still to come."""
    n_out = grid.size
    n_taken = 0
    while sf[S_T] < t_end:
        if n_taken >= max_steps:
            return BUDGET, k
        n_taken += 1
        t0 = sf[S_T]
        status, h = step(P, atol, gtol, x, sf, si, f_last, u_last, q_last, u, t_end, ws, J, LU,
                         piv, gs, q0, q1)
        if status != OK:
            return status, k
        t1 = sf[S_T]
        k_end = k
        while k_end < n_out and grid[k_end] <= t1 + 1e-12:
            k_end += 1
        if k_end > k:
            for m in range(k, k_end):
                dense(min(grid[m], t1), t0, h, ws[W_X0], ws[W_K1], ws[W_K2], out[m])
            if grid[k_end - 1] >= t1 - 1e-12:
                copy_into(out[k_end - 1], x)  # exact end point (after any reset)
            k = k_end
    return OK, k


# ---------------------------------------------------------------------- the registry
Solver = namedtuple("Solver", ["kernels", "attempt", "step", "run"])
"""The compiled :func:`attempt`, :func:`step` and :func:`run` of one kernel family."""

_TEMPLATES = (attempt, step, run)
_SOLVERS: dict[str, Solver] = {}


def solver_for(kernels: Kernels) -> Solver:
    """The solver compiled for ``kernels`` (built on the family's first use, then looked up
    by ``kernels.name``); ValueError if that name is taken by other kernels."""
    solver = _SOLVERS.get(kernels.name)
    if solver is not None:
        if solver.kernels != kernels:
            raise ValueError(f"kernel family {kernels.name!r}: registered with other kernels")
        return solver
    ns = dict(globals(), model_mode=kernels.mode, model_rhs=kernels.rhs, model_jac=kernels.jac,
              model_guards=kernels.guards, model_reset=kernels.reset)
    for fn in _TEMPLATES:
        copy = types.FunctionType(fn.__code__, ns, fn.__name__, fn.__defaults__)
        copy.__qualname__ = f"{fn.__qualname__}__{kernels.name}"  # names its numba cache files
        copy.__doc__ = fn.__doc__
        ns[fn.__name__] = kernel(copy)
    solver = Solver(kernels, ns["attempt"], ns["step"], ns["run"])
    _SOLVERS[kernels.name] = solver
    return solver
