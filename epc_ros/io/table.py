"""Numeric CSV tables (read bounded and validated, written atomically) and small text files.

Every input file goes through :func:`read_text` first: it reads at most ``max_bytes``
(so ``/dev/zero`` or a huge file ends in an error, not in memory exhaustion), refuses
binary data (NUL bytes: gzip, PNG, ELF, UTF-16/32) and anything that is not UTF-8 (a
UTF-8 byte-order mark is allowed). :func:`read_table` then parses a CSV whose columns
are numbers: header required, strict quoting, every row as long as the header, every parsed field a
finite number. Errors are :class:`TableError` with the path and, where there is one,
the line and column. :func:`write_table` writes a table that :func:`read_table` reads back
exactly; :func:`write_json` a JSON document (a report), atomically too.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .atomic import atomic_text

MAX_TEXT_BYTES = 16 * 2**20
"""Default size limit of an input file [bytes] (16 MiB: ~500 000 schedule rows)."""

CHUNK_BYTES = 2**20


class TableError(ValueError):
    """An input file that is unreadable, too large, binary, not UTF-8 or not a numeric CSV."""


def read_text(path: str | Path, *, max_bytes: int = MAX_TEXT_BYTES) -> str:
    """The UTF-8 text of ``path`` (at most ``max_bytes``); raises TableError."""
    chunks: list[bytes] = []
    size = 0
    try:
        with open(path, "rb") as fh:
            while True:
                chunk = fh.read(min(CHUNK_BYTES, max_bytes + 1 - size))
                if not chunk:
                    break
                if b"\x00" in chunk:
                    raise TableError(f"{path}: binary data (NUL bytes), not a text file")
                chunks.append(chunk)
                size += len(chunk)
                if size > max_bytes:
                    raise TableError(f"{path}: larger than the limit of {max_bytes} bytes")
    except OSError as exc:
        raise TableError(f"{path}: {exc.strerror or exc}") from None
    data = b"".join(chunks)
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise TableError(
            f"{path}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})"
        ) from None


def _short(text: str, n: int = 40) -> str:
    return repr(text if len(text) <= n else text[:n] + "...")


def read_table(
    path: str | Path,
    required: Sequence[str],
    *,
    numeric: Sequence[str] | None = None,
    min_rows: int = 1,
    max_bytes: int = MAX_TEXT_BYTES,
) -> tuple[list[str], np.ndarray]:
    """Header and values of a CSV file with the ``required`` columns.

    ``numeric``: the columns parsed as finite numbers (default: all); the returned array
    has one column per name in ``numeric`` (or per header name), in that order, and one
    row per non-blank data line. Raises TableError.
    """
    text = read_text(path, max_bytes=max_bytes)
    reader = csv.reader(io.StringIO(text, newline=""), strict=True)
    try:
        header = [h.strip() for h in next(reader, [])]
        if not any(header):
            raise TableError(f"{path}: empty, expected a header line {','.join(required)}")
        missing = [c for c in required if c not in header]
        if missing:
            raise TableError(f"{path}: missing column(s) {', '.join(missing)} in the header {_short(','.join(header))}")
        dup = sorted({h for h in header if header.count(h) > 1})
        if dup:
            raise TableError(f"{path}: duplicate column(s) {', '.join(dup)}")
        cols = list(numeric) if numeric is not None else header
        idx = [header.index(c) for c in cols]
        rows: list[list[float]] = []
        for rec in reader:
            if not rec or all(not f.strip() for f in rec):
                continue
            line = reader.line_num
            if len(rec) != len(header):
                raise TableError(f"{path}: line {line}: {len(rec)} fields, the header has {len(header)}")
            row = []
            for c, k in zip(cols, idx):
                try:
                    value = float(rec[k])
                except ValueError:
                    raise TableError(f"{path}: line {line}, column {c}: not a number: {_short(rec[k])}") from None
                if not math.isfinite(value):
                    raise TableError(f"{path}: line {line}, column {c}: {rec[k].strip()} is not a finite number")
                row.append(value)
            rows.append(row)
    except csv.Error as exc:
        raise TableError(f"{path}: line {reader.line_num}: malformed CSV ({exc})") from None
    if len(rows) < min_rows:
        raise TableError(f"{path}: {len(rows)} data row(s), at least {min_rows} needed")
    return header, np.array(rows, dtype=float).reshape(len(rows), len(cols))


def write_table(path: str | Path, header: Sequence[str], rows: np.ndarray) -> None:
    """Write ``header`` and the rows of ``rows`` as a CSV file (values as ``repr(float)``,
    the shortest text that reads back exactly; CRLF line ends), atomically."""
    with atomic_text(path) as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for row in rows:
            w.writerow([repr(float(v)) for v in row])


def write_json(path: str | Path, doc: object) -> None:
    """Write ``doc`` as indented JSON (one trailing newline), atomically."""
    text = json.dumps(doc, indent=2) + "\n"
    with atomic_text(path) as fh:
        fh.write(text)
