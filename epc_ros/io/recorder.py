"""The evaluator's recorder without ROS: raw messages in, stamped into a bag in reception order.

Each message is written as received, its CDR bytes never decoded or re-encoded
(:meth:`~epc_ros.io.bag_writer.BagWriter.write_raw`); only the stamps are read from them
(:mod:`epc_ros.io.cdr`: ``/clock``, the stamped outputs' ``header.stamp``, the state's label).
:meth:`Recorder.take` empties the sources (raw subscriptions that no executor serves) and
records each batch in order of reception (the DDS reception timestamps; those received
after ``cut_ns`` wait for the next take, so a batch is complete up to its cut across all
topics). Within a topic the order is DDS's (a sample repaired by a retransmission arrives
after its successors): its reception times are made non-decreasing, the sort is stable.

Stamps: :class:`~epc_ros.timing.stamps.StepStamper` with the plant's outputs and their twins
(:data:`epc_ros.topics.TWINS`), ``/epc/fault_events`` as events. The fault events topic is
declared in the bag with its first message: a run without faults has no such topic.
"""

from __future__ import annotations

import time
from bisect import bisect_right
from collections.abc import Iterable, Mapping, Sequence
from operator import itemgetter
from pathlib import Path
from typing import Protocol

from .. import topics
from ..timing.stamps import InputStamps, Stamped, StepStamper
from .bag_writer import FLUSH_PERIOD, BagWriter
from .cdr import CdrError, multi_array_label, stamp_ns

OUTPUTS: tuple[str, ...] = (topics.STATE, topics.P_CH, topics.X_PST, topics.JOINT_STATES, topics.CHAMBER_PRESSURE)
"""The plant's per-step outputs, stamped alike."""
RECORDED: tuple[str, ...] = (*topics.DUTY.values(), topics.X_REF, *OUTPUTS)
"""Topics recorded by default."""
STATE_NAMES = "state_names"
"""custom_data key of the state's layout label (from the first ``/epc/state`` message)."""
TAKE_PERIOD = 0.02
"""[s] between a recorder's takes (a reader keeps ``QOS.depth`` messages per topic)."""
RECEPTION_CUT_NS = 2_000_000
"""[ns] a take records the messages received up to this long before it (the later ones wait
for the next take), so that every topic's messages of that span are in: reception order."""
_RECEIVED = itemgetter(0)


class Source(Protocol):
    """A raw subscription: the next message as (CDR bytes, DDS reception time [ns, system
    clock]; 0 if unknown), None when there is none."""

    def take(self) -> tuple[bytes, int] | None: ...


class Recorder:
    """Records ``recorded`` topics (contract names) into a new bag at ``path``.

    ``clock``: outputs stamped by ``/clock`` (fed as the :data:`topics.CLOCK` source) and the
    plant's stamps, else by receipt; ``inputs``: :data:`~epc_ros.timing.stamps.INPUT_STAMPS`;
    ``duration`` [s]: :attr:`done` once the stamps cover it from the first (0: never).
    BagError if the bag cannot be created (or exists and not ``overwrite``).
    """

    def __init__(self, path: str | Path, recorded: Iterable[str], *, clock: bool, inputs: InputStamps = "step",
                 duration: float = 0.0, overwrite: bool = False) -> None:
        self.path = Path(path)
        self.writer: BagWriter | None = BagWriter(self.path, overwrite=overwrite, flush_period=FLUSH_PERIOD)
        self.counts: dict[str, int] = {}
        for topic in recorded:
            self.writer.add_topic(topic)
            self.counts[topic] = 0
        self.writer.write_metadata(durable=True)  # the topics, before the first message
        self.stamper: StepStamper[bytes] = StepStamper(OUTPUTS, clock=clock, inputs=inputs, twins=topics.TWINS,
                                                       events=(topics.FAULT_EVENTS,))
        self._keyed = frozenset(topics.TWINS.values())  # their header.stamp is the plant's step time
        self.duration_ns = round(duration * 1e9)
        self.done = False
        """The stamps cover ``duration``."""
        self.state_label: str | None = None
        self._first_ns: int | None = None
        self._held: list[tuple[int, str, bytes]] = []  # taken, received after the last take's cut
        self._last_received: dict[str, int] = {}  # per topic [ns]: reception times made monotonic

    def set_custom_data(self, values: Mapping[str, str]) -> None:
        """``custom_data`` entries (any thread; in metadata.yaml from the next rewrite)."""
        writer = self.writer
        if writer is not None:
            for key, value in values.items():
                writer.set_custom_data(key, value)

    def take(self, sources: Sequence[tuple[str, Source]], cut_ns: int | None, now_ns: int | None = None) -> None:
        """Take every message the ``(topic, source)`` pairs have, record those received up to
        ``cut_ns`` (None: all) in reception order, hold the others for the next take.
        ``now_ns``: the receipt stamp of them all (None: their reception times)."""
        batch, last = self._held, self._last_received
        for topic, source in sources:
            latest = last.get(topic, 0)
            got = source.take()
            while got is not None:
                data, received = got
                latest = max(received or time.time_ns(), latest)
                batch.append((latest, topic, data))
                got = source.take()
            last[topic] = latest
        if not batch:
            return
        batch.sort(key=_RECEIVED)
        if cut_ns is None or batch[-1][0] <= cut_ns:
            self._held = []
        else:
            i = bisect_right(batch, cut_ns, key=_RECEIVED)
            batch, self._held = batch[:i], batch[i:]
        if batch:
            self._record(batch, now_ns)

    def flush_due(self) -> None:
        """The periodic call of the recording thread (:meth:`BagWriter.flush_due`)."""
        if self.writer is not None:
            self.writer.flush_due()

    def _record(self, batch: list[tuple[int, str, bytes]], now_ns: int | None) -> None:
        """Stamp and write messages in reception order: (received [ns, system clock], topic, CDR)."""
        stamper, out = self.stamper, []
        for received, topic, data in batch:
            try:
                if topic == topics.CLOCK:
                    out += stamper.clock(stamp_ns(data))
                    continue
                key = stamp_ns(data) if topic in self._keyed else None
                if topic == topics.STATE and self.state_label is None:  # the label, from the first message
                    self.state_label = multi_array_label(data)
                    if self.state_label:
                        self.set_custom_data({STATE_NAMES: self.state_label})
            except CdrError:  # not what the topic's type says: recorded as is, stamped by count
                key = None
            out += stamper.message(topic, data, received if now_ns is None else now_ns, key)
        if out:
            self._write(out)

    def _write(self, stamped: list[Stamped]) -> None:
        """Write stamped messages (in order); :attr:`done` once ``duration`` is covered."""
        writer = self.writer
        if writer is None:  # closed
            return
        counts = self.counts
        for topic, t_ns, data in stamped:
            if topic not in counts:  # the fault events, with their first message
                writer.add_topic(topic, topics.DIAGNOSTIC_STATUS)
                counts[topic] = 0
            writer.write_raw(topic, t_ns, data)
            counts[topic] += 1
        if self._first_ns is None:
            self._first_ns = stamped[0][1]
        if self.duration_ns and max(s[1] for s in stamped) - self._first_ns >= self.duration_ns:
            self.done = True

    def close(self, sources: Sequence[tuple[str, Source]], force_ns: int, now_ns: int | None = None) -> int:
        """Record what the sources still have (``now_ns`` as in :meth:`take`), stamp what waits
        for a ``/clock`` with ``force_ns``, finalise the bag (idempotent). The number of
        messages so stamped."""
        if self.writer is None:
            return 0
        self.take(sources, None, now_ns)
        forced = self.stamper.pending
        if forced:
            self._write(self.stamper.flush(force_ns=force_ns))
        self.writer.close()
        self.writer = None
        return forced
