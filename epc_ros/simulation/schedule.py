"""Duty-cycle schedules: zero-order hold, CSV files (named manoeuvres: :mod:`.manoeuvres`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io.table import TableError, read_table, write_table
from ..models.parameters import VALVES, valid_duty
from ..timebase import first_not_increasing, held_index, hold

COLUMNS: tuple[str, ...] = ("t",) + VALVES


class ScheduleError(ValueError):
    """A duty schedule that is malformed or holds impossible duty cycles."""


@dataclass(frozen=True)
class DutySchedule:
    """Duty cycles ``duty[k] = [sl, bl, se, be]`` held from ``t[k]`` until ``t[k+1]`` [s].

    Before ``t[0]`` all valves are off; after the last row its duty cycles hold.
    """

    t: np.ndarray
    duty: np.ndarray

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        duty = np.asarray(self.duty, dtype=float).reshape(-1, 4)
        if t.ndim != 1 or t.size == 0 or t.size != duty.shape[0]:
            raise ScheduleError("a schedule needs one time per row of four duty cycles")
        if not np.all(np.isfinite(t)):
            raise ScheduleError("t: times must be finite numbers")
        k = first_not_increasing(t)
        if k is not None:
            raise ScheduleError(f"t: times must increase strictly (row {k + 1}: t={float(t[k])!r})")
        if t[0] < 0.0:
            raise ScheduleError(f"t: times must be >= 0, got {float(t[0])!r}")
        bad = ~valid_duty(duty)
        if bad.any():
            k, j = map(int, np.argwhere(bad)[0])
            raise ScheduleError(
                f"{VALVES[j]}: duty cycle must be a number in [0, 1] (row {k + 1}: {float(duty[k, j])!r})"
            )
        t.setflags(write=False)
        duty.setflags(write=False)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "duty", duty)

    @property
    def t_end(self) -> float:
        """Time of the last row [s]."""
        return float(self.t[-1])

    def at(self, t: float) -> np.ndarray:
        """Duty cycles in force at time ``t``."""
        k = int(held_index(self.t, t))
        return np.zeros(4) if k < 0 else self.duty[k]

    def sample(self, t: np.ndarray) -> np.ndarray:
        """Duty cycles in force at each of the times ``t``, shape (len(t), 4)."""
        return hold(self.t, self.duty, np.asarray(t))

    def segments(self, t_end: float) -> list[tuple[float, float, np.ndarray]]:
        """(t_start, t_stop, duty) pieces covering [0, t_end]."""
        edges = [0.0] + [float(x) for x in self.t if 0.0 < x < t_end] + [t_end]
        return [(a, b, self.at(a)) for a, b in zip(edges[:-1], edges[1:]) if b > a]

    def to_csv(self, path: str | Path) -> None:
        """Write the schedule as ``t,sl,bl,se,be`` (atomically)."""
        write_table(path, COLUMNS, np.column_stack([self.t, self.duty]))

    @classmethod
    def from_rows(cls, rows: Sequence[Sequence[float]]) -> DutySchedule:
        """From rows ``(t, sl, bl, se, be)``."""
        a = np.asarray(rows, dtype=float)
        return cls(a[:, 0], a[:, 1:5])

    @classmethod
    def from_samples(cls, t: np.ndarray, duty: np.ndarray, *, decimals: int = 9) -> DutySchedule:
        """The schedule behind sampled duty cycles ``duty[k]`` in force at ``t[k]`` [s]: one
        row at the first sample and one wherever the duty cycles change (times rounded to
        ``decimals`` digits, so 600 * 1e-3 becomes 0.6). Exact when every switch lies on
        the sample grid."""
        t = np.asarray(t, dtype=float)
        duty = np.asarray(duty, dtype=float).reshape(-1, 4)
        if t.size == 0:
            raise ScheduleError("no samples")
        change = np.ones(t.size, dtype=bool)
        change[1:] = np.any(duty[1:] != duty[:-1], axis=1)
        return cls(np.round(t[change], decimals), duty[change])

    @classmethod
    def from_csv(cls, path: str | Path) -> DutySchedule:
        """Read a ``t,sl,bl,se,be`` CSV (extra columns ignored); raises ScheduleError."""
        try:
            _, rows = read_table(path, COLUMNS, numeric=COLUMNS)
        except TableError as exc:
            raise ScheduleError(str(exc)) from None
        try:
            return cls(rows[:, 0], rows[:, 1:5])
        except ScheduleError as exc:
            raise ScheduleError(f"{path}: {exc}") from None
