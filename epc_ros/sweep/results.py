"""The results CSV of a sweep and its manifest: atomic rewrites, and resume of a cut run.

``RESULTS.csv`` holds the finished rows in grid order at every moment (rewritten to a
temporary file and renamed, so a reader, an interrupt or a kill never sees half a file).
Beside it ``RESULTS.csv.sweep.json`` records what made it (the inputs' hashes, the state
``running``/``interrupted``/``complete``); a rerun with the same inputs takes the finished
rows over and computes only the missing ones, a rerun with other inputs is refused.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Protocol

from ..io.atomic import atomic_text

MANIFEST_SUFFIX = ".sweep.json"


class ResumeError(ValueError):
    """An existing results file that this sweep must not take over (or cannot read)."""


def cell(value: object) -> str:
    """CSV text of a value: floats round-trip exactly (``repr``), missing is empty."""
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)
    return str(value)


def parse_cell(text: str) -> float | int | str:
    """Inverse of :func:`cell` for a figure (float, int) or a status (str)."""
    if text == "":
        return math.nan
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


class Keys(Protocol):
    """What identifies the rows of a results file: key ``columns`` and each row's key values
    (a :class:`~.grid.Grid`; the fault campaign's scenario numbers)."""

    @property
    def columns(self) -> tuple[str, ...]: ...

    @property
    def rows(self) -> Sequence[tuple[float, ...]]: ...

    def __len__(self) -> int: ...

    def digest(self) -> str: ...


class ResultsFile:
    """``path`` and its manifest for a sweep of ``grid`` with result ``columns``, written by ``tool``."""

    def __init__(self, path: str | Path, grid: Keys, columns: Sequence[str], inputs: Mapping[str, str],
                 tool: str = "epc-sweep") -> None:
        self.tool = tool
        self.path = Path(path)
        self.manifest = self.path.with_name(self.path.name + MANIFEST_SUFFIX)
        self.grid = grid
        self.header = [*grid.columns, *columns, "status"]
        self.inputs = {**inputs, "grid": grid.digest(), "columns": ",".join(self.header)}

    def resume(self, overwrite: bool = False) -> dict[int, list[str]]:
        """The finished rows of an earlier run of the same sweep (grid index -> cells);
        ``{}`` if there is none or ``overwrite``. Raises :class:`ResumeError`."""
        if overwrite or not self.path.exists():
            return {}
        hint = "pass --overwrite to recompute it, or choose another --out"
        try:
            manifest = json.loads(self.manifest.read_text())
            old = manifest["inputs"]
        except (OSError, ValueError, KeyError, TypeError):
            raise ResumeError(f"{self.path} exists but was not written by {self.tool} ({self.manifest.name}"
                              f" missing or unreadable); {hint}") from None
        differ = sorted(k for k in set(old) | set(self.inputs) if old.get(k) != self.inputs.get(k))
        if differ:
            raise ResumeError(f"{self.path} was made by a different sweep (differs in: {', '.join(differ)}); {hint}")
        try:
            with open(self.path, newline="") as fh:
                lines = list(csv.reader(fh))
        except (OSError, UnicodeDecodeError, csv.Error) as exc:
            raise ResumeError(f"{self.path}: cannot read it ({exc}); {hint}") from None
        if not lines or lines[0] != self.header:
            raise ResumeError(f"{self.path}: its header is not this sweep's; {hint}")
        done: dict[int, list[str]] = {}
        k, ncol = 0, len(self.grid.columns)
        for n, line in enumerate(lines[1:], start=2):
            try:
                key = tuple(float(c) for c in line[:ncol])
            except ValueError:
                key = ()
            while k < len(self.grid) and self.grid.rows[k] != key:
                k += 1
            if len(line) != len(self.header) or k == len(self.grid):
                raise ResumeError(f"{self.path}: row {n} does not belong to the grid; {hint}")
            done[k] = line
            k += 1
        return done

    def write(self, done: Mapping[int, list[str]], state: str, info: Mapping[str, object] | None = None) -> None:
        """Rewrite the manifest, then the CSV with the rows of ``done`` in grid order."""
        manifest = {"inputs": self.inputs, "state": state, "rows": len(self.grid), "done": len(done),
                    **(info or {})}
        with atomic_text(self.manifest) as fh:
            json.dump(manifest, fh, indent=1)
            fh.write("\n")
        with atomic_text(self.path) as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(self.header)
            w.writerows(done[k] for k in sorted(done))
