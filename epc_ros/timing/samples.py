"""Pairing stamped plant samples on the controller side: two topics, one stamp per step (no ROS).

The plant publishes each step's chamber pressure and joint state with the same stamp t_k
(the step time). A real-time reader keeps only the newest message per topic, so it pairs
the two by equal stamp and answers the newest complete step: a step whose partner never
comes (its message was replaced by a newer one in the reader's depth-1 queue) is
**superseded**, and every step the plant published between two answered ones is counted as
such, from the stamps. So every published step is either answered or counted.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Sample:
    """One complete step: ``stamp_ns`` [ns], ``p_ch`` [Pa abs], ``x_pst`` [m]."""

    stamp_ns: int
    p_ch: float
    x_pst: float


class StampPairing:
    """Pairs pressure and position by stamp; ``dt_ns`` is the plant's step period [ns]."""

    def __init__(self, dt_ns: int) -> None:
        if dt_ns <= 0:
            raise ValueError(f"dt_ns={dt_ns}: must be > 0")
        self.dt_ns = int(dt_ns)
        self._p: tuple[int, float] | None = None  # newest pressure (stamp, value)
        self._x: tuple[int, float] | None = None  # newest position waiting for its pressure
        self.last_ns: int | None = None  # stamp of the last step answered
        self.first_ns: int | None = None
        self.answered = 0
        self.superseded = 0  # steps published between answered ones, never answered
        self.stale = 0  # messages older than the last answered step (reordered), ignored

    def pressure(self, stamp_ns: int, p_ch: float) -> Sample | None:
        """A chamber pressure of step ``stamp_ns``; the step it completes, if any."""
        if self._old(stamp_ns):
            return None
        if self._p is None or stamp_ns >= self._p[0]:
            self._p = (stamp_ns, p_ch)
        x = self._x
        return self._answer(stamp_ns, p_ch, x[1]) if x is not None and x[0] == stamp_ns else None

    def position(self, stamp_ns: int, x_pst: float) -> Sample | None:
        """A piston position of step ``stamp_ns``; the step it completes, if any."""
        if self._old(stamp_ns):
            return None
        p = self._p
        if p is not None and p[0] == stamp_ns:
            return self._answer(stamp_ns, p[1], x_pst)
        if self._x is None or stamp_ns > self._x[0]:
            self._x = (stamp_ns, x_pst)  # its pressure is still to come (or was superseded)
        return None

    def _old(self, stamp_ns: int) -> bool:
        if self.last_ns is not None and stamp_ns <= self.last_ns:
            self.stale += 1
            return True
        return False

    def _answer(self, stamp_ns: int, p_ch: float, x_pst: float) -> Sample:
        if self.last_ns is None:
            self.first_ns = stamp_ns
        else:
            self.superseded += max(0, round((stamp_ns - self.last_ns) / self.dt_ns) - 1)
        self.last_ns = stamp_ns
        self.answered += 1
        self._x = None
        return Sample(stamp_ns, p_ch, x_pst)

    def summary(self) -> str:
        """One line for the log: answered, superseded and stale counts."""
        return (f"{self.answered} samples answered, {self.superseded} superseded (a newer one came first), "
                f"{self.stale} stale ignored")
