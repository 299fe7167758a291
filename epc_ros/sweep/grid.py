"""The scenario grid: a CSV whose header names EPC_MODEL.md symbols, one scenario per row."""

from __future__ import annotations

import csv
import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

from ..models.parameters import Disturbances, Parameters, symbols


class GridError(ValueError):
    """A grid that cannot be swept: unknown symbol, not a number, NaN or inf, empty."""


@dataclass(frozen=True)
class Grid:
    """Scenarios as rows of values (SI, the symbols' units) under ``columns`` (symbols)."""

    columns: tuple[str, ...]
    rows: tuple[tuple[float, ...], ...]

    def __post_init__(self) -> None:
        known = set(symbols(Parameters)) | set(symbols(Disturbances))
        if not self.columns:
            raise GridError("the grid has no columns")
        for name in self.columns:
            if name not in known:
                raise GridError(f"unknown symbol {name!r} in the grid header (see EPC_MODEL.md)")
        if len(set(self.columns)) != len(self.columns):
            raise GridError("a symbol appears twice in the grid header")
        if not self.rows:
            raise GridError("the grid has no scenario rows")
        for k, row in enumerate(self.rows):
            if len(row) != len(self.columns):
                raise GridError(f"scenario {k + 1}: {len(row)} values for {len(self.columns)} columns")
            for name, value in zip(self.columns, row):
                if not math.isfinite(value):
                    raise GridError(f"scenario {k + 1}, {name}: must be finite, got {value!r}")

    def __len__(self) -> int:
        return len(self.rows)

    def overrides(self, k: int) -> dict[str, float]:
        """Scenario ``k`` as symbol -> value."""
        return dict(zip(self.columns, self.rows[k]))

    def digest(self) -> str:
        """Hash of the columns and the exact values (what a resumed run must match)."""
        h = hashlib.sha256(",".join(self.columns).encode())
        for row in self.rows:
            h.update(("\n" + ",".join(repr(v) for v in row)).encode())
        return h.hexdigest()[:20]


def load_grid(path: str | Path) -> Grid:
    """Read a grid CSV; raises :class:`GridError` naming the file and the problem."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:  # a spreadsheet's byte-order mark is no symbol
            lines = [r for r in csv.reader(fh) if r and any(c.strip() for c in r)]
    except OSError as exc:
        raise GridError(f"{path}: {exc.strerror}") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise GridError(f"{path}: not a CSV text file ({exc})") from None
    if not lines:
        raise GridError(f"{path}: empty, expected a header of symbols and one row per scenario")
    header = tuple(c.strip() for c in lines[0])
    rows = []
    for n, line in enumerate(lines[1:], start=2):
        if len(line) != len(header):
            raise GridError(f"{path}: row {n}: {len(line)} values for {len(header)} columns")
        values = []
        for name, text in zip(header, line):
            try:
                values.append(float(text))
            except ValueError:
                raise GridError(f"{path}: row {n}, {name}: not a number: {text.strip()!r}") from None
        rows.append(tuple(values))
    try:
        return Grid(header, tuple(rows))
    except GridError as exc:
        raise GridError(f"{path}: {exc}") from None
