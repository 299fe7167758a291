"""Exact zero-order-hold discretisation of small LTI systems for irregular sample times."""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm


class ZohLti:
    """``dq/dt = A q + B w`` with ``w`` held over a step; ``step(q, w, dt)`` is exact.

    Discretisations are cached per dt rounded to 1 us (jitter of a 1 kHz loop reuses them).
    """

    def __init__(self, A: np.ndarray, B: np.ndarray, cache_size: int = 256) -> None:
        self.A = np.asarray(A, dtype=float)
        self.B = np.asarray(B, dtype=float).reshape(self.A.shape[0], -1)
        self._cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._cache_size = cache_size

    def matrices(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(Ad, Bd) for a step of ``dt`` [s]."""
        key = int(round(dt * 1e6))
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        n, m = self.B.shape
        M = np.zeros((n + m, n + m))
        M[:n, :n] = self.A
        M[:n, n:] = self.B
        E = expm(M * (key * 1e-6))
        out = (E[:n, :n], E[:n, n:])
        if len(self._cache) >= self._cache_size:
            self._cache.clear()
        self._cache[key] = out
        return out

    def step(self, q: np.ndarray, w: np.ndarray, dt: float) -> np.ndarray:
        """State after ``dt`` [s] with input ``w`` held."""
        Ad, Bd = self.matrices(dt)
        return Ad @ q + Bd @ np.asarray(w, dtype=float)
