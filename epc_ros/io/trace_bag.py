"""Traces as bags: duty cycles, p_ch, x_pst and the full state per sample (:mod:`epc_ros.topics`),
the conditions in ``custom_data``; and the trace a recorded bag holds."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from .. import topics
from ..timebase import hold
from ..trace import Trace
from .bag_meta import BagError
from .bag_read import Bag, read_bag
from .bag_writer import BagWriter

BAG_EPOCH_NS = 1_767_225_600 * 10**9
"""Start time of generated bags (2026-01-01T00:00:00Z): fixed, so regeneration is byte-stable
(the MCAP bytes repeat for the same bag directory name and the same zstandard version)."""
ROWS_PER_BATCH = 10_000
"""Samples of a trace packed into messages at once by :func:`write_trace_bag` (bounds its memory)."""


def write_trace_bag(path: str | Path, trace: Trace, *, start_ns: int = BAG_EPOCH_NS,
                    overwrite: bool = False, extra: Mapping[str, str] | None = None,
                    compress: bool = True) -> Path:
    """Write ``trace`` as a bag: duty cycles, p_ch, x_pst and the full state per sample.

    At each sample time the four duty cycles come first (the inputs in force), then the
    outputs. ``custom_data`` gets ``trace.conditions``, ``state_names`` and ``extra``
    (e.g. ``manoeuvre``). Chunks are zstd-compressed unless ``compress=False``.
    """
    conditions = {**trace.conditions, "state_names": ",".join(trace.state_names), **(extra or {})}
    with BagWriter(path, conditions, overwrite=overwrite, compress=compress) as w:
        for topic in (*topics.DUTY.values(), topics.P_CH, topics.X_PST):
            w.add_topic(topic)
        w.add_topic(topics.STATE, label=",".join(trace.state_names))
        names = [*topics.DUTY.values(), topics.P_CH, topics.X_PST, topics.STATE]
        t_ns = start_ns + np.round(trace.t * 1e9).astype(np.int64)
        for a in range(0, trace.t.size, ROWS_PER_BATCH):
            b = a + ROWS_PER_BATCH
            w.write_rows(names, t_ns[a:b], [*trace.duty[a:b].T, trace.p_ch[a:b], trace.x_pst[a:b], trace.states[a:b]])
    return Path(path)


def first_duty_ns(bag: Bag) -> int:
    """Time [ns] of the first duty-cycle message (the alignment point of epc-eval)."""
    starts = [bag.times[t][0] for t in topics.DUTY.values() if t in bag.times and bag.times[t].size]
    if not starts:
        raise BagError(f"{bag.path}: no duty-cycle messages to align on")
    return int(min(starts))


def trace_from_bag(path: str | Path, *, align: str = "duty") -> Trace:
    """The trace in a bag, time 0 at the first duty-cycle message (``align="duty"``) or
    at the first output message (``align="start"``).

    The time base is that of the ``/epc/p_ch`` messages inside the span of the
    ``/epc/x_pst`` messages; x_pst is taken at the same timestamps when it has them (the
    plant publishes both every step) and linearly interpolated otherwise (a recorder that
    stamps messages on receipt). The duty cycles are zero-order held onto that base; the
    state is included when ``/epc/state`` has messages at exactly those times.
    """
    if align not in ("duty", "start"):
        raise ValueError(f"align must be 'duty' or 'start', got {align!r}")
    bag = read_bag(path)
    bag.require(topics.P_CH, topics.X_PST)
    t_p, t_x = bag.times[topics.P_CH], bag.times[topics.X_PST]
    p_all, x_all = bag.values[topics.P_CH], bag.values[topics.X_PST]
    keep = (t_p >= t_x[0]) & (t_p <= t_x[-1])
    base = t_p[keep]
    if base.size < 2:
        raise BagError(f"{bag.path}: /epc/p_ch and /epc/x_pst overlap in fewer than two samples")
    if np.array_equal(base, t_x):
        x_pst = x_all
    else:
        x_pst = np.interp((base - base[0]).astype(float), (t_x - base[0]).astype(float), x_all)
    t0 = first_duty_ns(bag) if align == "duty" else int(base[0])
    t = (base - t0) * 1e-9
    duty = np.zeros((base.size, 4))
    for j, topic in enumerate(topics.DUTY.values()):
        if topic in bag.times:
            duty[:, j] = hold(bag.times[topic], bag.values[topic], base)
    names: tuple[str, ...] = ()
    states = np.zeros((base.size, 0))
    if topics.STATE in bag.times:
        _, _, i_s = np.intersect1d(base, bag.times[topics.STATE], return_indices=True)
        if i_s.size == base.size:
            states = bag.values[topics.STATE][i_s]
            label = bag.labels.get(topics.STATE) or bag.custom_data.get("state_names", "")
            names = tuple(label.split(",")) if label else tuple(f"x{k}" for k in range(states.shape[1]))
    return Trace(
        t=t,
        p_ch=p_all[keep],
        x_pst=x_pst,
        duty=duty,
        states=states,
        state_names=names,
        model=bag.custom_data.get("model", ""),
        conditions=dict(bag.custom_data),
    )


def setpoint_from_bag(path: str | Path) -> tuple[np.ndarray, np.ndarray] | None:
    """The bag's ``/epc/x_ref`` messages as (t [s], x_ref [m]) on :func:`trace_from_bag`'s
    time base (t = 0 at the first duty-cycle message); None if it has none."""
    bag = read_bag(path, only=(topics.X_REF, *topics.DUTY.values()))
    if topics.X_REF not in bag.times or bag.times[topics.X_REF].size == 0:
        return None
    return (bag.times[topics.X_REF] - first_duty_ns(bag)) * 1e-9, bag.values[topics.X_REF]
