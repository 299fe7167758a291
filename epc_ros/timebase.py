"""Time bases of sampled signals: strictly increasing times, and the zero-order hold.

Shared by schedules, set-point profiles, traces, bags and the indices (no ROS, numpy only).
"""

from __future__ import annotations

import numpy as np


def first_not_increasing(t: np.ndarray) -> int | None:
    """Index of the first time in ``t`` that is not after the one before it; None when
    ``t`` increases strictly (a NaN compares as neither: callers check finiteness)."""
    bad = np.diff(t) <= 0
    return int(np.argmax(bad)) + 1 if bad.any() else None


def held_index(t_knots: np.ndarray, t: np.ndarray | float) -> np.ndarray:
    """Index of the knot in force at each time ``t``: the last knot at or before it, -1
    before the first (``t_knots`` increasing)."""
    return np.searchsorted(t_knots, t, side="right") - 1


def hold(t_knots: np.ndarray, values: np.ndarray, t: np.ndarray, before: float = 0.0) -> np.ndarray:
    """Zero-order hold: ``values[k]`` of the knot in force at each time ``t`` (rows, for
    2-D ``values``), ``before`` ahead of the first knot."""
    k = held_index(t_knots, t)
    out = np.asarray(np.take(values, np.clip(k, 0, None), axis=0))  # a new array, also for one time
    out[k < 0] = before
    return out
