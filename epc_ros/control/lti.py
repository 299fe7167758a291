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

A step is then a handful of scalars and a Horner scheme in ``t N`` on Python floats:
``q+ = sum_k (t N)^k (a_k q + b_k B w)``, ``a_k = e^{-x}/k!``, ``b_k = t g_(k+1)(x)``,
generated once per system as straight-line code over the nonzeros of N and B (1-3 us per
step, against 3-4 numpy calls per step otherwise). No matrix exponential, no linear solve,
no cache: the cost is the same for every dt.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from ._kernels import g_top

NILPOTENCY_TOL = 1e-10
"""``|N^n| <= NILPOTENCY_TOL |N|^n`` elementwise (rounding of N^n is ~n eps |N|^n)."""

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
        self._last_t, self._scalars = math.nan, (0.0, 1.0, 0.0)  # dt [s] of the last step, its (x, e^-x, g_n)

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
        t = float(dt)
        if t != self._last_t:
            x = self.omega * t
            self._last_t, self._scalars = t, (x, math.exp(-x), self._g_top(x))
        x, ex, g = self._scalars
        return self._step(q, w, t, x, ex, g)


def _num(c: float) -> str:
    return repr(float(c))


def _scaled(var: str, c: float) -> str:
    return var if c == 1.0 else f"{var} * {_num(c)}"


def _dot(row: tuple[tuple[int, float], ...], var: str) -> str:
    """Source of ``sum_j c_j var_j`` over a sparse row (``1.0 *`` left out); ``""`` if empty."""
    terms = [_scaled(f"{var}{j}", c) for j, c in row]
    return " + ".join(terms)


def _compile_step(N_rows, B_rows, m: int, inv_fact: tuple[float, ...]) -> Callable:
    """Straight-line Python for one step of :class:`ZohLti` (its sparse N and B unrolled).

    ``q+ = sum_k (t N)^k (a_k q + b_k v)``, ``v = B w`` in Horner form, with ``a_k = ex / k!``
    and ``b_k = t g_(k+1)`` from ``g_m = ex / m! + x g_(m+1)``, ``g`` = g_n on entry. Straight-line
    code on floats is what makes the step cost about a microsecond per state.
    """
    n = len(N_rows)
    src = ["def step(q, w, t, x, ex, g):"]
    src.append(f"    {''.join(f'q{i}, ' for i in range(n))}= q")
    if m:
        src.append(f"    {''.join(f'w{j}, ' for j in range(m))}= w")
    has_v = []
    for i, row in enumerate(B_rows):
        if row:
            src.append(f"    v{i} = {_dot(row, 'w')}")
        has_v.append(bool(row))

    def combo(k: int, i: int) -> str:
        a = f"a{k} * q{i}"
        return f"{a} + b{k} * v{i}" if has_v[i] else a

    src.append(f"    b{n - 1} = t * g")
    for k in range(n - 1, -1, -1):
        src.append(f"    a{k} = {_scaled('ex', inv_fact[k])}")
        if k < n - 1:
            src.append(f"    g = {_scaled('ex', inv_fact[k + 1])} + x * g")
            src.append(f"    b{k} = t * g")
    for i in range(n):
        src.append(f"    z{i} = {combo(n - 1, i)}")
    for k in range(n - 2, -1, -1):
        rows = []
        for i, row in enumerate(N_rows):
            dot = _dot(row, "z")
            rows.append(f"t * ({dot}) + {combo(k, i)}" if dot else combo(k, i))
        src.append(f"    {', '.join(f'z{i}' for i in range(n))}, = {', '.join(rows)},")
    src.append(f"    return [{', '.join(f'z{i}' for i in range(n))}]")
    text = "\n".join(src)
    namespace: dict[str, Any] = {}
    exec(text, namespace)  # source generated from numbers only, see above
    step = namespace["step"]
    step.source = text  # for inspection
    return step
