"""A rosbag2 bag's description: ``metadata.yaml`` (rosbag2 version 9), the copy rosbag2 keeps
inside the MCAP (``serialized_metadata``), the message types, and :class:`BagError`.

A bag is a directory holding :data:`METADATA_FILE` and one MCAP file. ``custom_data`` (string
values) holds the conditions it was made under: ``model``, the five disturbances and any
parameter override by its EPC_MODEL.md symbol (ROS_INTERFACE.md). metadata.yaml is replaced
whole (temporary file and rename), never written in place.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml
from rosbags.typesys import Stores, get_typestore

from .mcap_storage import StorageSummary

TYPESTORE = get_typestore(Stores.ROS2_KILTED)
"""The message types bags are written and decoded with."""
METADATA_FILE = "metadata.yaml"
ROSBAG2_METADATA = "rosbag2"
"""Name of the MCAP Metadata record holding ``serialized_metadata`` (as rosbag2 writes it)."""
_INFO = "rosbag2_bagfile_information"
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml: ~20x faster
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)

TopicInfo = tuple[str, str, str, str]
"""A topic as metadata.yaml lists it: (topic, type, type hash, offered QoS as YAML text)."""


class BagError(ValueError):
    """A bag that is missing, malformed, corrupted, incomplete or lacks the topics a tool needs."""


def type_hash(msgtype: str) -> str:
    """The RIHS01 type description hash of ``msgtype`` ("" for a type :data:`TYPESTORE` lacks)."""
    try:
        return TYPESTORE.hash_rihs01(msgtype)
    except Exception:  # a type this typestore does not know
        return ""


def _load(text: str) -> Any:
    return yaml.load(text, Loader=_LOADER)


def _dump(info: dict) -> str:
    return yaml.dump(info, Dumper=_DUMPER, sort_keys=False, width=1 << 16)


def bag_info(file_name: str, channels: Iterable[TopicInfo], counts: Mapping[str, int],
             start_ns: int, end_ns: int, custom_data: Mapping[str, str]) -> dict:
    """metadata.yaml's ``rosbag2_bagfile_information`` (rosbag2 version 9) of a one-file MCAP
    bag; ``start_ns``, ``end_ns`` [ns] its first and last message times."""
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


def mcap_metadata(info: dict) -> dict[str, dict[str, str]]:
    """The MCAP Metadata records of a bag described by ``info`` (:func:`bag_info`): rosbag2's copy."""
    return {ROSBAG2_METADATA: {"serialized_metadata": _dump(info)}}


def _temporary(path: Path) -> Path:
    return path.with_name(f".{path.name}.tmp")


def metadata_leftover(bag: Path) -> Path:
    """The temporary file :func:`write_info` leaves in ``bag`` when killed while writing."""
    return _temporary(bag / METADATA_FILE)


def write_info(bag: Path, info: dict, *, durable: bool) -> None:
    """Replace ``bag``'s metadata.yaml by ``info`` (:func:`bag_info`) through a temporary file
    and a rename (never half written); ``durable``: synced to the disk first, and the
    directory after."""
    path = bag / METADATA_FILE
    tmp = _temporary(path)
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(_dump({_INFO: info}))
        if durable:
            fh.flush()
            os.fsync(fh.fileno())
    os.replace(tmp, path)
    if durable:
        _sync(bag)


def sync_info(bag: Path) -> None:
    """Sync ``bag``'s metadata.yaml to the disk."""
    _sync(bag / METADATA_FILE)


def _sync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def load_info(path: Path) -> dict:
    """metadata.yaml's ``rosbag2_bagfile_information`` of the bag at ``path``."""
    if not path.is_dir():
        raise BagError(f"{path}: not a rosbag2 bag directory")
    try:
        info = _load((path / METADATA_FILE).read_text(encoding="utf-8"))[_INFO]
    except FileNotFoundError:
        raise BagError(f"{path}: not a rosbag2 bag directory (no metadata.yaml)") from None
    except (OSError, UnicodeDecodeError, KeyError, TypeError, yaml.YAMLError) as exc:
        raise BagError(f"{path}: not a rosbag2 bag (metadata.yaml: {type(exc).__name__}: {exc})") from None
    if not isinstance(info, dict):
        raise BagError(f"{path}: not a rosbag2 bag (metadata.yaml: {_INFO} is not a mapping)")
    return info


def checked_custom_data(info: Mapping, where: object) -> dict[str, str]:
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


def listed_topics(info: Mapping, where: object) -> dict[str, tuple[str, int]]:
    """(type, message count) by topic of a bag's metadata."""
    try:
        return {e["topic_metadata"]["name"]: (str(e["topic_metadata"]["type"]), int(e["message_count"]))
                for e in info["topics_with_message_count"]}
    except (KeyError, TypeError, ValueError) as exc:
        raise BagError(f"{where}: malformed topics_with_message_count ({type(exc).__name__}: {exc})") from None


def storage_file(path: Path, info: Mapping) -> Path:
    """The MCAP file of the bag at ``path`` that its metadata ``info`` names."""
    files = info.get("relative_file_paths")
    if info.get("storage_identifier") != "mcap":
        raise BagError(f"{path}: storage {info.get('storage_identifier')!r}: only MCAP bags are read")
    if not isinstance(files, list) or len(files) != 1 or not isinstance(files[0], str):
        raise BagError(f"{path}: relative_file_paths {files!r}: expected one MCAP file")
    return path / Path(files[0]).name


def serialized_info(summary: StorageSummary | object, where: object) -> dict | None:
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


def time_span(info: dict | None) -> tuple[int, int]:
    """First and last message times [ns] of a bag's metadata ((0, 0) if it has none)."""
    try:
        start = int(info["starting_time"]["nanoseconds_since_epoch"])  # type: ignore[index]
        return start, start + int(info["duration"]["nanoseconds"])  # type: ignore[index]
    except (KeyError, TypeError, ValueError):
        return 0, 0
