"""Exact zero-order-hold discretisation of small LTI systems for irregular sample times.

Every LTI part of the controller (reference smoothing, piston observer, pressure observer) has
a system matrix ``A`` with ONE repeated eigenvalue ``-w`` (all its poles are placed there).
Then ``N = A + w I`` is nilpotent, ``N^n = 0``, and exactly

- ``e^{A t} = e^{-w t} sum_{k<n} N^k t^k / k!``,
- ``int_0^t e^{A s} ds B = sum_{k<n} N^k B phi_k(t)``, ``phi_k(t) = int_0^t s^k / k! e^{-w s} ds``.

With ``x = w t``, ``phi_k(t) = t^(k+1) g_(k+1)(x)`` and
``g_m(x) = e^{-x} sum_{j>=0} x^j / (m+j)! = P(m, x) / x^m`` (P: the regularised lower
incomplete gamma function). ``g_n`` comes from that positive series for small x (no
cancellation, unlike ``1 - e^{-x} sum_{j<m} x^j/j!``), from the complement for large x; the
lower orders follow from ``g_m = e^{-x}/m! + x g_(m+1)``, again a sum of positive terms.

A step is then a handful of scalars and a Horner scheme in ``t N`` on floats:
``q+ = sum_k (t N)^k (a_k q + b_k B w)``, ``a_k = e^{-x}/k!``, ``b_k = t g_(k+1)(x)``,
generated once per system as straight-line code over the nonzeros of N and B (Python below
four states, numba-compiled from four on: 0.5-1 us per step). No matrix exponential, no
linear solve; the series ``g_n`` is compiled, and kept while dt repeats (on a grid).
"""

from __future__ import annotations

import hashlib
import math
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ._kernels import g_top

NILPOTENCY_TOL = 1e-10
"""``|N^n| <= NILPOTENCY_TOL |N|^n`` elementwise (rounding of N^n is ~n eps |N|^n)."""

COMPILE_MIN_STATES = 4
"""Systems with this many states or more step in compiled code (the piston observer with its force
ramp); smaller ones in Python, where numba's call costs what its code saves."""


class NotNilpotentError(ValueError):
    """``A + w I`` is not nilpotent: A has more than one distinct eigenvalue."""


def _sparse_rows(M: np.ndarray) -> tuple[tuple[tuple[int, float], ...], ...]:
    return tuple(tuple((j, float(M[i, j])) for j in range(M.shape[1]) if M[i, j] != 0.0) for i in range(M.shape[0]))


class ZohLti:
    """``dq/dt = A q + B w`` with ``w`` held over a step; ``step(q, w, dt)`` is exact for any dt >= 0.

    ``A`` must have a single (repeated) eigenvalue ``-omega``; ``omega`` defaults to
    ``-trace(A) / n``. The constructor verifies that ``A + omega I`` is nilpotent and raises
    :class:`NotNilpotentError` if not (then this closed form does not apply).
    """

    def __init__(self, A: np.ndarray, B: np.ndarray, omega: float | None = None) -> None:
        self.A = np.array(A, dtype=float)
        n = self.A.shape[0]
        if self.A.shape != (n, n) or n == 0:
            raise ValueError(f"A must be square, got shape {self.A.shape}")
        self.B = np.array(B, dtype=float).reshape(n, -1)
        w = -float(np.trace(self.A)) / n if omega is None else float(omega)
        if not (math.isfinite(w) and w >= 0.0):
            raise ValueError(f"the eigenvalue -omega must be finite and <= 0, got omega={w!r}")
        N = self.A + w * np.eye(n)
        Nn = np.linalg.matrix_power(N, n)
        bound = np.linalg.matrix_power(np.abs(N), n)
        if not np.all(np.abs(Nn) <= NILPOTENCY_TOL * bound):
            worst = float(np.max(np.abs(Nn) / np.where(bound > 0.0, bound, 1.0)))
            raise NotNilpotentError(
                f"A + {w:g} I is not nilpotent (|N^{n}| / |N|^{n} up to {worst:.1e}): "
                "A must have the single eigenvalue -omega; use a general discretisation (expm)"
            )
        self.n, self.m, self.omega = n, self.B.shape[1], w
        self.N = N
        self._N = _sparse_rows(N)
        self._B = _sparse_rows(self.B)
        self._inv_fact = tuple(1.0 / math.factorial(k) for k in range(n + 1))
        self._step = _compile_step(self._N, self._B, self.m, self._inv_fact)
        self._last_t, self._scalars = math.nan, (0.0, 0.0, 1.0, 0.0)  # dt [s] of the last step, its (t, x, e^-x, g_n)

    # ----------------------------------------------------------------- scalars
    def _g_top(self, x: float) -> float:
        """``g_n(x) = e^{-x} sum_j x^j / (n+j)!`` [1]."""
        return g_top(x, self.n, self._inv_fact[self.n])

    def coefficients(self, dt: float) -> tuple[list[float], list[float]]:
        """``(a, b)``, k < n: ``a_k = e^{-w dt}/k!``, ``b_k = dt g_(k+1)(w dt)`` (``phi_k = dt^k b_k``)."""
        t = float(dt)
        x = self.omega * t
        ex = math.exp(-x)
        n, inv = self.n, self._inv_fact
        a = [ex * inv[k] for k in range(n)]
        g = self._g_top(x)
        b = [0.0] * n
        b[n - 1] = t * g
        for k in range(n - 2, -1, -1):
            g = ex * inv[k + 1] + x * g
            b[k] = t * g
        return a, b

    # ------------------------------------------------------------------ public
    def matrices(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(Ad, Bd) for a step of ``dt`` [s] (not the hot path: for tests and inspection)."""
        a, b = self.coefficients(dt)
        Ad = np.zeros((self.n, self.n))
        Bd = np.zeros_like(self.B)
        P = np.eye(self.n)  # (dt N)^k
        for k in range(self.n):
            Ad += a[k] * P
            Bd += b[k] * (P @ self.B)
            P = dt * (self.N @ P)
        return Ad, Bd

    def step(self, q: Sequence[float], w: Sequence[float], dt: float) -> list[float]:
        """State after ``dt`` [s] with input ``w`` held (sequences of floats in, a list out).

        The scalars of the last dt are kept: on a grid (stamped samples, lockstep) every step
        after the first reuses them (the series costs about 5 us, the whole step 1-3 us)."""
        if dt != self._last_t:
            t = float(dt)
            x = self.omega * t
            self._last_t, self._scalars = t, (t, x, math.exp(-x), g_top(x, self.n, self._inv_fact[self.n]))
        t, x, ex, g = self._scalars
        return self._step(q, w, t, x, ex, g)


def _num(c: float) -> str:
    return repr(float(c))


def _scaled(var: str, c: float) -> str:
    return var if c == 1.0 else f"{var} * {_num(c)}"


def _step_source(N_rows, B_rows, m: int, inv_fact: tuple[float, ...], literal: bool) -> tuple[str, tuple[float, ...]]:
    """Straight-line source of one step of :class:`ZohLti` (its sparse N and B unrolled) and the
    entries of N and B it reads from its argument ``c`` (``literal``: none, written into the source).

    ``q+ = sum_k (t N)^k (a_k q + b_k v)``, ``v = B w`` in Horner form, with ``a_k = ex / k!``
    and ``b_k = t g_(k+1)`` from ``g_m = ex / m! + x g_(m+1)``, ``g`` = g_n on entry. Entries
    equal to 1 are left out (``1.0 *``), zeros skipped; the same operations in the same order
    either way, so both forms give the same floats.
    """
    n = len(N_rows)
    consts: list[float] = []
    names: list[str] = []

    def entry(var: str, c: float, name: str) -> str:
        if c == 1.0:
            return var
        if literal:
            return f"{var} * {_num(c)}"
        if name not in names:
            names.append(name)
            consts.append(float(c))
        return f"{var} * {name}"

    def dot(row, var: str, mat: str, i: int) -> str:
        return " + ".join(entry(f"{var}{j}", c, f"{mat}{i}_{j}") for j, c in row)

    src = ["def step(q, w, t, x, ex, g, c):" if not literal else "def step(q, w, t, x, ex, g):"]
    src.append(f"    {''.join(f'q{i}, ' for i in range(n))}= q")
    if m:
        src.append(f"    {''.join(f'w{j}, ' for j in range(m))}= w")
    body = []
    has_v = []
    for i, row in enumerate(B_rows):
        if row:
            body.append(f"    v{i} = {dot(row, 'w', 'B', i)}")
        has_v.append(bool(row))

    def combo(k: int, i: int) -> str:
        a = f"a{k} * q{i}"
        return f"{a} + b{k} * v{i}" if has_v[i] else a

    body.append(f"    b{n - 1} = t * g")
    for k in range(n - 1, -1, -1):
        body.append(f"    a{k} = {_scaled('ex', inv_fact[k])}")
        if k < n - 1:
            body.append(f"    g = {_scaled('ex', inv_fact[k + 1])} + x * g")
            body.append(f"    b{k} = t * g")
    for i in range(n):
        body.append(f"    z{i} = {combo(n - 1, i)}")
    for k in range(n - 2, -1, -1):
        rows = []
        for i, row in enumerate(N_rows):
            d = dot(row, "z", "N", i)
            rows.append(f"t * ({d}) + {combo(k, i)}" if d else combo(k, i))
        body.append(f"    {', '.join(f'z{i}' for i in range(n))}, = {', '.join(rows)},")
    if names:
        src.append(f"    {''.join(f'{name}, ' for name in names)}= c")
    z = ", ".join(f"z{i}" for i in range(n))
    body.append(f"    return [{z}]" if literal else f"    return ({z},)")
    return "\n".join(src + body) + "\n", tuple(consts)


def _compile_step(N_rows, B_rows, m: int, inv_fact: tuple[float, ...]) -> Callable:
    """One step of :class:`ZohLti` as ``step(q, w, t, x, ex, g) -> list``: compiled with numba from
    :data:`COMPILE_MIN_STATES` states on when it can be (:func:`_compiled`), else straight-line
    Python (about a microsecond per state; a compiled call costs about as much as three states).

    The compiled form is keyed by the sparsity pattern only (N and B's entries are its argument),
    so every controller with the same structure shares one compiled function.
    """
    n = len(N_rows)
    text, consts = _step_source(N_rows, B_rows, m, inv_fact, literal=False)
    fn = _compiled(text, (n, m, len(consts))) if n >= COMPILE_MIN_STATES else None
    step: Any
    if fn is not None:
        def step(q, w, t, x, ex, g, _fn=fn, _c=consts):
            return list(_fn(tuple(q), tuple(w), t, x, ex, g, _c))
    else:
        text = _step_source(N_rows, B_rows, m, inv_fact, literal=True)[0]
        namespace: dict[str, Any] = {}
        exec(text, namespace)  # source generated from numbers only, see above
        step = namespace["step"]
    step.source = text  # for inspection
    return step


_COMPILED: dict[str, Callable | None] = {}


def _compiled(text: str, sizes: tuple[int, int, int]) -> Callable | None:
    """The numba-compiled ``step`` of ``text`` (the source of a pattern, constants as arguments;
    ``sizes``: its numbers of states, inputs and constants), written once as a file below the
    kernel cache (:func:`epc_ros.models._jit.cache_dir`) so that numba caches it on disk; one per
    pattern and process, compiled (or loaded) here. None if that cannot be done (no writable
    cache, no compiler): then the Python form runs, equal to the float."""
    if text in _COMPILED:
        return _COMPILED[text]
    fn = None
    try:
        import importlib.util

        from numba import njit

        from ..models._jit import cache_dir

        digest = hashlib.sha256(text.encode()).hexdigest()[:16]
        folder = cache_dir() / "zoh"
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"zoh_{digest}.py"
        if not path.exists() or path.read_text() != text:
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(text)
            os.replace(tmp, path)  # atomic: a concurrent process sees the whole file or none
        spec = importlib.util.spec_from_file_location(f"epc_ros_zoh_{digest}", path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module  # numba's disk cache finds the function's globals by module name
        spec.loader.exec_module(module)
        fn = njit(cache=True, error_model="numpy")(module.step)
        n, m, k = sizes
        fn((0.0,) * n, (0.0,) * m, 0.0, 0.0, 1.0, 0.0, (0.0,) * k)  # compiles or loads it now, not mid-loop
    except Exception:  # whatever stops the compiled form: the Python form is exact
        fn = None
    _COMPILED[text] = fn
    return fn
