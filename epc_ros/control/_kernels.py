"""Compiled scalar kernels of the controller's hot path (numba, see :mod:`epc_ros.models._jit`).

Each function's ``.py_func`` is its readable reference; the compiled one gives the same floats.
"""

from __future__ import annotations

import math

from ..models._jit import kernel

SERIES_EPS = 1e-17
"""Relative size of the last term kept in :func:`g_top`'s series."""


@kernel
def g_top(x: float, n: int, inv_fact_n: float) -> float:
    """``g_n(x) = e^{-x} sum_j x^j / (n+j)!`` [1] for ``x >= 0``; ``inv_fact_n = 1 / n!``.

    The positive series up to ``x = n + 4``, the complement ``(1 - e^{-x} sum_{j<n} x^j/j!) / x^n``
    above (there ``P(n, x) > 0.9``: no cancellation). Compiled: the series is a loop of 10-30 terms.
    """
    if x <= n + 4.0:
        term = total = inv_fact_n
        j = n
        while term > SERIES_EPS * total:
            j += 1
            term *= x / j
            total += term
        return math.exp(-x) * total
    partial, term = 1.0, 1.0
    for j in range(1, n):
        term *= x / j
        partial += term
    return (1.0 - math.exp(-x) * partial) / x ** float(n)
