"""Recovering bags: :func:`recover_bag` rebuilds, in place, a bag whose writer died."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from .bag_meta import (
    ROSBAG2_METADATA,
    BagError,
    bag_info,
    checked_custom_data,
    load_info,
    mcap_metadata,
    metadata_leftover,
    serialized_info,
    storage_file,
    time_span,
    type_hash,
    write_info,
)
from .bag_read import check_bag
from .mcap_storage import IncompleteError, NotMcapError, StorageError, StorageWriter, check, salvage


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
        info: dict | None = load_info(path)
    except BagError:
        info = None
    try:
        storage = storage_file(path, info) if info is not None else None
    except BagError:
        storage = None
    if storage is None or not storage.is_file():
        found = sorted(path.glob("*.mcap"))
        if len(found) != 1:
            raise BagError(f"{path}: not a bag (no metadata.yaml naming an MCAP file, and "
                           f"{len(found)} .mcap files)")
        storage = found[0]
    try:
        yaml_custom = checked_custom_data(info, path) if info is not None else None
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
    leftover = metadata_leftover(path)  # a recorder killed while rewriting metadata.yaml
    tidied = leftover.is_file()
    leftover.unlink(missing_ok=True)
    if summary is not None:
        try:
            checked = check_bag(path)
        except BagError:
            pass
        else:
            return Recovery(path, sum(checked.counts.values()), changed=tidied)
        inner = serialized_info(summary, storage)
        custom = checked_custom_data(inner, storage) if inner is not None else (yaml_custom or {})
        counts = summary.topic_counts() or {}
        channels = [(c.topic, summary.schemas[c.schema_id].name if c.schema_id in summary.schemas else "",
                     c.metadata.get("topic_type_hash", ""), c.metadata.get("offered_qos_profiles", "[]"))
                    for c in summary.channels.values()]
        start, end = time_span(inner)
        write_info(path, bag_info(storage.name, channels, counts, start, end, custom), durable=True)
        return Recovery(path, sum(counts.values()), changed=True)
    return _rebuild(path, storage, yaml_custom)


def _rebuild(path: Path, storage: Path, yaml_custom: dict[str, str] | None) -> Recovery:
    """Write every message of ``storage`` that a CRC vouches for into a complete MCAP file
    beside it, then rename it over ``storage`` and rewrite metadata.yaml."""
    try:
        found = salvage(storage)
    except StorageError as exc:
        raise BagError(f"{path}: not a bag ({exc})") from None
    inner = serialized_info(found, storage) if ROSBAG2_METADATA in found.metadata else None
    custom = checked_custom_data(inner, storage) if inner is not None else (yaml_custom or {})
    tmp = storage.with_name(f".{storage.name}.recover")
    tmp.unlink(missing_ok=True)
    writer = StorageWriter(tmp, library="epc_ros epc-bag-recover")
    schema_ids = {sid: writer.add_schema(s.name, s.encoding, s.data) for sid, s in sorted(found.schemas.items())}
    channel_ids: dict[int, int] = {}
    channels = []
    for cid, c in sorted(found.channels.items()):
        channel_ids[cid] = writer.add_channel(c.topic, schema_ids.get(c.schema_id, 0), c.metadata, c.message_encoding)
        msgtype = found.schemas[c.schema_id].name if c.schema_id in found.schemas else ""
        channels.append((c.topic, msgtype, c.metadata.get("topic_type_hash") or type_hash(msgtype),
                         c.metadata.get("offered_qos_profiles", "[]")))
    counts = dict.fromkeys((c.topic for c in found.channels.values()), 0)
    for cid, t_ns, data in found.messages:
        writer.write(channel_ids[cid], t_ns, data)
        counts[found.channels[cid].topic] += 1
    writer.flush()
    info = bag_info(storage.name, channels, counts, writer.start_ns, writer.end_ns, custom)
    writer.close(mcap_metadata(info))
    os.replace(tmp, storage)
    write_info(path, info, durable=True)
    return Recovery(path, len(found.messages), changed=True, torn=found.torn, bad_chunks=found.bad_chunks,
                    skipped=found.skipped)
