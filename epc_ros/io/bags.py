"""Traces to and from rosbag2 bags (metadata.yaml + MCAP, CDR std_msgs), via ``rosbags``.

A bag holds the EPC topics of :mod:`epc_ros.topics` and, in ``metadata.yaml``
``custom_data`` (string values), the conditions it was made under: ``model``, the five
disturbances and any parameter override by its EPC_MODEL.md symbol (ROS_INTERFACE.md).
"""

from __future__ import annotations

import shutil
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np
import yaml
from rosbags.rosbag2 import CompressionFormat, CompressionMode, Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from .. import topics
from ..trace import Trace

TYPESTORE = get_typestore(Stores.ROS2_KILTED)
_Float64 = TYPESTORE.types[topics.FLOAT64]
_Float64MultiArray = TYPESTORE.types[topics.FLOAT64_MULTI_ARRAY]
_Layout = TYPESTORE.types["std_msgs/msg/MultiArrayLayout"]
_Dim = TYPESTORE.types["std_msgs/msg/MultiArrayDimension"]

BAG_EPOCH_NS = 1_767_225_600 * 10**9
"""Start time of generated bags (2026-01-01T00:00:00Z): fixed, so regeneration is byte-stable
(the MCAP bytes repeat for the same bag directory name and the same rosbags/zstd versions)."""


class BagError(ValueError):
    """A bag that is missing, malformed or lacks the topics a tool needs."""


def float64_multi_array(values: Iterable[float], label: str = "") -> object:
    """A std_msgs/Float64MultiArray (rosbags type) with one dimension named ``label``."""
    data = np.asarray(list(values), dtype=np.float64)
    dim = _Dim(label=label, size=data.size, stride=data.size)
    return _Float64MultiArray(layout=_Layout(dim=[dim], data_offset=0), data=data)


class BagWriter:
    """Incremental rosbag2 MCAP writer for the EPC topics (the evaluator's recorder).

    Messages are scalars (Float64 topics) or sequences (Float64MultiArray topics);
    ``close()`` finalises the bag (MCAP summary and metadata.yaml); until then the bag
    directory is not a complete bag. ``compress``: zstd-compressed MCAP chunks (rosbag2's
    storage-level compression; every MCAP reader decodes them, metadata.yaml says none).
    """

    def __init__(self, path: str | Path, conditions: Mapping[str, str] | None = None,
                 *, overwrite: bool = False, compress: bool = False) -> None:
        self.path = Path(path)
        if self.path.exists():
            if not overwrite:
                raise BagError(f"{self.path}: exists (refusing to overwrite)")
            shutil.rmtree(self.path)
        self._writer: Writer | None = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        if compress:
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        self._writer.open()
        self._connections: dict[str, Any] = {}
        self._labels: dict[str, str] = {}
        self.count = 0
        for key, value in (conditions or {}).items():
            self._writer.set_custom_data(str(key), str(value))

    def _open(self) -> Writer:
        """The rosbags writer (BagError once closed)."""
        if self._writer is None:
            raise BagError(f"{self.path}: closed")
        return self._writer

    def set_custom_data(self, key: str, value: str) -> None:
        self._open().set_custom_data(str(key), str(value))

    def add_topic(self, topic: str, msgtype: str | None = None, label: str = "") -> None:
        """Declare ``topic`` (type from :data:`epc_ros.topics.TYPES` if not given)."""
        if topic in self._connections:
            return
        msgtype = msgtype or topics.TYPES.get(topic)
        if msgtype is None:
            raise BagError(f"{topic}: unknown message type")
        self._connections[topic] = self._open().add_connection(topic, msgtype, typestore=TYPESTORE)
        self._labels[topic] = label

    def write(self, topic: str, t_ns: int, value: float | Iterable[float]) -> None:
        """Append one message on ``topic`` at time ``t_ns`` [ns]."""
        if topic not in self._connections:
            self.add_topic(topic)
        conn = self._connections[topic]
        msg: Any
        if conn.msgtype == topics.FLOAT64:
            msg = _Float64(data=float(cast(float, value)))
        else:
            msg = float64_multi_array(cast(Iterable[float], value), self._labels.get(topic, ""))
        self.write_raw(topic, int(t_ns), TYPESTORE.serialize_cdr(msg, conn.msgtype))

    def write_raw(self, topic: str, t_ns: int, data: bytes | memoryview) -> None:
        """Append one serialised message on a declared ``topic`` at time ``t_ns`` [ns]:
        CDR with its 4-byte encapsulation header, as rosbag2 stores it and an rclpy
        ``raw=True`` subscription delivers it (written as is, not decoded)."""
        try:
            conn = self._connections[topic]
        except KeyError:
            raise BagError(f"{topic}: not declared (add_topic first)") from None
        self._open().write(conn, t_ns, data)
        self.count += 1

    def close(self) -> None:
        """Finalise the bag (idempotent)."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass(frozen=True)
class Bag:
    """A bag's messages by topic: times [ns] and values (scalars, or rows for arrays)."""

    path: Path
    times: dict[str, np.ndarray]
    values: dict[str, np.ndarray]
    labels: dict[str, str] = field(default_factory=dict)
    custom_data: dict[str, str] = field(default_factory=dict)

    def require(self, *names: str) -> None:
        missing = [n for n in names if n not in self.times or self.times[n].size == 0]
        if missing:
            raise BagError(f"{self.path}: no messages on {', '.join(missing)}")


def read_custom_data(path: str | Path) -> dict[str, str]:
    """``custom_data`` of a bag's metadata.yaml (empty if none)."""
    meta = Path(path) / "metadata.yaml"
    try:
        info = yaml.safe_load(meta.read_text())["rosbag2_bagfile_information"]
    except (OSError, KeyError, TypeError, yaml.YAMLError) as exc:
        raise BagError(f"{path}: not a rosbag2 bag ({exc})") from None
    return {str(k): str(v) for k, v in (info.get("custom_data") or {}).items()}


def read_bag(path: str | Path, only: Iterable[str] | None = None) -> Bag:
    """All (or ``only`` the given) topics of the bag at ``path``."""
    path = Path(path)
    if not (path / "metadata.yaml").is_file():
        raise BagError(f"{path}: not a rosbag2 bag directory (no metadata.yaml)")
    wanted = set(only) if only is not None else None
    times: dict[str, list[int]] = {}
    values: dict[str, list] = {}
    labels: dict[str, str] = {}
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
    except BagError:
        raise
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
        custom_data=read_custom_data(path),
    )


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
        duty_topics = list(topics.DUTY.values())
        t_ns = start_ns + np.round(trace.t * 1e9).astype(np.int64)
        for k in range(trace.t.size):
            tk = int(t_ns[k])
            for j, topic in enumerate(duty_topics):
                w.write(topic, tk, trace.duty[k, j])
            w.write(topics.P_CH, tk, trace.p_ch[k])
            w.write(topics.X_PST, tk, trace.x_pst[k])
            w.write(topics.STATE, tk, trace.states[k])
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
            k = np.searchsorted(bag.times[topic], base, side="right") - 1
            vals = bag.values[topic]
            duty[:, j] = np.where(k >= 0, vals[np.clip(k, 0, None)], 0.0)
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


def diff_bags(a: str | Path, b: str | Path, *, rtol: float = 1e-9, atol: float = 1e-12) -> list[str]:
    """Differences between two bags' decoded contents (empty if equivalent).

    Compares topics, message types, timestamps (exactly), values (within ``rtol``/``atol``,
    to allow for last-digit differences between numpy builds) and custom_data.
    """
    bag_a, bag_b = read_bag(a), read_bag(b)
    diffs: list[str] = []
    if set(bag_a.times) != set(bag_b.times):
        diffs.append(f"topics differ: {sorted(set(bag_a.times) ^ set(bag_b.times))}")
    for topic in sorted(set(bag_a.times) & set(bag_b.times)):
        ta, tb = bag_a.times[topic], bag_b.times[topic]
        if ta.shape != tb.shape or not np.array_equal(ta, tb):
            diffs.append(f"{topic}: timestamps differ ({ta.size} vs {tb.size} messages)")
            continue
        va, vb = bag_a.values[topic], bag_b.values[topic]
        if va.shape != vb.shape or not np.allclose(va, vb, rtol=rtol, atol=atol):
            diffs.append(f"{topic}: values differ")
        if bag_a.labels.get(topic) != bag_b.labels.get(topic):
            diffs.append(f"{topic}: layout labels differ")
    ca, cb = bag_a.custom_data, bag_b.custom_data
    for key in sorted(set(ca) | set(cb)):
        if ca.get(key) != cb.get(key):
            diffs.append(f"custom_data {key}: {ca.get(key)!r} vs {cb.get(key)!r}")
    return diffs
