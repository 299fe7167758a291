"""PNG of a sweep: x_pst_max (and chi, with a reference) over the first swept column."""

from __future__ import annotations

from pathlib import Path

from ..io.atomic import atomic_bytes
from .run import SweepResult
from .scenario import OK


def plot_sweep(result: SweepResult, columns: tuple[str, ...], path: str | Path, title: str = "") -> None:
    """x_pst_max [mm] and p_ch_max [bar] (and chi [%], when computed) over ``columns[0]``;
    failed and missing scenarios are left out."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x_name = columns[0]
    ok = [r for r in result.rows if r is not None and r["status"] == OK]
    panels = [("x_pst_max", 1e3, "x_pst_max [mm]"), ("p_ch_max", 1e-5, "p_ch_max [bar]")]
    if "chi" in result.header:
        panels.append(("chi", 100.0, "chi [%]"))
    if "rms_error" in result.header:
        panels.append(("rms_error", 1e3, "RMS |x_pst - x_r| [mm]"))
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.2 * len(panels) + 0.8), sharex=True, squeeze=False)
    xs = [float(r[x_name]) for r in ok]
    for ax, (name, scale, label) in zip(axes[:, 0], panels):
        ys = [float(r[name]) * scale for r in ok]
        style = "o-" if len(set(xs)) == len(xs) and xs == sorted(xs) else "o"
        ax.plot(xs, ys, style, ms=3)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel(x_name)
    n_bad = len(result.rows) - len(ok)
    note = f"({n_bad} scenarios failed or missing)" if n_bad else ""
    axes[0, 0].set_title((title + "  " if title else "") + note, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    if not path.suffix:  # as matplotlib names a path without one
        path = path.with_suffix(".png")
    with atomic_bytes(path) as fh:  # complete or absent
        fig.savefig(fh, format=path.suffix[1:].lower(), dpi=90)
    plt.close(fig)
