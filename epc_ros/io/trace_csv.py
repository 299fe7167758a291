"""Traces as CSV: ``t,p_ch,x_pst`` then the remaining states and the duty cycles (SI)."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import TextIO

import numpy as np

from ..trace import Trace
from .atomic import atomic_text

DUTY_COLUMNS = ("m_d_sl", "m_d_bl", "m_d_se", "m_d_be")


def write_trace_csv(trace: Trace, fh: TextIO) -> None:
    """Write ``trace`` to the open text file ``fh``."""
    extra = [n for n in trace.state_names if n not in ("p_ch", "x_pst")]
    idx = [trace.state_names.index(n) for n in extra]
    w = csv.writer(fh, lineterminator="\n")
    w.writerow(["t", "p_ch", "x_pst", *extra, *DUTY_COLUMNS])
    for k in range(trace.t.size):
        row = [trace.t[k], trace.p_ch[k], trace.x_pst[k]]
        row += [trace.states[k, j] for j in idx] + list(trace.duty[k])
        w.writerow([f"{v:.10g}" for v in row])


def save_trace_csv(trace: Trace, path: str | Path) -> None:
    """Write ``trace`` to ``path`` atomically (no partial file on failure)."""
    with atomic_text(path) as fh:
        write_trace_csv(trace, fh)


def load_trace_csv(path: str | Path, model: str = "") -> Trace:
    """Read a CSV written by :func:`write_trace_csv` (or ``epc-sim``)."""
    with open(path, newline="") as fh:
        header = next(csv.reader(fh))
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    col = {name: k for k, name in enumerate(header)}
    states = [n for n in header[1:] if n not in DUTY_COLUMNS]
    duty = np.column_stack([data[:, col[c]] if c in col else np.zeros(len(data)) for c in DUTY_COLUMNS])
    return Trace(
        t=data[:, 0],
        p_ch=data[:, col["p_ch"]],
        x_pst=data[:, col["x_pst"]],
        duty=duty,
        states=data[:, [col[n] for n in states]],
        state_names=tuple(states),
        model=model or Path(path).stem,
    )
