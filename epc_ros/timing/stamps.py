"""Step stamping for a recorder: which time each recorded message gets (no ROS here).

A plant publishes per step k the same set of output topics (``/epc/p_ch``, ``/epc/x_pst``,
``/epc/state``); the k-th message on each output topic belongs to step k (counting, never
arrival order across topics: DDS orders the messages of one writer, not those of different
topics). Every output of step k gets the **stamp of step k**:

- ``clock=True``: the k-th clock stamp fed in (:meth:`StepStamper.clock`; a
  ``clock_mode:=sim`` plant publishes one ``/clock`` per step), exact however late the
  clock or an output topic arrives;
- ``clock=False``: the receipt time of the first message of step k, made strictly
  increasing (1 ns after the previous step's stamp where the receipt clock stood still).

With a clock, the plant's own stamps count first: an output that carries one (``key``: the
``header.stamp`` of ``/epc/joint_states`` and ``/epc/chamber_pressure``, the step's time, the
same as its ``/clock``) gets it, and an unstamped output with a stamped ``twin`` (``/epc/x_pst``
and ``/epc/joint_states``, ``/epc/p_ch`` and ``/epc/chamber_pressure``: the plant publishes or
drops both of a pair in the same step) gets the stamp of its twin's n-th message for its n-th
(waiting for it while the twin lags up to ``max_lag`` steps; by count when the twin has sent
nothing or fell further behind). So a sensor dropout (no message that step) shifts nothing.
Without a clock the outputs are paired by count (a dropout stamps the rest of that topic a
step early).

Inputs (duty cycles, set-point) are stamped by ``inputs``: ``"step"``, the stamp of the
latest step with an output received at the input's arrival (before any: step 0's clock
stamp, or the receipt time), as the plant applies an input received after step k from t_k
on; ``"count"``, the stamp of step n for the n-th message on the topic (lockstep answers);
``"receipt"``, its receipt time. ``events`` topics (the plant's fault events) take the latest
step's stamp under ``"count"`` too. Counting means that a lost message shifts the rest of its
topic one step later, a duplicated one a step earlier.

Messages come out in arrival order, each as soon as its stamp is known: one whose step's
clock stamp has not come yet waits, and so does everything that arrived after it
(:meth:`StepStamper.flush` with a time stamps what is still waiting, e.g. at shutdown).
Stamps of the last ``max_lag`` steps are kept, so a topic lagging behind the others (or
behind the clock) by up to that many steps still gets its step's stamp; a message for an
older step (a topic that lost messages and fell behind for good) gets the newest clock stamp
(``clock=True``) or a fresh strictly increasing receipt stamp.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Mapping
from typing import Generic, Literal, TypeVar

P = TypeVar("P")
Stamped = tuple[str, int, P]
"""(topic, stamp [ns], payload)."""

InputStamps = Literal["step", "count", "receipt"]
INPUT_STAMPS: tuple[str, ...] = ("step", "count", "receipt")

MAX_LAG = 10_000
"""Steps a topic may lag behind the newest step and still get its step's stamp."""


class StepStamper(Generic[P]):
    """Stamps recorded messages by plant step (module docstring); payloads are opaque.

    ``message(topic, payload, receipt_ns)`` and ``clock(stamp_ns)`` return the messages whose
    stamps became known, in arrival order, as ``(topic, stamp_ns, payload)``; ``flush()``
    the same again, ``flush(force_ns)`` every waiting message (unknown stamps: ``force_ns``).
    ``receipt_ns`` is only read when :attr:`uses_receipt` (pass 0 otherwise).
    """

    def __init__(self, outputs: Iterable[str], *, clock: bool, inputs: InputStamps = "step",
                 max_lag: int = MAX_LAG, twins: Mapping[str, str] | None = None,
                 events: Iterable[str] = ()) -> None:
        if inputs not in INPUT_STAMPS:
            raise ValueError(f"inputs={inputs!r}: expected one of {', '.join(INPUT_STAMPS)}")
        if max_lag < 1:
            raise ValueError(f"max_lag={max_lag}: must be >= 1")
        self.outputs = frozenset(outputs)
        self.uses_clock = bool(clock)
        self.inputs = inputs
        self.max_lag = int(max_lag)
        self.uses_receipt = not self.uses_clock or inputs == "receipt"
        """Whether ``receipt_ns`` is read (stamps from receipt times)."""
        self.twins = dict(twins or {})
        """Unstamped output -> the stamped output of the same steps (module docstring)."""
        self.events = frozenset(events)
        self._keys: dict[str, dict[int, int]] = {t: {} for t in self.twins.values()}  # stamped: n -> its stamp
        self._count: dict[str, int] = {}  # messages so far per output (and count-stamped input) topic
        self._stamps: dict[int, int] = {}  # step -> stamp [ns], the last max_lag steps
        self._newest = -1  # latest step with a stamp
        self._latest_output = -1  # latest step with an output received
        self._n_clock = 0  # clock stamps received
        self._last_ns = -1  # latest step stamp (receipt mode: strictly increasing)
        self._pending: deque[tuple[str, int, int | None, P, dict[int, int]]] = deque()
        # topic, step (or n-th of a twin), stamp, payload, where the stamp comes from (step or twin stamps)

    # ------------------------------------------------------------ feeding
    def message(self, topic: str, payload: P, receipt_ns: int, key: int | None = None) -> list[Stamped]:
        """One message received on ``topic`` (at ``receipt_ns`` [ns], node clock); ``key``: the
        stamp [ns] the plant gave it (stamped outputs), used with a clock."""
        if topic in self.outputs:
            k = self._count.get(topic, 0)
            self._count[topic] = k + 1
            if k > self._latest_output:
                self._latest_output = k
            if self.uses_clock:
                if key is not None:
                    keys = self._keys.get(topic)
                    if keys is not None:
                        keys[k] = int(key)
                        keys.pop(k - self.max_lag, None)
                    return self._emit(topic, int(key), payload)
                twin = self.twins.get(topic)
                if twin is not None and self._count.get(twin):  # a twin that has sent: its stamps count
                    keys = self._keys[twin]
                    return self._emit(topic, keys.get(k), payload, k, keys)
        elif self.inputs == "step" or topic in self.events:
            k = self._latest_output
            if k < 0:  # before the first step: step 0's clock stamp, or the receipt time
                if not self.uses_clock:
                    return self._emit(topic, int(receipt_ns), payload)
                k = 0
        elif self.inputs == "count":
            k = self._count.get(topic, 0)
            self._count[topic] = k + 1
        else:
            return self._emit(topic, int(receipt_ns), payload)
        return self._emit(topic, self._stamp(k, receipt_ns), payload, k)

    def clock(self, stamp_ns: int) -> list[Stamped]:
        """The next clock stamp [ns]: the stamp of step ``clocks`` (0, 1, ...)."""
        if not self.uses_clock:
            return []
        k = self._n_clock
        self._n_clock = k + 1
        self._stamps[k] = int(stamp_ns)
        self._last_ns = int(stamp_ns)
        self._advance(k)
        return self.flush() if self._pending else []

    def flush(self, force_ns: int | None = None) -> list[Stamped]:
        """Messages at the head of the queue whose stamps are now known; with ``force_ns``
        every waiting message, those with unknown stamps stamped ``force_ns``."""
        out: list[Stamped] = []
        pending = self._pending
        while pending:
            topic, k, stamp, payload, source = pending[0]
            if stamp is None:
                stamp = source.get(k)
                if stamp is None and source is not self._stamps and k <= self._newest - self.max_lag:
                    stamp = self._stamps.get(k, self._last_ns)  # the twin fell behind for good: by count
                if stamp is None and k < self._newest - self.max_lag:  # fallen out of the window while waiting
                    stamp = self._last_ns
                if stamp is None and force_ns is not None:
                    stamp = self._stamps.get(k, int(force_ns)) if source is not self._stamps else int(force_ns)
                if stamp is None:
                    break
            pending.popleft()
            out.append((topic, stamp, payload))
        return out

    # ------------------------------------------------------------ state
    @property
    def pending(self) -> int:
        """Messages waiting for their step's stamp (or behind one that does)."""
        return len(self._pending)

    @property
    def clocks(self) -> int:
        """Clock stamps received."""
        return self._n_clock

    @property
    def steps(self) -> int:
        """Steps with an output received (the latest step + 1)."""
        return self._latest_output + 1

    # ------------------------------------------------------------ internals
    def _stamp(self, k: int, receipt_ns: int) -> int | None:
        """Stamp of step k, None while its clock stamp is still to come."""
        stamp = self._stamps.get(k)
        if stamp is not None:
            return stamp
        if k < self._newest - self.max_lag:  # out of the window (the topic fell behind for good)
            if self.uses_clock:
                return self._last_ns if self._n_clock else None
            self._last_ns = max(int(receipt_ns), self._last_ns + 1)
            return self._last_ns
        if self.uses_clock:
            return None
        self._last_ns = stamp = max(int(receipt_ns), self._last_ns + 1)
        self._stamps[k] = stamp
        self._advance(k)
        return stamp

    def _advance(self, k: int) -> None:
        """Step k has a stamp: forget steps more than max_lag behind the newest."""
        if k <= self._newest:
            return
        old, self._newest = self._newest - self.max_lag, k
        stamps = self._stamps
        for j in range(max(old, 0), k - self.max_lag):
            stamps.pop(j, None)

    def _emit(self, topic: str, stamp: int | None, payload: P, k: int = -1,
              source: dict[int, int] | None = None) -> list[Stamped]:
        if stamp is not None and not self._pending:
            return [(topic, stamp, payload)]
        self._pending.append((topic, k, stamp, payload, self._stamps if source is None else source))
        return self.flush()
