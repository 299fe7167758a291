"""The MCAP file of a rosbag2 bag (profile ``ros2``): a crash-safe writer, an integrity
check and a salvage scan (record layouts of the MCAP specification, ``mcap.records``).

Written layout: magic, Header; each Schema and Channel at top level as soon as declared,
and again inside the next Chunk (under its CRC: a salvage trusts those copies); Chunks,
each written in one ``write`` with its MessageIndex records right after it; at close the
``rosbag2`` Metadata record (``serialized_metadata``, as rosbag2 writes it), DataEnd with
the CRC-32 of every byte before it, the summary (schemas, channels, statistics, chunk
indexes, metadata index, summary offsets) and the Footer with the summary's CRC-32. Every
byte is thus under a CRC, and every chunk under its own. The file is unbuffered: what
:meth:`StorageWriter.flush` wrote is in the OS when the process dies, so a file cut short
holds whole chunks up to the last flush (and maybe part of the next): :func:`salvage` reads
back those whose CRC holds. Only the message and message index records are packed here (the
recorder's hot path); every other record is ``mcap.records``'.
"""

from __future__ import annotations

import mmap
import os
import struct
import zlib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import Any

import numpy as np
import zstandard
from mcap.data_stream import ReadDataStream, RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)

MAGIC = b"\x89MCAP0\r\n"
PROFILE = "ros2"
CHUNK_BYTES = 1 << 20
"""A chunk is written once it holds this many bytes of records (or at :meth:`flush`)."""
_MESSAGE = struct.Struct("<BQHIQQ")  # opcode, record length, channel id, sequence, log time, publish time
_MESSAGE_HEAD = np.dtype([("opcode", "u1"), ("length", "<u8"), ("channel", "<u2"), ("sequence", "<u4"),
                          ("log_time", "<u8"), ("publish_time", "<u8")])  # _MESSAGE as a numpy record
_RECORD = struct.Struct("<BQ")  # opcode, record length
_INDEX_HEAD = struct.Struct("<BQHI")  # MessageIndex: opcode, record length, channel id, entries' bytes
_CHUNK_HEAD = struct.Struct("<QQQI")  # start, end, uncompressed size, uncompressed CRC
_FOOTER = struct.Struct("<BQQQI")  # opcode, length (20), summary start, summary offset start, CRC
_FOOTER_LEN = _FOOTER.size + len(MAGIC)
_DATA_END_LEN = _RECORD.size + 4


class StorageError(ValueError):
    """An MCAP file that is not one, is corrupted or is incomplete."""


class NotMcapError(StorageError):
    """A file that does not start with the MCAP magic."""


class IncompleteError(StorageError):
    """An MCAP file without its end (the writer did not finish: killed, or still writing)."""


class StorageWriter:
    """Writes one rosbag2 MCAP file; ``compression``: ``""`` or ``"zstd"`` (chunks).

    Messages go into the open chunk; :meth:`flush` (or a full chunk) writes it to the file.
    ``counts``/``start_ns``/``end_ns`` describe the messages written to the file so far.
    """

    def __init__(self, path: str | Path, *, compression: str = "", library: str = "epc_ros") -> None:
        if compression not in ("", "zstd"):
            raise ValueError(f"compression {compression!r}: expected '' or 'zstd'")
        self.path = Path(path)
        self._file = open(self.path, "xb", buffering=0)  # unbuffered: each write reaches the OS
        self._compressor = zstandard.ZstdCompressor() if compression else None
        self._compression = compression
        self._pos = 0
        self._crc = 0
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._chunk_indexes: list[ChunkIndex] = []
        self._chunk = bytearray()
        self._declared = bytearray()  # schema and channel records for the next chunk (under its CRC)
        self._index: dict[int, list[tuple[int, int]]] = {}  # (log time, offset in chunk) per channel
        self._batch_index: dict[int, list[np.ndarray]] = {}  # the same as (n, 2) uint64 arrays (write_rows)
        self._chunk_counts: dict[int, int] = {}
        self._t0, self._t1 = 2**64 - 1, 0
        self.counts: dict[int, int] = {}
        """Messages in the file (flushed) per channel id."""
        self.start_ns, self.end_ns = 2**64 - 1, 0
        """First and last log time [ns] of the flushed messages."""
        rec = RecordBuilder()
        Header(profile=PROFILE, library=library).write(rec)
        self._emit(MAGIC + rec.end())

    def _emit(self, data: bytes) -> None:
        view = memoryview(data)
        while view:
            view = view[self._file.write(view):]
        self._crc = zlib.crc32(data, self._crc)
        self._pos += len(data)

    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Declare a schema (written at once); its id."""
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        rec = RecordBuilder()
        schema.write(rec)
        self._declare(rec.end())
        return schema.id

    def add_channel(self, topic: str, schema_id: int, metadata: Mapping[str, str], encoding: str = "cdr") -> int:
        """Declare a channel (written at once); its id."""
        channel = Channel(id=len(self._channels) + 1, topic=topic, message_encoding=encoding,
                          metadata=dict(metadata), schema_id=schema_id)
        self._channels.append(channel)
        self._index[channel.id] = []
        self._batch_index[channel.id] = []
        self._chunk_counts[channel.id] = 0
        self.counts[channel.id] = 0
        rec = RecordBuilder()
        channel.write(rec)
        self._declare(rec.end())
        return channel.id

    def _declare(self, record: bytes) -> None:
        """A schema or channel record: into the file now (a reader finds it before any chunk)
        and into the next chunk (a CRC vouches for it there: what recovery trusts)."""
        self._emit(record)
        self._declared += record

    @property
    def pending(self) -> int:
        """Messages in the open chunk (not yet in the file)."""
        return sum(self._chunk_counts.values())

    def write(self, channel_id: int, t_ns: int, data: bytes | memoryview) -> None:
        """Append a message (log and publish time ``t_ns`` [ns]) to the open chunk."""
        chunk = self._chunk
        if self._declared:
            chunk += self._declared
            self._declared.clear()
        self._index[channel_id].append((t_ns, len(chunk)))
        chunk += _MESSAGE.pack(Opcode.MESSAGE, 22 + len(data), channel_id, 0, t_ns, t_ns)
        chunk += data
        self._chunk_counts[channel_id] += 1
        if t_ns < self._t0:
            self._t0 = t_ns
        if t_ns > self._t1:
            self._t1 = t_ns
        if len(chunk) >= CHUNK_BYTES:
            self.flush()

    def write_rows(self, channel_ids: Sequence[int], t_ns: np.ndarray, payloads: Sequence[np.ndarray]) -> None:
        """Append, at each time ``t_ns[k]`` [ns] in turn, one message per channel: on
        ``channel_ids[j]`` the bytes ``payloads[j][k]`` (a (len(t_ns), size_j) uint8 array).
        The file is byte for byte the one :meth:`write` called in that order writes (same
        chunks, indexes and counts), built with numpy instead of one call per message."""
        t_ns = np.asarray(t_ns, dtype=np.uint64)
        m, n_ch = t_ns.size, len(channel_ids)
        if m == 0 or n_ch == 0:
            return
        sizes = np.array([_MESSAGE.size + p.shape[1] for p in payloads], np.int64)
        rows = np.empty(m, np.dtype([(f, t) for j, p in enumerate(payloads)
                                     for f, t in ((f"h{j}", _MESSAGE_HEAD), (f"d{j}", ("u1", (p.shape[1],))))]))
        for j, (cid, p) in enumerate(zip(channel_ids, payloads)):
            head = rows[f"h{j}"]
            head["opcode"], head["length"], head["channel"], head["sequence"] = Opcode.MESSAGE, sizes[j] - 9, cid, 0
            head["log_time"] = head["publish_time"] = t_ns
            rows[f"d{j}"] = p
        raw = rows.view(np.uint8).data
        ends = (np.arange(m, dtype=np.int64)[:, None] * int(sizes.sum()) + np.cumsum(sizes)).ravel()
        starts = ends - np.tile(sizes, m)
        times = np.repeat(t_ns, n_ch)
        first = 0  # the next message (in write order) still to append
        while first < m * n_ch:
            chunk = self._chunk
            if self._declared:
                chunk += self._declared
                self._declared.clear()
            base, at = len(chunk), int(starts[first])
            # the last message appended before the chunk is full (write() flushes after it)
            last = min(max(int(np.searchsorted(ends, at + CHUNK_BYTES - base)), first), m * n_ch - 1)
            offsets = (starts[first:last + 1] - at + base).astype(np.uint64)
            span = times[first:last + 1]
            for j, cid in enumerate(channel_ids):
                k = (j - first) % n_ch  # this channel's first message in the span
                self._batch_index[cid].append(np.column_stack([span[k::n_ch], offsets[k::n_ch]]))
                self._chunk_counts[cid] += len(span[k::n_ch])
            chunk += raw[at:int(ends[last])]
            self._t0 = min(self._t0, int(span.min()))
            self._t1 = max(self._t1, int(span.max()))
            first = last + 1
            if len(chunk) >= CHUNK_BYTES:
                self.flush()

    def flush(self) -> None:
        """Write the open chunk and its message indexes to the file (in one write)."""
        if not self._chunk:
            return
        raw = bytes(self._chunk)
        data = self._compressor.compress(raw) if self._compressor else raw
        rec = RecordBuilder()
        Chunk(compression=self._compression, data=data, message_start_time=self._t0,
              message_end_time=self._t1, uncompressed_crc=zlib.crc32(raw), uncompressed_size=len(raw)).write(rec)
        parts = [rec.end()]
        chunk_len = end = len(parts[0])
        offsets: dict[int, int] = {}
        for cid, entries in self._index.items():  # MessageIndex records, packed here (thousands of entries)
            batches = self._batch_index[cid]
            if entries or batches:
                pairs = np.concatenate([np.array(entries, np.uint64).reshape(-1, 2), *batches])
                pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]  # by time, then offset
                body = pairs.astype("<u8").tobytes()
                offsets[cid] = self._pos + end
                parts.append(_INDEX_HEAD.pack(Opcode.MESSAGE_INDEX, 6 + len(body), cid, len(body)) + body)
                end += len(parts[-1])
                entries.clear()
                batches.clear()
        self._chunk_indexes.append(ChunkIndex(
            message_start_time=self._t0, message_end_time=self._t1, chunk_start_offset=self._pos,
            chunk_length=chunk_len, message_index_offsets=offsets, message_index_length=end - chunk_len,
            compression=self._compression, compressed_size=len(data), uncompressed_size=len(raw)))
        self._emit(b"".join(parts))
        for cid, n in self._chunk_counts.items():
            self.counts[cid] += n
            self._chunk_counts[cid] = 0
        self.start_ns, self.end_ns = min(self.start_ns, self._t0), max(self.end_ns, self._t1)
        self._chunk.clear()
        self._t0, self._t1 = 2**64 - 1, 0

    def sync(self) -> None:
        """Force what was written to the disk (power loss)."""
        os.fdatasync(self._file.fileno())

    def close(self, metadata: Mapping[str, Mapping[str, str]]) -> None:
        """Flush, then write the Metadata records (name -> key/value), DataEnd, the summary
        and the Footer; sync and close the file."""
        self.flush()
        rec = RecordBuilder()
        meta_indexes = []
        for name, values in metadata.items():
            start = rec.count
            Metadata(name=name, metadata=dict(values)).write(rec)
            meta_indexes.append(MetadataIndex(offset=self._pos + start, length=rec.count - start, name=name))
        self._emit(rec.end())
        rec = RecordBuilder()
        DataEnd(data_section_crc=self._crc).write(rec)
        self._emit(rec.end())
        summary_start = self._pos
        known = self.start_ns <= self.end_ns
        stats = Statistics(message_count=sum(self.counts.values()), schema_count=len(self._schemas),
                           channel_count=len(self._channels), attachment_count=0, metadata_count=len(meta_indexes),
                           chunk_count=len(self._chunk_indexes), message_start_time=self.start_ns if known else 0,
                           message_end_time=self.end_ns if known else 0, channel_message_counts=dict(self.counts))
        rec = RecordBuilder()
        groups = []
        for opcode, records in ((Opcode.SCHEMA, self._schemas), (Opcode.CHANNEL, self._channels),
                                (Opcode.STATISTICS, [stats]), (Opcode.CHUNK_INDEX, self._chunk_indexes),
                                (Opcode.METADATA_INDEX, meta_indexes)):
            if records:
                start = rec.count
                for r in records:
                    r.write(rec)
                groups.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + start,
                                            group_length=rec.count - start))
        offsets_start = summary_start + rec.count
        for g in groups:
            g.write(rec)
        summary = rec.end()
        head = _FOOTER.pack(Opcode.FOOTER, 20, summary_start, offsets_start, 0)[:-4]
        crc = zlib.crc32(head, zlib.crc32(summary))
        self._emit(summary + head + struct.pack("<I", crc) + MAGIC)
        self.sync()
        self._file.close()

    def abort(self) -> None:
        """Close without finishing (the file stays as a killed writer leaves it)."""
        self._file.close()


# ------------------------------------------------------------------ checking
@dataclass(frozen=True)
class StorageSummary:
    """What an intact MCAP file's summary says."""

    schemas: dict[int, Schema]
    channels: dict[int, Channel]
    counts: dict[int, int] | None
    """Messages per channel id (None: the file has no Statistics record)."""
    metadata: dict[str, dict[str, str]]
    """Metadata records by name (``rosbag2``: ``serialized_metadata``)."""
    checked: str
    """Which CRCs the file carried and were checked, e.g. ``data, summary``."""

    def topic_counts(self) -> dict[str, int] | None:
        if self.counts is None:
            return None
        return {self.channels[c].topic: n for c, n in self.counts.items() if c in self.channels}


def _open_map(path: Path) -> tuple[mmap.mmap | bytes, int]:
    try:
        with open(path, "rb") as fh:
            size = os.fstat(fh.fileno()).st_size
            return (mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ) if size else b""), size
    except OSError as exc:
        raise StorageError(f"{path}: cannot read: {exc.strerror or exc}") from None


def check(path: str | Path) -> StorageSummary:
    """Verify an MCAP file (magic, footer, data-section, summary and chunk CRCs where the
    file has them) and return its summary. :class:`IncompleteError` for a file without
    its end, :class:`StorageError` for anything else wrong."""
    path = Path(path)
    buf, size = _open_map(path)
    try:
        return _check(path, buf, size)
    finally:
        if isinstance(buf, mmap.mmap):
            buf.close()


def _check(path: Path, buf, size: int) -> StorageSummary:
    if buf[:len(MAGIC)] != MAGIC:
        raise NotMcapError(f"{path}: not an MCAP file (no MCAP magic at its start)")
    if size < len(MAGIC) + _DATA_END_LEN + _FOOTER_LEN or buf[size - len(MAGIC):] != MAGIC:
        raise IncompleteError(f"{path}: MCAP file without its end (the recorder did not finish: "
                              "killed?); epc-bag-recover rebuilds the bag")
    footer = size - _FOOTER_LEN
    opcode, length, summary_start, offsets_start, summary_crc = _FOOTER.unpack_from(buf, footer)
    if opcode != Opcode.FOOTER or length != 20 or not (summary_start == 0 or len(MAGIC) < summary_start <= footer):
        raise StorageError(f"{path}: corrupted MCAP footer")
    checked = []
    if summary_crc:
        start = summary_start or footer
        if zlib.crc32(buf[start:footer + _FOOTER.size - 4]) != summary_crc:
            raise StorageError(f"{path}: MCAP summary CRC mismatch (corrupted file)")
        checked.append("summary")
    data_end = (summary_start or footer) - _DATA_END_LEN
    opcode, length = _RECORD.unpack_from(buf, data_end)
    if opcode != Opcode.DATA_END or length != 4:
        raise StorageError(f"{path}: corrupted MCAP file (no DataEnd record before the summary)")
    (data_crc,) = struct.unpack_from("<I", buf, data_end + _RECORD.size)
    if data_crc:
        if zlib.crc32(buf[:data_end]) != data_crc:
            raise StorageError(f"{path}: MCAP data CRC mismatch (corrupted file)")
        checked.append("data")
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    counts: dict[int, int] | None = None
    chunks: list[ChunkIndex] = []
    meta_index: list[MetadataIndex] = []
    try:
        for record in _records(buf, summary_start, footer) if summary_start else ():
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
            elif isinstance(record, Statistics):
                counts = dict(record.channel_message_counts)
            elif isinstance(record, ChunkIndex):
                chunks.append(record)
            elif isinstance(record, MetadataIndex):
                meta_index.append(record)
        metadata = {}
        for entry in meta_index:
            (record,) = _records(buf, entry.offset, entry.offset + entry.length)
            if isinstance(record, Metadata):
                metadata[record.name] = record.metadata
        if not data_crc:  # no CRC over the data section: check each chunk's own
            n_chunk = 0
            for index in chunks:
                (chunk,) = _records(buf, index.chunk_start_offset, index.chunk_start_offset + index.chunk_length)
                if isinstance(chunk, Chunk) and chunk.uncompressed_crc:
                    if zlib.crc32(_decompress(chunk)) != chunk.uncompressed_crc:
                        raise StorageError(f"{path}: MCAP chunk CRC mismatch at byte {index.chunk_start_offset} "
                                           "(corrupted file)")
                    n_chunk += 1
            if n_chunk:
                checked.append("chunks")
    except StorageError:
        raise
    except Exception as exc:  # struct, decoding, zstd errors of a malformed summary
        raise StorageError(f"{path}: malformed MCAP summary ({type(exc).__name__}: {exc})") from None
    return StorageSummary(schemas, channels, counts, metadata, ", ".join(checked) or "none")


_READERS = {Opcode.SCHEMA: Schema.read, Opcode.CHANNEL: Channel.read, Opcode.STATISTICS: Statistics.read,
            Opcode.CHUNK_INDEX: ChunkIndex.read, Opcode.METADATA_INDEX: MetadataIndex.read,
            Opcode.METADATA: Metadata.read, Opcode.CHUNK: Chunk.read}


def _records(buf, start: int, end: int) -> Iterator[object]:
    """The records in ``buf[start:end]`` that :data:`_READERS` knows (others skipped);
    ValueError if a record overruns ``end``."""
    pos = start
    while pos < end:
        opcode, length = _RECORD.unpack_from(buf, pos)
        body = pos + _RECORD.size
        if body + length > end:
            raise ValueError(f"record at byte {pos} overruns its section")
        read = _READERS.get(opcode)
        if read is not None:
            yield read(ReadDataStream(BytesIO(buf[body:body + length])))
        pos = body + length


def _decompress(chunk: Chunk) -> bytes:
    if chunk.compression == "zstd":
        return zstandard.ZstdDecompressor().decompress(chunk.data, max_output_size=chunk.uncompressed_size)
    if chunk.compression == "":
        return chunk.data
    import lz4.frame  # rosbag2's other chunk compression

    return lz4.frame.decompress(chunk.data)


# ------------------------------------------------------------------ salvage
@dataclass
class Salvage:
    """What a scan of a possibly cut-short MCAP file found, in file order."""

    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)
    """(channel id, log time [ns], data) of every whole message."""
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    bad_chunks: int = 0
    """Chunks dropped: failing their CRC, or not decodable."""
    torn: int = 0
    """Whole messages in a last chunk cut short, dropped: no CRC to check them by (a file
    cut by a power loss may end in garbage)."""
    complete: bool = False
    """The scan reached the DataEnd record."""
    skipped: int = 0
    """Bytes skipped as garbage (to the next chunk whose CRC holds)."""
    verified: set[tuple[int, int]] = field(default_factory=set)
    """(opcode, id) of the schemas and channels read inside a chunk whose CRC held."""


def salvage(path: str | Path) -> Salvage:
    """Every schema, channel and message of the MCAP file at ``path`` that a CRC vouches
    for, read record by record from its start (no summary needed), up to where it ends or
    turns to garbage; chunks failing their CRC are dropped, and so is a last chunk cut
    short (its whole messages are counted in ``torn``). StorageError if the file is not MCAP."""
    path = Path(path)
    buf, size = _open_map(path)
    try:
        if buf[:len(MAGIC)] != MAGIC:
            raise NotMcapError(f"{path}: not an MCAP file (no MCAP magic at its start)")
        out = Salvage()
        _scan(buf, len(MAGIC), size, out, top=True)
        if out.verified:  # the writer declares in chunks too: what no CRC vouches for goes, unless needed
            used = {cid for cid, _, _ in out.messages}
            out.channels = {i: c for i, c in out.channels.items() if (Opcode.CHANNEL, i) in out.verified or i in used}
            needed = {c.schema_id for c in out.channels.values()}
            out.schemas = {i: s for i, s in out.schemas.items() if (Opcode.SCHEMA, i) in out.verified or i in needed}
        return out
    finally:
        if isinstance(buf, mmap.mmap):
            buf.close()


def _scan(buf, pos: int, end: int, out: Salvage, *, top: bool, verified: bool = False) -> None:
    """Scan records of ``buf[pos:end]`` into ``out`` until the end or a cut; ``top``: the
    file's own records (garbage is skipped up to the next chunk whose CRC holds), else a
    chunk's (``verified``: its CRC held, its declarations replace unverified ones)."""
    while pos + _RECORD.size <= end:
        opcode, length = _RECORD.unpack_from(buf, pos)
        body = pos + _RECORD.size
        sound = opcode != 0 and not (Opcode.DATA_END < opcode < 0x80) and body + length <= end
        try:
            if not sound:
                pass
            elif opcode == Opcode.MESSAGE:
                cid, _, t_ns = struct.unpack_from("<HIQ", buf, body)
                if length >= 22 and cid in out.channels:
                    out.messages.append((cid, t_ns, bytes(buf[body + 22:body + length])))
            elif opcode in (Opcode.SCHEMA, Opcode.CHANNEL):  # a verified declaration wins over any other
                kind, table = (Schema, out.schemas) if opcode == Opcode.SCHEMA else (Channel, out.channels)
                record: Any = kind.read(ReadDataStream(BytesIO(buf[body:body + length])))
                if verified or (opcode, record.id) not in out.verified:
                    table[record.id] = record
                    if verified:
                        out.verified.add((opcode, record.id))
            elif top and opcode == Opcode.METADATA:
                meta = Metadata.read(ReadDataStream(BytesIO(buf[body:body + length])))
                out.metadata[meta.name] = meta.metadata
            elif top and opcode == Opcode.CHUNK:
                chunk = Chunk.read(ReadDataStream(BytesIO(buf[body:body + length])))
                try:
                    raw = _decompress(chunk)
                except Exception:  # corrupted compressed data
                    raw = None
                if raw is None or (chunk.uncompressed_crc and zlib.crc32(raw) != chunk.uncompressed_crc):
                    out.bad_chunks += 1
                else:
                    _scan(raw, 0, len(raw), out, top=False, verified=bool(chunk.uncompressed_crc))
            elif top and opcode in (Opcode.DATA_END, Opcode.FOOTER):
                out.complete = True
                return
        except Exception:  # a record that does not parse
            sound = False
        if sound:
            pos = body + length
            continue
        if not top:
            return
        resume = _next_chunk(buf, pos, end)  # garbage: a bit flip, the zeros of a power loss
        if resume is None:
            if opcode == Opcode.CHUNK and body + length > end:
                _torn_chunk(buf, body, end, out)
            return
        out.skipped += resume - pos
        pos = resume


def _next_chunk(buf, pos: int, end: int) -> int | None:
    """Offset of the first Chunk record after ``pos`` that is well formed and whose CRC
    holds (None: there is none)."""
    while (pos := buf.find(b"\x06", pos + 1, end)) >= 0:
        body = pos + _RECORD.size
        if body + _CHUNK_HEAD.size + 4 > end:
            return None
        _, length = _RECORD.unpack_from(buf, pos)
        crc = _CHUNK_HEAD.unpack_from(buf, body)[3]
        (n,) = struct.unpack_from("<I", buf, body + _CHUNK_HEAD.size)
        if not crc or n not in (0, 3, 4) or body + length > end or length < 40 + n:
            continue
        (size,) = struct.unpack_from("<Q", buf, body + _CHUNK_HEAD.size + 4 + n)
        if length != 40 + n + size:
            continue
        try:
            chunk = Chunk.read(ReadDataStream(BytesIO(buf[body:body + length])))
            if zlib.crc32(_decompress(chunk)) == crc:
                return pos
        except Exception:  # not a chunk after all
            continue
    return None


def _torn_chunk(buf, body: int, end: int, out: Salvage) -> None:
    """Count into ``out.torn`` the whole messages of a chunk record cut short at ``end``."""
    head = body + _CHUNK_HEAD.size
    if head + 4 > end:
        return
    (n,) = struct.unpack_from("<I", buf, head)
    data = head + 4 + n + 8
    if data > end:
        return
    compression = bytes(buf[head + 4:head + 4 + n])
    part = bytes(buf[data:end])
    if compression == b"zstd":
        try:
            part = zstandard.ZstdDecompressor().decompressobj().decompress(part)
        except zstandard.ZstdError:
            return
    elif compression:
        return
    inner = Salvage(channels=dict(out.channels))
    _scan(part, 0, len(part), inner, top=False)
    out.torn += len(inner.messages)
