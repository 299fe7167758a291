"""Traces as CSV: ``t,p_ch,x_pst`` then the remaining states and the duty cycles (SI)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TextIO

import numpy as np

from ..trace import Trace
from .atomic import atomic_text
from .float_text import format_rows
from .table import read_table

DUTY_COLUMNS = ("m_d_sl", "m_d_bl", "m_d_se", "m_d_be")

MAX_TRACE_CSV_BYTES = 512 * 2**20
"""Size limit of a trace CSV read back [bytes]: above epc-sim's largest output (1e6 M0 rows)."""

ROWS_PER_WRITE = 10_000


def write_trace_csv(trace: Trace, fh: TextIO, progress: Callable[[int], None] | None = None,
                    columns: Mapping[str, np.ndarray] | None = None) -> None:
    """Write ``trace`` to the open text file ``fh`` (10 significant digits), then the extra
    ``columns`` (name -> one value per row); ``progress`` is called with the number of rows
    written after each block."""
    extra = [n for n in trace.state_names if n not in ("p_ch", "x_pst")]
    idx = [trace.state_names.index(n) for n in extra]
    more = dict(columns or {})
    fh.write(",".join(["t", "p_ch", "x_pst", *extra, *DUTY_COLUMNS, *more]) + "\n")
    table = np.column_stack([trace.t, trace.p_ch, trace.x_pst, trace.states[:, idx], trace.duty, *more.values()])
    for start in range(0, table.shape[0], ROWS_PER_WRITE):
        block = table[start:start + ROWS_PER_WRITE]
        fh.write(format_rows(block, 10))
        if progress is not None:
            progress(start + block.shape[0])


def save_trace_csv(trace: Trace, path: str | Path, progress: Callable[[int], None] | None = None) -> None:
    """Write ``trace`` to ``path`` atomically (no partial file on failure or signal)."""
    with atomic_text(path) as fh:
        write_trace_csv(trace, fh, progress)


def load_trace_csv(path: str | Path, model: str = "") -> Trace:
    """Read a CSV written by :func:`write_trace_csv` (or ``epc-sim``): columns ``t``,
    ``p_ch``, ``x_pst`` required, all columns finite numbers; raises TableError."""
    header, data = read_table(path, ("t", "p_ch", "x_pst"), max_bytes=MAX_TRACE_CSV_BYTES)
    col = {name: k for k, name in enumerate(header)}
    states = [n for n in header if n != "t" and n not in DUTY_COLUMNS]
    duty = np.column_stack([data[:, col[c]] if c in col else np.zeros(len(data)) for c in DUTY_COLUMNS])
    return Trace(
        t=data[:, col["t"]],
        p_ch=data[:, col["p_ch"]],
        x_pst=data[:, col["x_pst"]],
        duty=duty,
        states=data[:, [col[n] for n in states]],
        state_names=tuple(states),
        model=model or Path(path).stem,
    )
