"""Valve command dead-times of M1/M2 (EPC_MODEL.md, "Beyond the paper").

Each valve ``v`` in ``sl, bl, se, be`` has an opening delay ``td_on_v`` and a closing delay
``td_off_v`` [s]. They act on the *edges* of the duty command: a change of valve v's duty
command at time t takes effect at ``t + td_on_v`` if the duty rises and at ``t + td_off_v``
if it falls (docs/model_notes.md says why edges and not the average). A change that takes
effect no later than an earlier one still pending supersedes it (a valve told to close and,
before it has, to open again, stays open; a pulse shorter than ``td_on - td_off`` vanishes).

:class:`CommandDelay` is the short command history the stepper keeps: per valve the
pending (time, duty) changes, nothing else. It is pure Python (a few floats per valve),
outside the compiled kernels, so a model without dead-times costs nothing extra.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .parameters import VALVES, Parameters

T_SNAP = 1e-9
"""A change due within T_SNAP [s] after ``t`` is applied at ``t`` (no sub-ns solver steps)."""

ON_SYMBOLS: tuple[str, ...] = tuple(f"td_on_{v}" for v in VALVES)
OFF_SYMBOLS: tuple[str, ...] = tuple(f"td_off_{v}" for v in VALVES)
SYMBOLS: tuple[str, ...] = tuple(s for pair in zip(ON_SYMBOLS, OFF_SYMBOLS) for s in pair)
"""The eight dead-time symbols: td_on_sl, td_off_sl, td_on_bl, ... td_off_be."""


def dead_times(p: Parameters) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
    """(td_on, td_off) per valve [s] of ``p``, or None when all are 0 (the paper's model)."""
    on = tuple(float(getattr(p, s)) for s in ON_SYMBOLS)
    off = tuple(float(getattr(p, s)) for s in OFF_SYMBOLS)
    return None if not any(on) and not any(off) else (on, off)


class CommandDelay:
    """Delays the four duty commands by their opening/closing dead-times.

    ``command(t, u)`` records the duty commands in force from time t [s] on; ``advance(t)``
    applies the changes due by t; ``effective`` is then the duty the valves act with and
    ``next_change`` the time [s] of the next pending change (inf if none).
    """

    def __init__(self, td_on: Sequence[float], td_off: Sequence[float]) -> None:
        self.td_on = [float(x) for x in td_on]
        self.td_off = [float(x) for x in td_off]
        self.commanded = [0.0] * 4
        self.effective = np.zeros(4)
        self._pending: list[list[tuple[float, float]]] = [[], [], [], []]

    def set_dead_times(self, td_on: Sequence[float], td_off: Sequence[float]) -> None:
        """New dead-times for changes commanded from now on (pending ones keep theirs)."""
        self.td_on = [float(x) for x in td_on]
        self.td_off = [float(x) for x in td_off]

    def command(self, t: float, u: Sequence[float]) -> None:
        """Duty commands ``u`` [-] in force from ``t`` [s]; unchanged valves are ignored."""
        for j in range(4):
            value = float(u[j])
            if value == self.commanded[j]:
                continue
            td = self.td_on[j] if value > self.commanded[j] else self.td_off[j]
            self._queue(j, t + td, value)
            self.commanded[j] = value

    def _queue(self, j: int, t_eff: float, value: float) -> None:
        """Valve j's flow takes ``value`` at ``t_eff`` [s]; later pending changes are superseded."""
        queue = self._pending[j]
        while queue and queue[-1][0] >= t_eff:
            queue.pop()  # superseded before it took effect
        queue.append((t_eff, value))

    def advance(self, t: float) -> None:
        """Apply every pending change due at or before ``t`` [s] (within T_SNAP)."""
        t_due = t + T_SNAP
        for j in range(4):
            queue = self._pending[j]
            while queue and queue[0][0] <= t_due:
                self.effective[j] = queue.pop(0)[1]

    @property
    def next_change(self) -> float:
        """Time [s] of the next pending change of any valve (inf if none)."""
        return min((q[0][0] for q in self._pending if q), default=math.inf)

    def span(self, t: float, t_end: float) -> float:
        """Apply the changes due by ``t`` [s]; the end of the span from ``t`` over which
        ``effective`` holds: the next change, or ``t_end`` if none is due before
        ``t_end - T_SNAP`` (a change that close waits for the next span)."""
        self.advance(t)
        t_next = self.next_change
        return t_end if t_next >= t_end - T_SNAP else t_next
