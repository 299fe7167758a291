"""Writing bags: :class:`BagWriter`, the incremental writer of the evaluator's recorder and
of whole traces, on :class:`~epc_ros.io.mcap_storage.StorageWriter` (CRCs over every byte,
chunks written whole, metadata.yaml from the start and kept current, a thread syncing both
to the disk)."""

from __future__ import annotations

import shutil
import threading
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, cast

import numpy as np

from .. import topics
from .bag_meta import TYPESTORE, BagError, TopicInfo, bag_info, mcap_metadata, sync_info, type_hash, write_info
from .mcap_storage import StorageWriter

_Float64 = TYPESTORE.types[topics.FLOAT64]
_Float64MultiArray = TYPESTORE.types[topics.FLOAT64_MULTI_ARRAY]
_Layout = TYPESTORE.types["std_msgs/msg/MultiArrayLayout"]
_Dim = TYPESTORE.types["std_msgs/msg/MultiArrayDimension"]

FLUSH_PERIOD = 0.25
"""[s] a recorder's open chunk waits at most before it is written (``BagWriter.flush_due``):
a quarter of the one second a killed recorder may lose, the rest is margin for a late
recorder thread on a loaded machine."""
METADATA_PERIOD = 1.0
"""[s] between a recorder's rewrites of metadata.yaml (and syncs of the bag to the disk)."""


def float64_multi_array(values: Iterable[float], label: str = "") -> object:
    """A std_msgs/Float64MultiArray (rosbags type) with one dimension named ``label``."""
    data = np.asarray(list(values), dtype=np.float64)
    dim = _Dim(label=label, size=data.size, stride=data.size)
    return _Float64MultiArray(layout=_Layout(dim=[dim], data_offset=0), data=data)


class BagWriter:
    """Incremental rosbag2 MCAP writer for the EPC topics (the evaluator's recorder).

    Messages are scalars (Float64 topics) or sequences (Float64MultiArray topics), written
    in chunks of up to 1 MiB; ``close()`` finalises the bag (MCAP summary, metadata.yaml).
    metadata.yaml exists from the start. A recorder passes ``flush_period`` [s] and calls
    :meth:`flush_due` often: no message then waits longer than that in memory, metadata.yaml
    (counts, custom_data) is rewritten every :data:`METADATA_PERIOD` and a background thread
    syncs the bag to the disk as often; killed, the bag loses at most the messages of the
    last ``flush_period`` and :func:`~epc_ros.io.bag_recover.recover_bag` makes it readable
    again. ``compress``: zstd-compressed chunks (metadata.yaml says none, as for rosbag2's
    storage compression).
    """

    def __init__(self, path: str | Path, conditions: Mapping[str, str] | None = None,
                 *, overwrite: bool = False, compress: bool = False, flush_period: float | None = None) -> None:
        self.path = Path(path)
        if self.path.exists():
            if not overwrite:
                raise BagError(f"{self.path}: exists (refusing to overwrite)")
            shutil.rmtree(self.path)
        try:
            self.path.mkdir(parents=True)
            self._storage: StorageWriter | None = StorageWriter(
                self.path / f"{self.path.name}.mcap", compression="zstd" if compress else "")
        except OSError as exc:
            raise BagError(f"{self.path}: cannot create the bag: {exc.strerror or exc}") from None
        self._channels: dict[str, int] = {}
        self._described: list[TopicInfo] = []
        self._msgtypes: dict[str, str] = {}
        self._labels: dict[str, str] = {}
        self._schemas: dict[str, int] = {}
        self._custom: dict[str, str] = {str(k): str(v) for k, v in (conditions or {}).items()}
        self.count = 0
        self.flush_period = flush_period
        self._chunk_since: float | None = None
        self._meta_at = 0.0
        self._meta_dirty = False
        self._sync_stop = threading.Event()
        self._syncer: threading.Thread | None = None
        self.write_metadata()
        if flush_period is not None:
            self._syncer = threading.Thread(target=self._sync_loop, name="epc_bag_sync", daemon=True)
            self._syncer.start()

    def set_custom_data(self, key: str, value: str) -> None:
        """Set one ``custom_data`` entry (any thread; in metadata.yaml from the next rewrite)."""
        self._custom = {**self._custom, str(key): str(value)}
        self._meta_dirty = True

    def add_topic(self, topic: str, msgtype: str | None = None, label: str = "") -> None:
        """Declare ``topic`` (type from :data:`epc_ros.topics.TYPES` if not given)."""
        if topic in self._channels:
            return
        msgtype = msgtype or topics.TYPES.get(topic)
        if msgtype is None:
            raise BagError(f"{topic}: unknown message type")
        storage = self._live()
        digest = type_hash(msgtype)
        if msgtype not in self._schemas:
            msgdef, _ = TYPESTORE.generate_msgdef(msgtype, ros_version=2)
            self._schemas[msgtype] = storage.add_schema(msgtype, "ros2msg", msgdef.encode())
        self._channels[topic] = storage.add_channel(
            topic, self._schemas[msgtype], {"offered_qos_profiles": "[]", "topic_type_hash": digest})
        self._described.append((topic, msgtype, digest, "[]"))
        self._msgtypes[topic] = msgtype
        self._labels[topic] = label
        self._meta_dirty = True

    def write(self, topic: str, t_ns: int, value: float | Iterable[float]) -> None:
        """Append one message on ``topic`` at time ``t_ns`` [ns]."""
        if topic not in self._channels:
            self.add_topic(topic)
        msgtype = self._msgtypes[topic]
        msg: Any
        if msgtype == topics.FLOAT64:
            msg = _Float64(data=float(cast(float, value)))
        else:
            msg = float64_multi_array(cast(Iterable[float], value), self._labels.get(topic, ""))
        self.write_raw(topic, int(t_ns), TYPESTORE.serialize_cdr(msg, msgtype))

    def write_raw(self, topic: str, t_ns: int, data: bytes | memoryview) -> None:
        """Append one serialised message on a declared ``topic`` at time ``t_ns`` [ns]:
        CDR with its 4-byte encapsulation header, as rosbag2 stores it and an rclpy
        ``raw=True`` subscription delivers it (written as is, not decoded)."""
        try:
            channel = self._channels[topic]
        except KeyError:
            raise BagError(f"{topic}: not declared (add_topic first)") from None
        self._live().write(channel, t_ns, data)
        self.count += 1

    def write_rows(self, topic_names: Sequence[str], t_ns: np.ndarray, values: Sequence[np.ndarray]) -> None:
        """At each time ``t_ns[k]`` [ns] in turn, one message per declared topic: on
        ``topic_names[j]`` the value ``values[j][k]`` (a scalar, or a row for an array
        topic). The bag is byte for byte the one :meth:`write` called in that order writes."""
        if len(t_ns) == 0:
            return
        channels, payloads = [], []
        for topic, v in zip(topic_names, values):
            if topic not in self._channels:
                raise BagError(f"{topic}: not declared (add_topic first)")
            channels.append(self._channels[topic])
            payloads.append(self._cdr_rows(topic, np.asarray(v, dtype=np.float64)))
        self._live().write_rows(channels, t_ns, payloads)
        self.count += len(t_ns) * len(channels)

    def _cdr_rows(self, topic: str, values: np.ndarray) -> np.ndarray:
        """The CDR of one message per row of ``values`` (uint8 rows): the serialisation of
        the first with its float64 data replaced by each row's (same size, same alignment)."""
        data = values.reshape(len(values), -1).astype("<f8")
        msgtype = self._msgtypes[topic]
        if msgtype == topics.FLOAT64:
            first: Any = _Float64(data=float(data[0, 0]))
        else:
            first = float64_multi_array(data[0], self._labels.get(topic, ""))
        whole = bytes(TYPESTORE.serialize_cdr(first, msgtype))
        head = whole[:len(whole) - data[0].nbytes]
        rows = np.empty((len(data), len(head) + data[0].nbytes), np.uint8)
        rows[:, :len(head)] = np.frombuffer(head, np.uint8)
        rows[:, len(head):] = data.view(np.uint8)
        return rows

    def flush_due(self) -> None:
        """A recorder's periodic call: write the open chunk once it is ``flush_period`` old,
        rewrite metadata.yaml when it changed and :data:`METADATA_PERIOD` has passed."""
        storage, now = self._live(), time.monotonic()
        if storage.pending:
            if self._chunk_since is None:
                self._chunk_since = now
            if self.flush_period is not None and now - self._chunk_since >= self.flush_period:
                storage.flush()
                self._chunk_since = None
                self._meta_dirty = True
        else:
            self._chunk_since = None
        if self._meta_dirty and now - self._meta_at >= METADATA_PERIOD:
            self.write_metadata()

    def write_metadata(self, *, durable: bool = False) -> None:
        """Rewrite metadata.yaml (atomically) with what the MCAP file holds so far."""
        self._meta_dirty = False
        self._meta_at = time.monotonic()
        write_info(self.path, self._info(), durable=durable)

    def _info(self) -> dict:
        storage = self._live()
        counts = {t: storage.counts[c] for t, c in self._channels.items()}
        return bag_info(storage.path.name, self._described, counts, storage.start_ns, storage.end_ns, self._custom)

    def _sync_loop(self) -> None:
        """Background thread: sync the MCAP file and metadata.yaml to the disk every
        :data:`METADATA_PERIOD` (the recorder thread never waits for the disk)."""
        while not self._sync_stop.wait(METADATA_PERIOD):
            storage = self._storage
            if storage is None:
                return
            try:
                storage.sync()
                sync_info(self.path)
            except (OSError, ValueError):  # closed meanwhile
                return

    def _live(self) -> StorageWriter:
        if self._storage is None:
            raise BagError(f"{self.path}: bag already closed")
        return self._storage

    def close(self) -> None:
        """Finalise the bag (idempotent): the MCAP summary, then metadata.yaml, both synced."""
        if self._storage is None:
            return
        self._sync_stop.set()
        if self._syncer is not None:
            self._syncer.join()
        self._storage.flush()
        info = self._info()
        self._storage.close(mcap_metadata(info))
        self._storage = None
        write_info(self.path, info, durable=True)

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
