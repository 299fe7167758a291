"""Which storage format a path holds (bag or CSV), and loading a trace from either.

:func:`resolve` is the one place that decides: a directory is a rosbag2 bag (it must hold
a ``metadata.yaml``), an ``.mcap`` file stands for the bag directory holding it, anything
else is read as CSV. :func:`load_trace` loads and checks a trace from either.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np

from ..timebase import first_not_increasing
from ..trace import Trace
from .bag_meta import METADATA_FILE, BagError
from .table import TableError
from .trace_bag import trace_from_bag
from .trace_csv import load_trace_csv

Kind = Literal["bag", "csv"]


def resolve(path: str | Path) -> tuple[Kind, Path]:
    """``("bag", bag directory)`` or ``("csv", file)`` for ``path``; raises TableError
    for a path that does not exist and BagError for a directory that is not a bag."""
    path = Path(path)
    if path.is_dir():
        if not (path / METADATA_FILE).is_file():
            raise BagError(f"{path}: a directory but not a rosbag2 bag (no metadata.yaml)")
        return "bag", path
    if path.suffix.lower() == ".mcap" and path.is_file():
        return resolve(path.parent)
    if not path.exists():
        raise TableError(f"{path}: no such file or directory")
    return "csv", path


def check_trace(trace: Trace, source: str | Path) -> Trace:
    """``trace`` if it has at least two samples at strictly increasing finite times and
    finite p_ch and x_pst; raises TableError naming ``source`` otherwise."""
    if trace.t.size < 2:
        raise TableError(f"{source}: {trace.t.size} sample(s), a trace needs at least two")
    for name in ("t", "p_ch", "x_pst"):
        bad = ~np.isfinite(getattr(trace, name))
        if bad.any():
            k = int(np.argmax(bad))
            value = float(getattr(trace, name)[k])
            raise TableError(f"{source}: {name} is {value!r} at sample {k + 1}: not a finite number")
    late = first_not_increasing(trace.t)
    if late is not None:
        raise TableError(f"{source}: t must increase strictly (sample {late + 1}: t={float(trace.t[late])!r})")
    return trace


def load_trace(path: str | Path, *, bag_only: bool = False) -> Trace:
    """The checked trace in a bag (aligned on its first duty message) or a trace CSV;
    ``bag_only`` refuses a CSV (BagError), where the recorded conditions are needed."""
    kind, resolved = resolve(path)
    if bag_only and kind != "bag":
        raise BagError(f"{path}: not a rosbag2 bag directory (no metadata.yaml)")
    trace = trace_from_bag(resolved) if kind == "bag" else load_trace_csv(resolved)
    return check_trace(trace, path)
