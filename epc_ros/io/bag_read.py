"""Reading bags: :func:`check_bag` verifies the MCAP's CRCs and that metadata.yaml agrees
with the MCAP, then :func:`read_bag` decodes the messages with ``rosbags``."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.rosbag2 import Reader

from .. import topics
from .bag_meta import (
    METADATA_FILE,
    TYPESTORE,
    BagError,
    checked_custom_data,
    listed_topics,
    load_info,
    serialized_info,
    storage_file,
)
from .mcap_storage import StorageError, check


@dataclass(frozen=True)
class Bag:
    """A bag's messages by topic: times [ns] and values (scalars, or rows for arrays)."""

    path: Path
    times: dict[str, np.ndarray]
    values: dict[str, np.ndarray]
    labels: dict[str, str] = field(default_factory=dict)
    custom_data: dict[str, str] = field(default_factory=dict)
    stamps: dict[str, np.ndarray] = field(default_factory=dict)
    """``header.stamp`` [ns] of the stamped topics (``/epc/joint_states``: values x_pst, and
    ``/epc/chamber_pressure``: values p_ch), the plant's step times."""
    events: dict[str, list[dict[str, str]]] = field(default_factory=dict)
    """The ``values`` (key: value) of each DiagnosticStatus message (``/epc/fault_events``:
    id, kind, target, state, t_command, t_step and the fault's parameters), instead of values."""

    def require(self, *names: str) -> None:
        missing = [n for n in names if n not in self.times or self.times[n].size == 0]
        if missing:
            raise BagError(f"{self.path}: no messages on {', '.join(missing)}")


@dataclass(frozen=True)
class CheckedBag:
    """A bag whose MCAP passed its CRC checks and whose metadata.yaml agrees with it."""

    path: Path
    storage: Path
    custom_data: dict[str, str]
    counts: dict[str, int]
    """Messages per topic (metadata.yaml, equal to the MCAP's statistics where it has them)."""
    checked: str
    """The CRCs checked (``data, summary``; ``none`` for a file written without)."""


def check_bag(path: str | Path) -> CheckedBag:
    """Verify the bag at ``path``: metadata.yaml well-formed (``custom_data`` strings), the
    MCAP complete with its CRCs right, and metadata.yaml's custom_data and message counts
    equal to the MCAP's (statistics, and the ``serialized_metadata`` rosbag2 stores in it).
    BagError naming the path and what is wrong."""
    path = Path(path)
    info = load_info(path)
    custom = checked_custom_data(info, path / METADATA_FILE)
    listed = listed_topics(info, path / METADATA_FILE)
    counts = {topic: n for topic, (_, n) in listed.items()}
    storage = storage_file(path, info)
    try:
        summary = check(storage)
    except StorageError as exc:
        raise BagError(str(exc)) from None
    inner = serialized_info(summary, storage)
    if inner is not None and checked_custom_data(inner, storage) != custom:
        raise BagError(f"{path}: metadata.yaml custom_data differs from the MCAP's copy (corrupted metadata.yaml)")
    types = {c.topic: summary.schemas[c.schema_id].name if c.schema_id in summary.schemas else ""
             for c in summary.channels.values()}
    if types and types != {topic: t for topic, (t, _) in listed.items()}:
        raise BagError(f"{path}: metadata.yaml topics or types differ from the MCAP's channels "
                       "(corrupted metadata.yaml)")
    held = summary.topic_counts()
    if held is not None:
        for topic in sorted(set(held) | set(counts)):
            if held.get(topic, 0) != counts.get(topic, 0):
                raise BagError(f"{path}: metadata.yaml counts {counts.get(topic, 0)} messages on {topic}, the MCAP "
                               f"{held.get(topic, 0)} (not finalised or corrupted; epc-bag-recover rebuilds it)")
    return CheckedBag(path, storage, custom, counts, summary.checked)


def read_custom_data(path: str | Path) -> dict[str, str]:
    """``custom_data`` of a verified bag (:func:`check_bag`; empty if none)."""
    return check_bag(path).custom_data


def read_bag(path: str | Path, only: Iterable[str] | None = None) -> Bag:
    """All (or ``only`` the given) topics of the bag at ``path``, once :func:`check_bag`
    has verified it."""
    checked = check_bag(path)
    path = checked.path
    wanted = set(only) if only is not None else None
    times: dict[str, list[int]] = {}
    values: dict[str, list] = {}
    labels: dict[str, str] = {}
    stamps: dict[str, list[int]] = {}
    events: dict[str, list[dict[str, str]]] = {}
    try:
        with Reader(path) as reader:
            conns = [c for c in reader.connections if wanted is None or c.topic in wanted]
            for conn, t_ns, raw in reader.messages(connections=conns):
                msg: Any = TYPESTORE.deserialize_cdr(raw, conn.msgtype)
                times.setdefault(conn.topic, []).append(t_ns)
                if conn.msgtype == topics.FLOAT64:
                    values.setdefault(conn.topic, []).append(float(msg.data))
                elif conn.msgtype == topics.FLOAT64_MULTI_ARRAY:
                    values.setdefault(conn.topic, []).append(np.asarray(msg.data, dtype=float))
                    if msg.layout.dim:
                        labels[conn.topic] = msg.layout.dim[0].label
                elif conn.msgtype in topics.STAMPED:
                    stamps.setdefault(conn.topic, []).append(msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
                    value = msg.fluid_pressure if conn.msgtype == topics.FLUID_PRESSURE else msg.position[0]
                    values.setdefault(conn.topic, []).append(float(value))
                elif conn.msgtype == topics.DIAGNOSTIC_STATUS:
                    events.setdefault(conn.topic, []).append({kv.key: kv.value for kv in msg.values})
    except Exception as exc:  # rosbags raises several reader errors
        raise BagError(f"{path}: cannot read bag: {exc}") from None
    out_v: dict[str, np.ndarray] = {}
    for topic, vals in values.items():
        out_v[topic] = np.vstack(vals) if isinstance(vals[0], np.ndarray) else np.asarray(vals)
    return Bag(
        path=path,
        times={k: np.asarray(v, dtype=np.int64) for k, v in times.items()},
        values=out_v,
        labels=labels,
        custom_data=checked.custom_data,
        stamps={k: np.asarray(v, dtype=np.int64) for k, v in stamps.items()},
        events=events,
    )


def fault_events(path: str | Path) -> list[dict[str, str]]:
    """The ``/epc/fault_events`` recorded in the bag at ``path``, in order (empty if none)."""
    return read_bag(path, only=(topics.FAULT_EVENTS,)).events.get(topics.FAULT_EVENTS, [])
