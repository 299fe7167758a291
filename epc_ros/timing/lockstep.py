"""Lockstep: a closed loop in simulated time, paired by counting, never by arrival order.

DDS orders the messages of one topic from one writer, not those of different topics or
writers, and a ``/clock`` message may be taken after the outputs of its step. So every
partner counts:

- the plant publishes step k (``t_k = k dt``) and advances to k+1 once each required input
  has delivered one message since (:class:`LockstepGate`), or after a timeout;
- the replay answers its k-th ``x_pst`` with the inputs in force at ``t_k`` and the set-point
  at ``t_{k+1}`` (at step 0 also the one at ``t_0``), so the n-th set-point belongs to step n
  (:func:`replay_times`);
- the controller answers step n once it has the n-th message of each of its measurements
  and of the set-point (:class:`StepPairing`), at time ``t_n = n dt``.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Iterator, Sequence


class LockstepGate:
    """Plant side: which inputs have answered the step last published."""

    def __init__(self, required: Iterable[str]) -> None:
        self.required = frozenset(required)
        if not self.required:
            raise ValueError("lockstep needs at least one input that answers a step")
        self._answered: set[str] = set()

    def open(self) -> None:
        """A new step was published: wait for fresh answers."""
        self._answered.clear()

    def answer(self, name: str) -> bool:
        """Note a message on ``name``; True once every required input has answered."""
        if name in self.required:
            self._answered.add(name)
        return self._answered >= self.required

    def missing(self) -> list[str]:
        """Required inputs that have not answered yet (sorted)."""
        return sorted(self.required - self._answered)


class StepPairing:
    """Controller side: the n-th message of each of ``names`` belongs to step n (time n dt)."""

    def __init__(self, names: Sequence[str], dt: float) -> None:
        self.names = tuple(names)
        self.dt = float(dt)
        self._queues: dict[str, deque[float]] = {n: deque() for n in self.names}
        self.n = 0  # steps completed

    def push(self, name: str, value: float) -> Iterator[tuple[float, tuple[float, ...]]]:
        """Add the next message of ``name``; yields ``(t_n, values in names order)`` for every
        step that is now complete, in step order."""
        self._queues[name].append(value)
        qs = [self._queues[n] for n in self.names]
        while all(qs):
            values = tuple(q.popleft() for q in qs)
            t = self.n * self.dt  # as the plant's and the offline loop's k dt
            self.n += 1
            yield t, values

    def backlog(self, name: str) -> int:
        """Messages of ``name`` waiting for their step's partners."""
        return len(self._queues[name])


def replay_times(k: int, dt: float, t_end: float) -> tuple[float, tuple[float, ...]]:
    """Replay side: (time of the inputs, times of the set-points) answering plant step k.

    The inputs are those in force at ``t_k``; the set-points are those at ``t_{k+1}`` (one step
    ahead, none past ``t_end``), at step 0 preceded by the one at ``t_0``.
    """
    t_k = k * dt
    ahead = (t_k + dt,) if t_k + dt <= t_end + 1e-12 else ()
    return t_k, ((t_k, *ahead) if k == 0 else ahead)
