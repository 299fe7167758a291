"""The campaign's markdown report: coverage per fault kind, false alarms of the nominal runs,
and a plot of the detection times (matplotlib, Agg)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..io.atomic import atomic_text
from .spec import NOMINAL, CampaignSpec

Row = dict[str, Any]


def _pct(values: Sequence[float], q: float) -> float:
    v = [x for x in values if isinstance(x, (int, float)) and math.isfinite(x)]
    return float(np.percentile(v, q)) if v else math.nan


def _ok(rows: Iterable[Row | None]) -> list[Row]:
    return [r for r in rows if r is not None and r.get("status") == "ok"]


def coverage(rows: Iterable[Row | None]) -> list[dict[str, Any]]:
    """Per fault kind (in first-seen order): scenarios, manifested, detected among them (and
    among all), their detection times' p50/p95 [s] (from manifestation; the latencies from the
    fault of all detected), the codes raised, reaction p50 [s], safe states, the least FTTI
    margin [s] of the detected manifested ones."""
    kinds: dict[str, list[Row]] = {}
    for r in _ok(rows):
        if r["kind"] != NOMINAL:
            kinds.setdefault(r["kind"], []).append(r)
    out = []
    for kind, rs in kinds.items():
        man = [r for r in rs if r["manifested"]]
        det = [r for r in man if r["detected"]]
        margins = [r["ftti_margin"] for r in det if not math.isnan(r["ftti_margin"])]
        out.append({
            "kind": kind, "scenarios": len(rs), "manifested": len(man), "detected": len(det),
            "detected_pct": 100.0 * len(det) / len(man) if man else math.nan,
            "detected_any": sum(r["detected"] for r in rs),
            "detection_p50": _pct([r["detection_time"] for r in det], 50),
            "detection_p95": _pct([r["detection_time"] for r in det], 95),
            "latency_p50": _pct([r["detection_latency"] for r in rs if r["detected"]], 50),
            "latency_p95": _pct([r["detection_latency"] for r in rs if r["detected"]], 95),
            "codes": " ".join(sorted({c for r in rs for c in str(r["codes"]).split() if c})),
            "reaction_p50": _pct([r["reaction_time"] for r in det], 50),
            "safe": sum(r["safe_state"] for r in det),
            "margin_min": min(margins) if margins else math.nan,
        })
    return out


def false_alarms(rows: Iterable[Row | None]) -> tuple[int, int, dict[str, int]]:
    """(nominal runs, runs with a code raised, runs per code)."""
    nominal = [r for r in _ok(rows) if r["kind"] == NOMINAL]
    alarms = [r for r in nominal if r["detected"]]
    per: dict[str, int] = {}
    for r in alarms:
        for c in str(r["codes"]).split():
            per[c] = per.get(c, 0) + 1
    return len(nominal), len(alarms), per


def _ms(value: float) -> str:
    return "-" if not math.isfinite(value) else f"{1e3 * value:.1f}"


def _report_text(spec: CampaignSpec, rows: Sequence[Row | None], wall: float, where: str, plot: str | None) -> str:
    ok = _ok(rows)
    cov = coverage(rows)
    n_nom, n_alarm, per = false_alarms(rows)
    man = sum(c["manifested"] for c in cov)
    det = sum(c["detected"] for c in cov)
    failed = sum(1 for r in rows if r is not None and r.get("status") != "ok")
    ops = ", ".join(f"{k} {sorted({dict(p)[k] for p in spec.operating_points})}" for k in spec.op_columns) or "default"
    lines = [
        f"# Fault campaign: {Path(spec.source).name or 'campaign'}", "",
        f"- plant {spec.model}, {spec.duration:g} s per scenario at dt {1e3 * spec.dt:g} ms, {spec.profiles} random "
        f"clutch profiles (seeds {spec.seed}-{spec.seed + spec.profiles - 1}) on {len(spec.operating_points)} "
        f"operating points ({ops})",
        f"- {len(rows)} scenarios ({len(ok)} scored, {failed} failed), {n_nom} of them nominal; {where}, "
        f"wall {wall:.1f} s",
        f"- ECU: timeout_reaction {spec.ecu.timeout_reaction}, setpoint_timeout {1e3 * spec.ecu.setpoint_timeout:g} ms",
        "",
        "## Coverage", "",
        "Manifested: x_pst moved > 0.5 mm or p_ch > 0.3 bar against the same run without the fault. "
        "Detection time: from the first manifestation to the first code raised (negative: raised before); "
        "latency: from the fault (all detected).", "",
        "| kind | scenarios | manifested | detected (of manifested) | detected (of all) | detection p50 / p95 [ms] "
        "| latency p50 / p95 [ms] | codes | reaction p50 [ms] | safe state | least FTTI margin [ms] |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in cov:
        pct = "-" if math.isnan(c["detected_pct"]) else f"{c['detected']} ({c['detected_pct']:.0f} %)"
        lines.append(f"| {c['kind']} | {c['scenarios']} | {c['manifested']} | {pct} | {c['detected_any']} | "
                     f"{_ms(c['detection_p50'])} / {_ms(c['detection_p95'])} | {_ms(c['latency_p50'])} / "
                     f"{_ms(c['latency_p95'])} | {c['codes'] or '-'} | {_ms(c['reaction_p50'])} | {c['safe']} | "
                     f"{_ms(c['margin_min'])} |")
    total = f"{det} of {man} ({100.0 * det / man:.1f} %)" if man else "none manifested"
    lines += ["", f"Manifested faults detected: {total}.", "", "## False alarms", "",
              f"{n_alarm} of {n_nom} nominal runs raised a code"
              + (": " + ", ".join(f"{c} in {n}" for c, n in sorted(per.items())) if per else "") + ".", ""]
    if plot:
        lines += [f"![detection times]({plot})", ""]
    return "\n".join(lines)


def write_report(path: str | Path, spec: CampaignSpec, rows: Sequence[Row | None], *, wall: float = math.nan,
                 where: str = "", plot: str | Path | None = None) -> None:
    """The markdown report at ``path`` (atomically); with ``plot`` also that PNG, linked from it."""
    path = Path(path)
    if plot is not None:
        plot_detection(rows, plot)
    link = None if plot is None else Path(plot).name if Path(plot).parent == path.parent else str(plot)
    with atomic_text(path) as fh:
        fh.write(_report_text(spec, rows, wall, where, link))


def plot_detection(rows: Sequence[Row | None], path: str | Path) -> None:
    """Per kind: the detection times [ms] of the detected manifested faults, and the share detected."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cov = coverage(rows)
    ok = [r for r in _ok(rows) if r["kind"] != NOMINAL and r["manifested"] and r["detected"]]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    names = [c["kind"] for c in cov]
    for j, kind in enumerate(names):
        times = [1e3 * r["detection_time"] for r in ok if r["kind"] == kind]
        ax1.plot(np.full(len(times), j) + np.linspace(-0.2, 0.2, len(times)), times, ".", alpha=0.6)
    ax1.set_xticks(range(len(names)), names, rotation=45, ha="right")
    ax1.axhline(0.0, color="k", lw=0.8)
    ax1.set_ylabel("detection time from manifestation [ms]")
    ax1.grid(alpha=0.3)
    ax2.bar(range(len(names)), [0.0 if math.isnan(c["detected_pct"]) else c["detected_pct"] for c in cov])
    ax2.set_xticks(range(len(names)), names, rotation=45, ha="right")
    ax2.set_ylabel("manifested faults detected [%]")
    ax2.set_ylim(0, 100)
    ax2.grid(alpha=0.3)
    fig.savefig(path, dpi=100)
    plt.close(fig)
