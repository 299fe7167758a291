"""Traces to and from rosbag2 bags (metadata.yaml + one MCAP file, CDR std_msgs).

A bag holds the EPC topics of :mod:`epc_ros.topics` and, in ``metadata.yaml``
``custom_data`` (string values), the conditions it was made under: ``model``, the five
disturbances and any parameter override by its EPC_MODEL.md symbol (ROS_INTERFACE.md).

Written by :class:`BagWriter` on :class:`~epc_ros.io.mcap_storage.StorageWriter` (CRCs
over every byte, chunks written whole, metadata.yaml from the start and kept current);
read with ``rosbags`` after :func:`check_bag` has verified the MCAP's CRCs and that
metadata.yaml agrees with the MCAP; :func:`recover_bag` rebuilds a bag whose writer died.
"""

from __future__ import annotations

import os
import shutil
import threading
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np
import yaml
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from .. import topics
from ..timebase import hold
from ..trace import Trace
from .mcap_storage import IncompleteError, NotMcapError, StorageError, StorageSummary, StorageWriter, check, salvage

TYPESTORE = get_typestore(Stores.ROS2_KILTED)
_Float64 = TYPESTORE.types[topics.FLOAT64]
_Float64MultiArray = TYPESTORE.types[topics.FLOAT64_MULTI_ARRAY]
_Layout = TYPESTORE.types["std_msgs/msg/MultiArrayLayout"]
_Dim = TYPESTORE.types["std_msgs/msg/MultiArrayDimension"]

BAG_EPOCH_NS = 1_767_225_600 * 10**9
"""Start time of generated bags (2026-01-01T00:00:00Z): fixed, so regeneration is byte-stable
(the MCAP bytes repeat for the same bag directory name and the same zstandard version)."""
FLUSH_PERIOD = 0.25
"""[s] a recorder's open chunk waits at most before it is written (``BagWriter.flush_due``):
a quarter of the one second a killed recorder may lose, the rest is margin for a late
recorder thread on a loaded machine."""
METADATA_PERIOD = 1.0
"""[s] between a recorder's rewrites of metadata.yaml (and syncs of the bag to the disk)."""
ROSBAG2_METADATA = "rosbag2"
"""Name of the MCAP Metadata record holding ``serialized_metadata`` (as rosbag2 writes it)."""
_INFO = "rosbag2_bagfile_information"


class BagError(ValueError):
    """A bag that is missing, malformed, corrupted, incomplete or lacks the topics a tool needs."""


def float64_multi_array(values: Iterable[float], label: str = "") -> object:
    """A std_msgs/Float64MultiArray (rosbags type) with one dimension named ``label``."""
    data = np.asarray(list(values), dtype=np.float64)
    dim = _Dim(label=label, size=data.size, stride=data.size)
    return _Float64MultiArray(layout=_Layout(dim=[dim], data_offset=0), data=data)


def _type_hash(msgtype: str) -> str:
    try:
        return TYPESTORE.hash_rihs01(msgtype)
    except Exception:  # a type this typestore does not know
        return ""


def bag_info(file_name: str, channels: Iterable[tuple[str, str, str, str]], counts: Mapping[str, int],
             start_ns: int, end_ns: int, custom_data: Mapping[str, str]) -> dict:
    """metadata.yaml's ``rosbag2_bagfile_information`` (rosbag2 version 9) of a one-file MCAP
    bag; ``channels``: (topic, type, type hash, offered QoS as YAML text)."""
    n = sum(counts.values())
    start, duration = (start_ns, end_ns - start_ns) if n else (0, 0)
    entries = []
    for topic, msgtype, digest, qos in channels:
        try:
            qos_value = _load(qos) if qos else []
        except yaml.YAMLError:
            qos_value = qos
        entries.append({"topic_metadata": {"name": topic, "type": msgtype, "serialization_format": "cdr",
                                           "offered_qos_profiles": qos_value, "type_description_hash": digest},
                        "message_count": int(counts.get(topic, 0))})
    return {
        "version": 9, "storage_identifier": "mcap", "relative_file_paths": [file_name],
        "duration": {"nanoseconds": duration}, "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": n, "topics_with_message_count": entries,
        "compression_format": "", "compression_mode": "",
        "files": [{"path": file_name, "starting_time": {"nanoseconds_since_epoch": start},
                   "duration": {"nanoseconds": duration}, "message_count": n}],
        "custom_data": dict(custom_data), "ros_distro": "epc_ros",
    }


_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml: ~20x faster
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def _load(text: str) -> Any:
    return yaml.load(text, Loader=_LOADER)


def _dump(info: dict) -> str:
    return yaml.dump(info, Dumper=_DUMPER, sort_keys=False, width=1 << 16)


def _replace(path: Path, text: str, *, durable: bool) -> None:
    """Write ``text`` to ``path`` through a temporary file and a rename (never half written);
    ``durable``: synced to the disk first, and the directory after."""
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        if durable:
            fh.flush()
            os.fsync(fh.fileno())
    os.replace(tmp, path)
    if durable:
        _sync_dir(path.parent)


def _sync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class BagWriter:
    """Incremental rosbag2 MCAP writer for the EPC topics (the evaluator's recorder).

    Messages are scalars (Float64 topics) or sequences (Float64MultiArray topics), written
    in chunks of up to 1 MiB; ``close()`` finalises the bag (MCAP summary, metadata.yaml).
    metadata.yaml exists from the start. A recorder passes ``flush_period`` [s] and calls
    :meth:`flush_due` often: no message then waits longer than that in memory, metadata.yaml
    (counts, custom_data) is rewritten every :data:`METADATA_PERIOD` and a background thread
    syncs the bag to the disk as often; killed, the bag loses at most the messages of the
    last ``flush_period`` and :func:`recover_bag` makes it readable again. ``compress``:
    zstd-compressed chunks (metadata.yaml says none, as for rosbag2's storage compression).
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
        self._described: list[tuple[str, str, str, str]] = []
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
        digest = _type_hash(msgtype)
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
        _replace(self.path / "metadata.yaml", _dump({_INFO: self._info()}), durable=durable)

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
                fd = os.open(self.path / "metadata.yaml", os.O_RDONLY)
                try:
                    os.fsync(fd)
                finally:
                    os.close(fd)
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
        self._storage.close({ROSBAG2_METADATA: {"serialized_metadata": _dump(info)}})
        self._storage = None
        _replace(self.path / "metadata.yaml", _dump({_INFO: info}), durable=True)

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


def _load_info(path: Path) -> dict:
    """metadata.yaml's ``rosbag2_bagfile_information`` of the bag at ``path``."""
    if not path.is_dir():
        raise BagError(f"{path}: not a rosbag2 bag directory")
    try:
        info = _load((path / "metadata.yaml").read_text(encoding="utf-8"))[_INFO]
    except FileNotFoundError:
        raise BagError(f"{path}: not a rosbag2 bag directory (no metadata.yaml)") from None
    except (OSError, UnicodeDecodeError, KeyError, TypeError, yaml.YAMLError) as exc:
        raise BagError(f"{path}: not a rosbag2 bag (metadata.yaml: {type(exc).__name__}: {exc})") from None
    if not isinstance(info, dict):
        raise BagError(f"{path}: not a rosbag2 bag (metadata.yaml: {_INFO} is not a mapping)")
    return info


def _custom_data(info: Mapping, where: object) -> dict[str, str]:
    """``custom_data`` of a bag's metadata, checked: a mapping of strings to strings."""
    custom = info.get("custom_data")
    if custom is None:
        return {}
    if not isinstance(custom, dict):
        raise BagError(f"{where}: custom_data is a {type(custom).__name__}, expected a mapping of strings")
    for key, value in custom.items():
        if not isinstance(key, str) or not isinstance(value, str):
            raise BagError(f"{where}: custom_data {key!r}: {type(value).__name__} value, expected a string")
    return dict(custom)


def _topics(info: Mapping, where: object) -> dict[str, tuple[str, int]]:
    """(type, message count) by topic of a bag's metadata."""
    try:
        return {e["topic_metadata"]["name"]: (str(e["topic_metadata"]["type"]), int(e["message_count"]))
                for e in info["topics_with_message_count"]}
    except (KeyError, TypeError, ValueError) as exc:
        raise BagError(f"{where}: malformed topics_with_message_count ({type(exc).__name__}: {exc})") from None


def _storage_file(path: Path, info: Mapping) -> Path:
    files = info.get("relative_file_paths")
    if info.get("storage_identifier") != "mcap":
        raise BagError(f"{path}: storage {info.get('storage_identifier')!r}: only MCAP bags are read")
    if not isinstance(files, list) or len(files) != 1 or not isinstance(files[0], str):
        raise BagError(f"{path}: relative_file_paths {files!r}: expected one MCAP file")
    return path / Path(files[0]).name


def _serialized_info(summary: StorageSummary | object, where: object) -> dict | None:
    """The bag information rosbag2 stores inside the MCAP (None if it has none)."""
    text = getattr(summary, "metadata", {}).get(ROSBAG2_METADATA, {}).get("serialized_metadata")
    if text is None:
        return None
    try:
        info = _load(text)
    except yaml.YAMLError as exc:
        raise BagError(f"{where}: malformed serialized_metadata ({exc})") from None
    info = info.get(_INFO, info) if isinstance(info, dict) else info
    if not isinstance(info, dict):
        raise BagError(f"{where}: malformed serialized_metadata (not a mapping)")
    return info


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
    info = _load_info(path)
    custom = _custom_data(info, path / "metadata.yaml")
    listed = _topics(info, path / "metadata.yaml")
    counts = {topic: n for topic, (_, n) in listed.items()}
    storage = _storage_file(path, info)
    try:
        summary = check(storage)
    except StorageError as exc:
        raise BagError(str(exc)) from None
    inner = _serialized_info(summary, storage)
    if inner is not None and _custom_data(inner, storage) != custom:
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


@dataclass(frozen=True)
class Recovery:
    """What :func:`recover_bag` did."""

    path: Path
    messages: int
    """Messages in the bag afterwards."""
    changed: bool
    """False: the bag was intact and was left as it was."""
    torn: int = 0
    """Messages dropped with a last chunk cut short (no CRC to check them by)."""
    bad_chunks: int = 0
    """Chunks dropped because they failed their CRC."""
    skipped: int = 0
    """Bytes skipped as garbage (to the next chunk whose CRC holds)."""

    def __str__(self) -> str:
        if not self.changed:
            return f"{self.path}: intact, {self.messages} messages (unchanged)"
        extra = "".join((f"; dropped {self.torn} of a last chunk cut short (no CRC to check them by)"
                         if self.torn else "", f"; dropped {self.bad_chunks} chunks failing their CRC"
                         if self.bad_chunks else "", f"; skipped {self.skipped} bytes of garbage"
                         if self.skipped else ""))
        return f"{self.path}: recovered, kept {self.messages} messages{extra}"


def recover_bag(path: str | Path) -> Recovery:
    """Rebuild, in place, the bag at ``path`` left by a writer that died (SIGKILL, power
    loss): every message of its MCAP file under a CRC that holds goes into a new, complete
    MCAP file (written beside it, synced, then renamed over it), and metadata.yaml gets the
    counts and the recorder's ``custom_data``. An intact bag is left unchanged (but for a
    temporary file a killed recorder left, removed); a complete MCAP whose metadata.yaml
    disagrees gets a new metadata.yaml. Running it again after it was itself interrupted
    finishes the job. BagError if ``path`` is not a bag."""
    path = Path(path)
    if not path.is_dir():
        raise BagError(f"{path}: not a bag directory")
    try:
        info: dict | None = _load_info(path)
    except BagError:
        info = None
    try:
        storage = _storage_file(path, info) if info is not None else None
    except BagError:
        storage = None
    if storage is None or not storage.is_file():
        found = sorted(path.glob("*.mcap"))
        if len(found) != 1:
            raise BagError(f"{path}: not a bag (no metadata.yaml naming an MCAP file, and "
                           f"{len(found)} .mcap files)")
        storage = found[0]
    try:
        yaml_custom = _custom_data(info, path) if info is not None else None
    except BagError:
        yaml_custom = None
    try:
        summary = check(storage)
    except IncompleteError:
        summary = None
    except NotMcapError as exc:
        raise BagError(f"{path}: not a bag ({exc})") from None
    except StorageError:  # corrupted: rebuilt from what passes its CRC
        summary = None
    leftover = path / ".metadata.yaml.tmp"  # a recorder killed while rewriting metadata.yaml
    tidied = leftover.is_file()
    leftover.unlink(missing_ok=True)
    if summary is not None:
        try:
            checked = check_bag(path)
        except BagError:
            pass
        else:
            return Recovery(path, sum(checked.counts.values()), changed=tidied)
        inner = _serialized_info(summary, storage)
        custom = _custom_data(inner, storage) if inner is not None else (yaml_custom or {})
        counts = summary.topic_counts() or {}
        channels = [(c.topic, summary.schemas[c.schema_id].name if c.schema_id in summary.schemas else "",
                     c.metadata.get("topic_type_hash", ""), c.metadata.get("offered_qos_profiles", "[]"))
                    for c in summary.channels.values()]
        start, end = _time_span(inner)
        _replace(path / "metadata.yaml", _dump({_INFO: bag_info(storage.name, channels, counts, start, end, custom)}),
                 durable=True)
        return Recovery(path, sum(counts.values()), changed=True)
    return _rebuild(path, storage, yaml_custom)


def _time_span(info: dict | None) -> tuple[int, int]:
    try:
        start = int(info["starting_time"]["nanoseconds_since_epoch"])  # type: ignore[index]
        return start, start + int(info["duration"]["nanoseconds"])  # type: ignore[index]
    except (KeyError, TypeError, ValueError):
        return 0, 0


def _rebuild(path: Path, storage: Path, yaml_custom: dict[str, str] | None) -> Recovery:
    """Write every message of ``storage`` that a CRC vouches for into a complete MCAP file
    beside it, then rename it over ``storage`` and rewrite metadata.yaml."""
    try:
        found = salvage(storage)
    except StorageError as exc:
        raise BagError(f"{path}: not a bag ({exc})") from None
    inner = _serialized_info(found, storage) if ROSBAG2_METADATA in found.metadata else None
    custom = _custom_data(inner, storage) if inner is not None else (yaml_custom or {})
    tmp = storage.with_name(f".{storage.name}.recover")
    tmp.unlink(missing_ok=True)
    writer = StorageWriter(tmp, library="epc_ros epc-bag-recover")
    schema_ids = {sid: writer.add_schema(s.name, s.encoding, s.data) for sid, s in sorted(found.schemas.items())}
    channel_ids: dict[int, int] = {}
    channels = []
    for cid, c in sorted(found.channels.items()):
        channel_ids[cid] = writer.add_channel(c.topic, schema_ids.get(c.schema_id, 0), c.metadata, c.message_encoding)
        msgtype = found.schemas[c.schema_id].name if c.schema_id in found.schemas else ""
        channels.append((c.topic, msgtype, c.metadata.get("topic_type_hash") or _type_hash(msgtype),
                         c.metadata.get("offered_qos_profiles", "[]")))
    counts = dict.fromkeys((c.topic for c in found.channels.values()), 0)
    for cid, t_ns, data in found.messages:
        writer.write(channel_ids[cid], t_ns, data)
        counts[found.channels[cid].topic] += 1
    writer.flush()
    info = bag_info(storage.name, channels, counts, writer.start_ns, writer.end_ns, custom)
    writer.close({ROSBAG2_METADATA: {"serialized_metadata": _dump(info)}})
    os.replace(tmp, storage)
    _replace(path / "metadata.yaml", _dump({_INFO: info}), durable=True)
    return Recovery(path, len(found.messages), changed=True, torn=found.torn, bad_chunks=found.bad_chunks,
                    skipped=found.skipped)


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
        if topic in bag_a.events or topic in bag_b.events:
            if bag_a.events.get(topic) != bag_b.events.get(topic):
                diffs.append(f"{topic}: values differ")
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
