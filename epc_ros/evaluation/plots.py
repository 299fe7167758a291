"""Figures in the style of the paper's Fig. 5: chamber pressure and piston stroke over time."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..trace import Trace  # noqa: E402

STYLES: dict[str, dict[str, object]] = {
    "M0": {"color": "black", "linestyle": "-", "linewidth": 1.6},
    "M1": {"color": "tab:blue", "linestyle": "--", "linewidth": 1.1},
    "M1 calibrated": {"color": "tab:blue", "linestyle": "-", "linewidth": 1.1},
    "M2": {"color": "tab:red", "linestyle": ":", "linewidth": 1.3},
    "M2 calibrated": {"color": "tab:red", "linestyle": "-.", "linewidth": 1.1},
}
"""Line style per variant (reference M0 solid black, as the measurement in Fig. 5)."""


def plot_outputs(traces: Mapping[str, Trace], title: str, path: str | Path) -> Path:
    """Save p_ch [bar] and x_pst [mm] over t [s] of ``traces`` (label -> trace) as a PNG."""
    fig, (ax_p, ax_x) = plt.subplots(2, 1, sharex=True, figsize=(7.0, 5.0))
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
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90, metadata={"Software": None})
    plt.close(fig)
    return path
