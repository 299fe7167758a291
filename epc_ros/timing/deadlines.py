"""Real-time stepping on absolute deadlines: a fixed grid, catch-up, inputs latched at grid points.

A real-time plant steps on the grid ``t_k = k dt`` (simulated time, ``k * dt`` as a float,
as the offline loops have it). Step k is due at the wall instant ``wall0 + t_k / rtf``
(``rtf``: real-time factor). A step that is late is still computed and published (catch-up:
an outside subscriber sees every step), up to ``max_catch_up`` steps behind; a larger
backlog (a stall of the whole machine) is skipped in one long integration step so that
simulated time keeps pace with the wall clock, and counted as ``dropped``.

Inputs received at wall time ``r`` take effect from the first grid point ``t_k`` whose
deadline is at or after ``r`` (zero-order hold, as an ECU's output stage updated by its
task): the same arrival times give the same inputs, also while catching up.
"""

from __future__ import annotations

import math
import threading
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Lateness:
    """Timing figures of a run of deadline-driven steps.

    steps: steps computed; late_p50/p99/max [s]: time from a step's deadline until it was
    computed; overruns: steps computed more than one period after their deadline; dropped:
    grid steps skipped (integrated in one long step) after a backlog beyond ``max_catch_up``.
    """

    steps: int
    late_p50: float
    late_p99: float
    late_max: float
    overruns: int
    dropped: int

    def summary(self, what: str = "lateness") -> str:
        """One line for a log, in ms."""
        return (f"{self.steps} steps, {what} p50 {self.late_p50 * 1e3:.3f} ms, p99 {self.late_p99 * 1e3:.3f} ms, "
                f"max {self.late_max * 1e3:.3f} ms, {self.overruns} overruns, {self.dropped} dropped")


class LatenessLog:
    """Lateness (or any per-step duration) of the last ``window`` steps (a ring buffer);
    overruns (longer than ``period``) and drops since start."""

    def __init__(self, period: float, window: int = 100_000) -> None:
        self.period = float(period)
        self._late = np.zeros(int(window))
        self.steps = 0
        self.overruns = 0
        self.dropped = 0

    def add(self, late: float) -> None:
        """Note one step computed ``late`` [s] after its deadline."""
        self._late[self.steps % self._late.size] = late
        self.steps += 1
        if late > self.period:
            self.overruns += 1

    def figures(self, since: int = 0) -> Lateness:
        """Figures of the steps after the first ``since`` (those still in the window);
        ``steps``, ``overruns`` and ``dropped`` count from the start."""
        steps = self.steps  # another thread may add meanwhile: one consistent count
        size = self._late.size
        n = min(steps - max(0, since), size)
        if n <= 0:
            return Lateness(steps, math.nan, math.nan, math.nan, self.overruns, self.dropped)
        idx = np.arange(steps - n, steps) % size
        late = self._late[idx] if n < size else self._late
        p50, p99 = np.percentile(late, [50.0, 99.0])
        return Lateness(steps, float(p50), float(p99), float(late.max()), self.overruns, self.dropped)


class DeadlineGrid:
    """The grid ``t_k = k dt`` on the wall clock from ``wall0``: which steps are due, and when.

    Pure arithmetic on given wall times [s] (no clock read here), so tests script it.
    """

    def __init__(self, dt: float, wall0: float, *, rtf: float = 1.0, max_catch_up: int = 200) -> None:
        if not (dt > 0.0 and rtf > 0.0 and max_catch_up >= 1):
            raise ValueError("dt and rtf must be > 0, max_catch_up >= 1")
        self.dt = float(dt)
        self.wall0 = float(wall0)
        self.rtf = float(rtf)
        self.max_catch_up = int(max_catch_up)
        self.k = -1  # the last step computed (none yet)

    def t(self, k: int) -> float:
        """Simulated time of step k [s] (``k * dt``, the offline loops' time base)."""
        return k * self.dt

    def deadline(self, k: int) -> float:
        """Wall time [s] at which step k is due."""
        return self.wall0 + self.t(k) / self.rtf

    def due(self, now: float) -> int:
        """Index of the last step due at wall time ``now`` (at least self.k)."""
        return max(self.k, int(math.floor((now - self.wall0) * self.rtf / self.dt + 1e-9)))

    def plan(self, now: float) -> tuple[int, int]:
        """(first, last) step to compute now, after skipping a backlog beyond ``max_catch_up``.

        ``first - self.k - 1`` steps are dropped: the stepper integrates over them in one go.
        Returns ``(k + 1, k)`` (nothing) when no step is due.
        """
        last = self.due(now)
        first = max(self.k + 1, last - self.max_catch_up + 1)
        return first, last


class InputLatch:
    """Inputs stamped with their wall receipt time, released at the grid point they take effect.

    ``put`` may be called from any thread (a deque append is atomic); ``take_until`` from
    the stepping thread only. ``values`` is the vector in force.
    """

    def __init__(self, initial: np.ndarray) -> None:
        self.values = np.array(initial, dtype=float)
        self._queue: deque[tuple[float, int, float]] = deque()
        self.changes = 0

    def put(self, wall: float, index: int, value: float) -> None:
        """Input ``index`` becomes ``value``, received at wall time ``wall`` [s]."""
        self._queue.append((wall, index, value))

    def take_until(self, wall: float) -> np.ndarray:
        """Apply every input received at or before ``wall``; the vector in force from then on."""
        q = self._queue
        while q and q[0][0] <= wall:
            _, j, value = q.popleft()
            if self.values[j] != value:
                self.values[j] = value
                self.changes += 1
        return self.values


class DeadlineLoop:
    """A thread that calls ``step(k, t_k, late)`` for every grid step on its deadline.

    ``now`` is the wall clock [s] (monotonic), ``sleep`` waits [s]; ``step`` returns False to
    stop. ``skip(k_from, k_to)`` is called before a catch-up that drops steps
    ``k_from..k_to-1`` (the stepper integrates over them in one go). The figures are in
    ``log`` (a :class:`LatenessLog`). An exception from ``step`` or ``skip`` ends the loop:
    it is kept in ``error`` and handed to ``on_error`` (in the loop's thread), so that the
    owner learns of it rather than a thread dying unseen.
    """

    def __init__(self, grid: DeadlineGrid, step: Callable[[int, float, float], bool], *,
                 skip: Callable[[int, int], None] | None = None,
                 now: Callable[[], float], sleep: Callable[[float], None],
                 on_error: Callable[[Exception], None] | None = None) -> None:
        self.grid = grid
        self.log = LatenessLog(grid.dt / grid.rtf)
        self._step, self._skip = step, skip
        self._now, self._sleep = now, sleep
        self._on_error = on_error
        self.error: Exception | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def run(self) -> None:
        """Step until ``step`` returns False, :meth:`stop` or an exception (in the calling thread).

        The plan is made again before every step, so a step starts at most ``max_catch_up``
        periods after its deadline even when the thread stalls in the middle of a catch-up.
        """
        try:
            self._run()
        except Exception as exc:
            self.error = exc
            self._stop.set()
            if self._on_error is None:
                raise
            self._on_error(exc)

    def _run(self) -> None:
        g = self.grid
        while not self._stop.is_set():
            wait = g.deadline(g.k + 1) - self._now()
            if wait > 0.0:
                self._sleep(wait)
                continue
            k, _ = g.plan(self._now())
            if k > g.k + 1:
                self.log.dropped += k - g.k - 1
                if self._skip is not None:
                    self._skip(g.k + 1, k)
            late = self._now() - g.deadline(k)
            g.k = k
            if not self._step(k, g.t(k), late):
                self._stop.set()
                break
            self.log.add(late)

    def start(self, name: str = "epc_deadlines") -> None:
        """Run in a daemon thread."""
        self._thread = threading.Thread(target=self.run, name=name, daemon=True)
        self._thread.start()

    def stop(self, timeout: float = 2.0) -> None:
        self._stop.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout)

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()
