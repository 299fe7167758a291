"""The simplification report: the paper's Fig. 8/9 quantities for M0, M1, M2 (uncalibrated
and calibrated), measured here, beside the published ones; Fig. 5-style plots per bag."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..models import make_model
from ..models.parameters import split_overrides
from ..plotting import plot_outputs
from ..simulation import reference_clutch_cycle, simulate
from ..simulation.simulate import resimulate
from ..trace import Trace
from .indices import Deviation, deviation_of
from .size import LABELS, PAPER, QUANTITIES, WEIGHTS, SizeCounts, size_counts

PAPER_DEVIATION: dict[str, float] = {"M0": 0.029, "M1": 0.0418, "M2": 0.149}
"""The paper's total deviations chi against the measurement (Fig. 8)."""


@dataclass(frozen=True)
class Variant:
    """A model with parameter overrides (e.g. calibrated areas), labelled for tables."""

    label: str
    model: str
    overrides: Mapping[str, float]


@dataclass(frozen=True)
class Report:
    """Deviations [variant][bag], size quantities per variant and the figure paths."""

    variants: tuple[Variant, ...]
    deviations: dict[str, dict[str, Deviation]]
    sizes: dict[str, SizeCounts]
    figures: dict[str, Path]
    timed_span: float


def relative_time(variant: Variant, repeats: int = 3) -> tuple[float, float]:
    """Best-of-``repeats`` wall-clock time per simulated time [s/s] of ``variant`` on the
    reference clutch cycle (solver loop only), and the simulated span [s]."""
    p, d = split_overrides(dict(variant.overrides))
    schedule = reference_clutch_cycle()
    best = math.inf
    for _ in range(repeats):
        best = min(best, simulate(make_model(variant.model, p, d), schedule).wall_time)
    return best / schedule.t_end, schedule.t_end


def build_report(references: Mapping[str, Trace], variants: tuple[Variant, ...],
                 img_dir: str | Path) -> Report:
    """Simulate every variant on every reference (name -> trace), compute the indices,
    time the variants and plot one figure per reference into ``img_dir``."""
    deviations: dict[str, dict[str, Deviation]] = {v.label: {} for v in variants}
    figures: dict[str, Path] = {}
    for name, ref in references.items():
        traces = {"M0": ref}
        for v in variants:
            tr = resimulate(ref, v.model, v.overrides)
            deviations[v.label][name] = deviation_of(ref, tr)
            if v.label != "M0":
                traces[v.label] = tr
        figures[name] = plot_outputs(traces, name, Path(img_dir) / f"{name}.png")
    sizes: dict[str, SizeCounts] = {}
    span = math.nan
    for v in variants:
        rel, span = relative_time(v)
        p, d = split_overrides(dict(v.overrides))
        sizes[v.label] = size_counts(make_model(v.model, p, d), rel)
    return Report(variants, deviations, sizes, figures, span)


def _pct(x: float) -> str:
    return f"{100 * x:.2f}"


def _num(x: float) -> str:
    if math.isnan(x):
        return "n/a"
    return f"{x:.0f}" if float(x).is_integer() else f"{x:.3g}"


def deviation_table(report: Report) -> list[str]:
    """Markdown: chi [%] per reference bag (rows) and variant (columns); chi_p / chi_x below."""
    labels = [v.label for v in report.variants]
    lines = ["| reference bag | " + " | ".join(labels) + " |",
             "|---|" + "---:|" * len(labels)]
    bags = list(next(iter(report.deviations.values())))
    for bag in bags:
        cells = []
        for lab in labels:
            d = report.deviations[lab][bag]
            cells.append(f"{_pct(d.chi)} ({_pct(d.chi_p)} / {_pct(d.chi_x)})")
        lines.append(f"| {bag} | " + " | ".join(cells) + " |")
    paper = [f"{_pct(PAPER_DEVIATION[report_model(report, lab)])}"
             if lab in PAPER_DEVIATION else "" for lab in labels]
    lines.append("| *paper, vs. measurement* | " + " | ".join(paper) + " |")
    return lines


def report_model(report: Report, label: str) -> str:
    """The model name of variant ``label``."""
    return next(v.model for v in report.variants if v.label == label)


def size_table(report: Report) -> list[str]:
    """Markdown: the eight size quantities and xi (eq. 35), ours beside the paper's."""
    cols: list[tuple[str, str]] = []  # (kind, label or model): ours, then the paper's per model
    for v in report.variants:
        cols.append(("ours", v.label))
        last = v is report.variants[-1] or report.variants[report.variants.index(v) + 1].model != v.model
        if last:
            cols.append(("paper", v.model))
    head = [lab if kind == "ours" else f"paper {lab}" for kind, lab in cols]
    lines = ["| quantity (weight) | " + " | ".join(head) + " |", "|---|" + "---:|" * len(head)]
    for q, w in zip(QUANTITIES, WEIGHTS):
        cells = [_num(getattr(report.sizes[lab] if kind == "ours" else PAPER[lab][0], q)) for kind, lab in cols]
        lines.append(f"| {LABELS[q]} ({w:g}) | " + " | ".join(cells) + " |")
    cells = [f"{report.sizes[lab].index():.1f}" if kind == "ours"
             else f"{PAPER[lab][1]:.1f} (printed; {PAPER[lab][0].index():.1f} from its counts)"
             for kind, lab in cols]
    lines.append("| **size index xi (eq. 35)** | " + " | ".join(cells) + " |")
    return lines


def _ms_or_area(symbol: str, value: float) -> str:
    """A fitted value in the report's units: dead-times in ms, areas in mm^2, switches as is."""
    if symbol.startswith("td_"):
        return f"{value * 1e3:.2f} ms"
    if symbol == "u_fr":
        return f"{value:.0f} s/m"
    if symbol == "k_pst":
        return f"{value:.0f} Ns/m"
    return f"{value * 1e6:.4g} mm^2" if symbol.startswith("A_eff") else f"{value:g}"


def calibration_tables(cv: Mapping[str, Any], target: Mapping[str, float],
                       order: Sequence[str] = ()) -> list[str]:
    """Markdown: training / held-out chi [%] per bag and variant of a cross-validation
    summary (``cross_validation.yaml``), RMS and max rows, and the fitted parameters with
    their range over the folds; ``target``: model -> held-out chi goal [-]; bags in
    ``order`` first."""
    variants = list(cv["variants"])
    labels = [str(v["label"]) for v in variants]
    bags = sorted(variants[0]["chi_training"], key=lambda b: (list(order).index(b) if b in order else len(order), b))
    lines = ["| reference bag | " + " | ".join(f"{lab}: uncal. / training / held-out" for lab in labels) + " |",
             "|---|" + "---:|" * len(labels)]

    def cell(v: Mapping[str, Any], bag: str) -> str:
        held = v.get("chi_held_out", {}).get(bag)
        return (f"{_pct(v['chi_before'][bag])} / {_pct(v['chi_training'][bag])} / "
                + (f"**{_pct(held)}**" if held is not None else "-"))

    for bag in bags:
        lines.append(f"| {bag} | " + " | ".join(cell(v, bag) for v in variants) + " |")
    for name, agg in (("RMS", lambda x: math.sqrt(sum(c * c for c in x) / len(x))), ("max", max)):
        cells = []
        for v in variants:
            parts = [agg(list(v[k].values())) if v.get(k) else math.nan
                     for k in ("chi_before", "chi_training", "chi_held_out")]
            cells.append(" / ".join("-" if math.isnan(x) else _pct(x) for x in parts))
        lines.append(f"| *{name}* | " + " | ".join(cells) + " |")
    cells = []
    for v in variants:
        goal = target.get(str(v["model"]))
        held = v.get("chi_held_out") or {}
        cells.append(f"{sum(c <= goal for c in held.values())} of {len(held)} <= {_pct(goal)}"
                     if goal is not None and held else "")
    lines.append("| *bags meeting the held-out goal* | " + " | ".join(cells) + " |")
    lines += ["", "Fitted on all bags (the parameter file), and the range over the leave-one-out folds:", "",
              "| symbol | " + " | ".join(labels) + " |", "|---|" + "---:|" * len(labels)]
    symbols = list(dict.fromkeys(s for v in variants for s in v["parameters"]))
    for sym in symbols:
        cells = []
        for v in variants:
            if sym not in v["parameters"]:
                cells.append("")
                continue
            folds = [o[sym] for o in v.get("folds", {}).values()]
            rng = (f" ({_ms_or_area(sym, min(folds))} - {_ms_or_area(sym, max(folds))})" if folds else "")
            cells.append(_ms_or_area(sym, v["parameters"][sym]) + rng)
        lines.append(f"| `{sym}` | " + " | ".join(cells) + " |")
    return lines


HELD_OUT_GOAL: dict[str, float] = {"M1": 0.05, "M2": 0.10}
"""Held-out chi goals per model (issue 11): M1 5 %, M2 10 %."""


def render_markdown(report: Report, docs_dir: str | Path, calibration: Mapping[str, Mapping[str, float]],
                    cross_validation: Mapping[str, Any] | None = None) -> str:
    """The whole report as Markdown; figure links relative to ``docs_dir``;
    ``calibration``: label -> overrides of the calibrated variants; ``cross_validation``:
    the summary ``epc-calibrate`` wrote (its table is included when given)."""
    docs_dir = Path(docs_dir)
    out = [
        "# Simplification report: M0, M1, M2",
        "",
        "Generated by `epc-report` (do not edit by hand). Reference: M0 bags in `bags/` "
        "(`epc-make-bags`); candidates re-simulated on each bag's duty cycles and conditions.",
        "",
        "## Deviation indices (paper Fig. 8)",
        "",
        "chi (eq. 33) in % against the M0 reference bag, with (chi_p / chi_x) of eq. 34. "
        "The paper's figures are against its measurement, ours against M0 (there is no "
        "measurement here); M0 against its own bag checks the re-simulation (should be ~0). "
        "Calibrated variants here are fitted on all bags (training figures); held-out "
        "figures are in the next section.",
        "",
        *deviation_table(report),
        "",
    ]
    if cross_validation:
        best = cross_validation.get("best", {})
        out += [
            "## Calibration: effective areas and valve dead-times, cross-validated",
            "",
            "`epc-calibrate` fits each variant jointly on all reference bags "
            "(`scipy.optimize.least_squares`, trust-region reflective, bounded; sum of chi^2 over "
            "the bags) and once more for each bag on all the others (leave-one-bag-out): the "
            "**held-out** chi of a bag is that of a fit that never saw it. *areas*: the four "
            "lumped effective areas (A6); *areas + dead-times*: those and the eight valve "
            "command dead-times `td_on_*`, `td_off_*`; *coils + areas + travel times*: the valves "
            "opened and shut by M0's coil law (`valve_coils = 1`), the four areas, the armatures' "
            "travel times (one opening and one closing time per valve size, as the eight `td_*`) "
            "and for M1 its friction steepness `u_fr` (A5; docs/model_notes.md), for M2, which has no "
            "friction, its piston damping `k_pst`; *+ polytropic "
            "chamber*: that and the chamber's polytropic exponent `n_pol` in [1, kappa] (A2 relaxed: "
            "1 is the paper's isothermal chamber). In the parameter "
            "files: " + ", ".join(f"`{m}_calibrated.yaml` = {lab}" for m, lab in best.items())
            + " (the lowest RMS held-out chi of its model). chi in %.",
            "",
            *calibration_tables(cross_validation, HELD_OUT_GOAL, list(next(iter(report.deviations.values())))),
            "",
        ]
    elif calibration:
        out += ["Calibrated parameters used above:", ""]
        for label, over in calibration.items():
            vals = ", ".join(f"{k} = {_ms_or_area(k, v)}" for k, v in over.items())
            out.append(f"- {label}: {vals}")
        out.append("")
    out += [
        "## Size and complexity (paper Fig. 9, eq. 35)",
        "",
        f"Counts from each model's `structure` and `state_names`; relative computational time "
        f"= solver wall-clock time / simulated time on the reference clutch cycle "
        f"({report.timed_span:.1f} s simulated, best of 3, this machine). The paper's time "
        "units are not stated and its relative degrees are not printed (n/a); its printed "
        "xi cannot be recomputed from its printed counts, so both are given. A variant with "
        "valve dead-times counts its eight `td_*` as parameters, one with the coil law also "
        "the 17 M0 parameters it uses, U_sup and a switching term per valve: the table shows "
        "what the accuracy above costs in size.",
        "",
        *size_table(report),
        "",
        "## Figures (paper Fig. 5 style)",
        "",
    ]
    for name, path in report.figures.items():
        full = Path(path).resolve()
        rel = full.relative_to(docs_dir.resolve()) if full.is_relative_to(docs_dir.resolve()) else path
        out += [f"### {name}", "", f"![{name}]({rel})", ""]
    return "\n".join(out)
