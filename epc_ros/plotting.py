"""The suite's PNG figures (matplotlib, Agg backend, imported on first use so that tools
which do not plot never pay for it).

Each function saves one PNG and returns the data it drew, read back from the figure's
lines (label -> (x, y) in the plotted units), so a caller or a test sees exactly what is
in the picture.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .io.atomic import atomic_bytes
from .models.parameters import VALVES

if TYPE_CHECKING:
    from .control.closed_loop import ClosedLoopResult
    from .trace import Trace

Lines = dict[str, tuple[np.ndarray, np.ndarray]]
"""Plotted data: ``"<panel>: <label>"`` -> (x, y) as drawn (t [s]; mm, bar or duty)."""

STYLES: dict[str, dict[str, Any]] = {
    "M0": {"color": "black", "linestyle": "-", "linewidth": 1.6},
    "M1": {"color": "tab:blue", "linestyle": "--", "linewidth": 1.1},
    "M1 calibrated": {"color": "tab:blue", "linestyle": "-", "linewidth": 1.1},
    "M1 areas": {"color": "tab:cyan", "linestyle": "-.", "linewidth": 1.0},
    "M1 areas + dead-times": {"color": "tab:blue", "linestyle": "-", "linewidth": 1.1},
    "M2": {"color": "tab:red", "linestyle": ":", "linewidth": 1.3},
    "M2 calibrated": {"color": "tab:red", "linestyle": "-.", "linewidth": 1.1},
    "M2 areas": {"color": "tab:orange", "linestyle": ":", "linewidth": 1.0},
    "M2 areas + dead-times": {"color": "tab:red", "linestyle": "-.", "linewidth": 1.1},
}
"""Line style per model variant (reference M0 solid black, as the measurement in Fig. 5)."""

DPI = 90


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, path: str | Path) -> tuple[Path, Lines]:
    """Save ``fig`` as PNG (no timestamp metadata, so reruns are byte-stable), close it and
    return the path and every labelled line of every panel (keyed by panel y-label)."""
    lines: Lines = {}
    for ax in fig.axes:
        panel = ax.get_ylabel().split(" [")[0]
        for line in ax.get_lines():
            label = str(line.get_label())
            if not label.startswith("_"):
                lines[f"{panel}: {label}"] = (np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    with atomic_bytes(path) as fh:  # complete or absent; always PNG, whatever the suffix
        fig.savefig(fh, format="png", dpi=DPI, metadata={"Software": None})
    _pyplot().close(fig)
    return path, lines


def plot_outputs(traces: Mapping[str, Trace], title: str, path: str | Path) -> Path:
    """Fig. 5 style: p_ch [bar] and x_pst [mm] over t [s] of ``traces`` (label -> trace)."""
    fig, (ax_p, ax_x) = _pyplot().subplots(2, 1, sharex=True, figsize=(7.0, 5.0))
    for label, tr in traces.items():
        style = STYLES.get(label, {})
        ax_p.plot(tr.t, tr.p_ch * 1e-5, label=label, **style)
        ax_x.plot(tr.t, tr.x_pst * 1e3, label=label, **style)
    ax_p.set_ylabel("p_ch [bar, abs.]")
    ax_x.set_ylabel("x_pst [mm]")
    ax_x.set_xlabel("t [s]")
    for ax in (ax_p, ax_x):
        ax.grid(True, linewidth=0.4, alpha=0.6)
    ax_p.legend(loc="best", fontsize=8, ncol=2)
    ax_p.set_title(title, fontsize=10)
    return _save(fig, path)[0]


def plot_closed_loop(res: ClosedLoopResult, path: str | Path, title: str) -> Path:
    """An offline closed loop: x_set, x_r and x_pst [mm], p_ch [bar], the duty cycles."""
    fig, ax = _pyplot().subplots(3, 1, figsize=(8, 7), sharex=True, gridspec_kw={"height_ratios": [3, 1.2, 1.2]})
    ax[0].plot(res.t, res.x_set * 1e3, "k:", label="set-point x_ref")
    ax[0].plot(res.t, res.x_r * 1e3, "b--", label="shaped reference x_r")
    ax[0].plot(res.t, res.x_pst * 1e3, "r", label="x_pst")
    ax[0].set_ylabel("x [mm]")
    ax[0].legend(loc="upper right")
    ax[0].set_title(title)
    ax[1].plot(res.t, res.p_ch / 1e5)
    ax[1].set_ylabel("p_ch [bar]")
    for j, name in enumerate(VALVES):
        ax[2].plot(res.t, res.duty[:, j], label=name)
    ax[2].set_ylabel("duty")
    ax[2].set_xlabel("t [s]")
    ax[2].legend(loc="upper right", ncol=4)
    return _save(fig, path)[0]


def plot_run(candidate: Trace, path: str | Path, *, reference: Trace | None = None,
             setpoint: tuple[np.ndarray, np.ndarray] | None = None, title: str = "") -> tuple[Path, Lines]:
    """A recorded or simulated run: x_pst [mm] (with the set-point ``(t [s], x_ref [m])``
    when given), p_ch [bar] and the candidate's duty cycles over t [s]. With a
    ``reference``, its p_ch and x_pst are drawn too and two more panels show candidate
    minus reference where the deviation indices compare them (on the reference's time
    base from t = 0). Returns the PNG's path and the plotted lines."""
    from .evaluation import differences_of

    n = 3 if reference is None else 5
    ratios = [3, 2, 1.2] if reference is None else [3, 2, 1.2, 1.2, 1.2]
    fig, ax = _pyplot().subplots(n, 1, figsize=(8, 1.6 * n + 1.5), sharex=True, gridspec_kw={"height_ratios": ratios})
    ax_x, ax_p, ax_d = ax[0], ax[1], ax[-1]
    if setpoint is not None:
        ax_x.plot(setpoint[0], np.asarray(setpoint[1]) * 1e3, "k:", drawstyle="steps-post", label="set-point x_ref")
    if reference is not None:
        ax_x.plot(reference.t, reference.x_pst * 1e3, color="0.55", linewidth=2.2, label="reference")
        ax_p.plot(reference.t, reference.p_ch * 1e-5, color="0.55", linewidth=2.2, label="reference")
    ax_x.plot(candidate.t, candidate.x_pst * 1e3, "tab:red", linewidth=1.0, label="candidate")
    ax_p.plot(candidate.t, candidate.p_ch * 1e-5, "tab:red", linewidth=1.0, label="candidate")
    ax_x.set_ylabel("x_pst [mm]")
    ax_p.set_ylabel("p_ch [bar, abs.]")
    if reference is not None:
        t, d_p, d_x = differences_of(reference, candidate)
        ax[2].plot(t, d_x * 1e3, "tab:purple", linewidth=0.9, label="candidate - reference")
        ax[2].set_ylabel("dx_pst [mm]")
        ax[3].plot(t, d_p * 1e-5, "tab:purple", linewidth=0.9, label="candidate - reference")
        ax[3].set_ylabel("dp_ch [bar]")
    for j, name in enumerate(VALVES):
        ax_d.plot(candidate.t, candidate.duty[:, j], drawstyle="steps-post", linewidth=0.9, label=name)
    ax_d.set_ylabel("duty [1]")
    ax_d.set_ylim(-0.05, 1.05)
    ax_d.set_xlabel("t [s]")
    for a in ax:
        a.grid(True, linewidth=0.4, alpha=0.6)
        a.legend(loc="upper right", fontsize=7, ncol=4)
    ax_x.set_title(title, fontsize=10)
    return _save(fig, path)
