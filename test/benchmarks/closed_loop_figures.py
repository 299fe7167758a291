"""Closed-loop figures of the M2-based controller, printed as Markdown tables (docs/controller_figures.md).

1. ``clutch_ramps`` (issue 12): RMS |x_pst - x_ref| against the raw set-point for M0, M1, M2 at the
   defaults and M0 at 6 and 10 bar, beside the *physically rate-limited bound*: the set-point passed
   through a rate limiter whose speeds are the plant's own open-loop speeds with all load / all exhaust
   valves open (``epc_ros.control.closed_loop.rate_limited_bound``, as a function of x_pst), i.e. what an actuator that always moves at
   full flow in the right direction, with no delay and no friction transient, would reach. Also the
   RMS error against the shaped reference x_r, the lag on the slow ramp (8 -> 3 mm at 6.25 mm/s), and
   the valve switchings; beside it the *causal bound* (``causal_bound``: each move from the plant's hold
   state, full valves from its first sample, free braking), then the same with set-point preview
   (``t_preview`` 0.02-0.15 s), its 5 mm step and its constant set-points.
2. Robustness on ``clutch_ramps`` (M0, M1; the controller keeps its nominal model): p_sup 6-10 bar,
   clutch load F_l +-20 % (a0..a3 scaled), sensor noise, 2 ms loop delay with 0.5 ms jitter; and the
   5 mm step 3 -> 8 mm: settling into +-0.25 / +-0.5 mm and the offset at the end.
3. Constant set-points held 6 s (no limit cycle): position p-p and duty changes per second.
4. ``clutch_engagement`` (issue 5's profile) and the loop-delay tables (issue 8).

Run: ``python test/benchmarks/closed_loop_figures.py [--ramps-only] [--preview-only] [--plots DIR]`` (about 1 min here with
the compiled models; ``--ramps-only``: the clutch_ramps, robustness and preview tables; ``--preview-only``: the
preview tables, about 2 min); ``--plots`` writes ``DIR/controller_ramps_{M0,M1}.png`` (x_ref, the shaped reference
x_r and x_pst; p_ch; duty cycles) and ``DIR/controller_ramps_M1_preview.png`` (M1 with ``t_preview`` = 0.1 s).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from epc_ros.control import ControllerParams, PositionController, replace_params
from epc_ros.control.closed_loop import (
    ClosedLoopResult,
    bound_rms,
    causal_bound_rms,
    figures,
    run_closed_loop,
    settling_time,
)
from epc_ros.control.profiles import clutch_engagement, clutch_ramps, from_knots, step_5mm
from epc_ros.models import make_model
from epc_ros.models.base import Model
from epc_ros.models.parameters import Disturbances, Parameters, replace

SLOW_RAMP = (1.3, 1.85, -5e-3 / 0.8)
"""Window [s] of ``clutch_ramps``' slow clutching ramp (after its start transient) and its slope [m/s]."""


def load_scaled(s: float) -> dict[str, float]:
    return {f"a{k}": s * getattr(Parameters(), f"a{k}") for k in range(4)}


CASES: dict[str, tuple[dict[str, float], dict[str, float], dict[str, float]]] = {
    # name: (plant parameters, plant disturbances, run_closed_loop timing/noise)
    "nominal": ({}, {}, {}),
    **{f"p_sup={b} bar": ({}, {"p_sup": b * 1e5}, {}) for b in (6, 7, 8, 9, 10)},
    "F_l +20%": (load_scaled(1.2), {}, {}),
    "F_l -20%": (load_scaled(0.8), {}, {}),
    "noise 0.02 bar, 20 um": ({}, {}, {"noise_p": 2e3, "noise_x": 20e-6}),
    "delay 2 ms, jitter 0.5 ms": ({}, {}, {"delay": 2e-3, "jitter": 5e-4}),
}


def plant(name: str, case: str) -> Model:
    p_ov, d_ov, _ = CASES[case]
    return make_model(name, replace(Parameters(), p_ov), replace(Disturbances(), d_ov))


def slow_ramp_lag(res: ClosedLoopResult) -> float:
    """Mean lag [s] of x_pst behind the slow clutching ramp of clutch_ramps (mean offset / slope)."""
    a, b, slope = SLOW_RAMP
    m = (res.t > a) & (res.t < b)
    return float(np.mean(res.x_pst[m] - res.x_set[m]) / slope)


def ramps_run(name: str, case: str, t_preview: float = 0.0) -> ClosedLoopResult:
    prof = clutch_ramps()
    cp = replace_params(ControllerParams(), {"t_preview": t_preview})
    return run_closed_loop(plant(name, case), PositionController(cp), prof, prof.t_end, **CASES[case][2])


PREVIEWS = (0.0, 0.02, 0.05, 0.08, 0.1, 0.15)
"""Set-point preview lengths [s] of the preview table."""


# ------------------------------------------------------------------ tables
def ramps_row(name: str, case: str) -> str:
    res = ramps_run(name, case)
    fig = figures(res)
    bound = bound_rms(plant(name, case), clutch_ramps())
    causal = causal_bound_rms(plant(name, case), clutch_ramps())
    return (f"| {name} | {case} | {fig.rms_error_set * 1e3:.3f} | {causal * 1e3:.3f} | {bound * 1e3:.3f} | "
            f"{fig.rms_error_set / bound:.2f} | {fig.rms_error * 1e3:.3f} | {slow_ramp_lag(res) * 1e3:.1f} | "
            f"{fig.switches} |")


def preview_rows(name: str, case: str) -> list[str]:
    """clutch_ramps with each preview length: RMS vs set-point and vs x_r, slow-ramp lag, switchings."""
    causal = causal_bound_rms(plant(name, case), clutch_ramps())
    rows = []
    for t_preview in PREVIEWS:
        res = ramps_run(name, case, t_preview)
        fig = figures(res)
        rows.append(f"| {name} | {case} | {t_preview * 1e3:g} | {fig.rms_error_set * 1e3:.3f} | {causal * 1e3:.3f} | "
                    f"{fig.rms_error * 1e3:.3f} | {slow_ramp_lag(res) * 1e3:.1f} | {fig.switches} |")
    return rows


def step_cells(name: str, case: str, t_preview: float = 0.0) -> str:
    step = step_5mm(0.4, 1.5)
    cp = replace_params(ControllerParams(), {"t_preview": t_preview})
    res = run_closed_loop(plant(name, case), PositionController(cp), step, step.t_end, **CASES[case][2])
    ts = [settling_time(res, 0.4, band) * 1e3 for band in (0.25e-3, 0.5e-3)]
    return f"{ts[0]:.0f} / {ts[1]:.0f} | {(res.x_pst[-1] - 8e-3) * 1e3:+.3f}"


def robustness_row(name: str, case: str) -> str:
    res = ramps_run(name, case)
    fig = figures(res)
    bound = bound_rms(plant(name, case), clutch_ramps())
    return (f"| {name} | {case} | {fig.rms_error_set * 1e3:.3f} | {bound * 1e3:.3f} | {fig.rms_error * 1e3:.3f} | "
            f"{slow_ramp_lag(res) * 1e3:.1f} | {step_cells(name, case)} | {fig.switches} |")


def hold_row(name: str, x_from: float, x_to: float, t_preview: float = 0.0) -> str:
    prof = from_knots([(0.0, x_from), (0.05, x_from), (0.051, x_to), (6.0, x_to)])
    cp = replace_params(ControllerParams(), {"t_preview": t_preview})
    res = run_closed_loop(make_model(name), PositionController(cp), prof, 6.0)
    cells = []
    for a, b in ((2.0, 4.0), (4.0, 6.0)):
        w = (res.t >= a) & (res.t < b)
        changes = np.count_nonzero(np.any(np.diff(res.duty[w], axis=0) != 0.0, axis=1)) / (b - a)
        cells.append(f"{np.ptp(res.x_pst[w]) * 1e3:.3f} | {changes:.1f}")
    return (f"| {name} | {x_from * 1e3:.0f} -> {x_to * 1e3:.0f} mm | {' | '.join(cells)} | "
            f"{abs(res.x_pst[-1] - x_to) * 1e3:.3f} |")


def engagement_row(name: str, case: str) -> str:
    prof = clutch_engagement()
    fig = figures(run_closed_loop(plant(name, case), PositionController(), prof, prof.t_end))
    return (f"| {name} | {case} | {fig.rms_error * 1e3:.3f} | {fig.max_error * 1e3:.3f} | "
            f"{fig.rms_error_set * 1e3:.2f} | {fig.switches} |")


DELAYS = (1e-3, 2e-3, 3e-3)
JITTER = 5e-4
SEEDS = (0, 1, 2)
TUNINGS = {"default": {}, "t_delay 2 ms": {"t_delay": 2e-3}}


def delay_row(name: str, profile, tuning: str) -> str:
    """Lockstep RMS e / vs set-point, then per delay the mean (max) over the seeds [mm]."""
    cp = replace_params(ControllerParams(), TUNINGS[tuning])
    prof = profile()

    def run(delay: float, seed: int):
        return figures(run_closed_loop(make_model(name), PositionController(cp), prof, prof.t_end,
                                       delay=delay, jitter=JITTER if delay else 0.0, seed=seed))

    base = run(0.0, 0)
    cells = [f"{base.rms_error * 1e3:.3f} / {base.rms_error_set * 1e3:.2f}"]
    worst = 0.0
    for delay in DELAYS:
        figs = [run(delay, seed) for seed in SEEDS]
        e = np.array([f.rms_error for f in figs]) * 1e3
        es = np.array([f.rms_error_set for f in figs]) * 1e3
        cells.append(f"{e.mean():.3f} ({e.max():.3f}) / {es.mean():.2f}")
        if delay == 2e-3:
            worst = max(np.max(np.abs(e - base.rms_error * 1e3)), np.max(np.abs(es - base.rms_error_set * 1e3)))
    return f"| {name} | {prof.name} | {tuning} | {' | '.join(cells)} | {worst:.3f} |"


def delay_hold_row(name: str, x_from: float, x_to: float) -> str:
    """Set-point held 4 s with each delay (seed 0): p-p and mean offset over 2-4 s [mm], duty changes/s."""
    prof = from_knots([(0.0, x_from), (0.05, x_from), (0.051, x_to), (4.0, x_to)])
    cells = []
    for delay in (0.0, *DELAYS):
        res = run_closed_loop(make_model(name), PositionController(), prof, 4.0, delay=delay,
                              jitter=JITTER if delay else 0.0, seed=0)
        w = res.t >= 2.0
        changes = np.count_nonzero(np.any(np.diff(res.duty[w], axis=0) != 0.0, axis=1)) / 2.0
        cells.append(f"{np.ptp(res.x_pst[w]) * 1e3:.3f} / {(np.mean(res.x_pst[w]) - x_to) * 1e3:+.3f} / {changes:.0f}")
    return f"| {name} | {x_from * 1e3:.0f} -> {x_to * 1e3:.0f} mm | {' | '.join(cells)} |"


def preview_tables() -> None:
    print("clutch_ramps with set-point preview (t_preview [ms]; 0 = off, the causal controller):"
          " RMS |x_pst - x_ref| [mm] against the causal bound")
    print()
    print("| plant | case | preview [ms] | RMS vs set-point [mm] | causal bound [mm] | RMS vs x_r [mm] | "
          "slow-ramp lag [ms] | switchings |")
    print("|---|---|---|---|---|---|---|---|")
    for name, case in (("M1", "nominal"), ("M0", "nominal"), ("M0", "p_sup=6 bar"), ("M0", "p_sup=10 bar"),
                       ("M2", "nominal"), ("M1", "delay 2 ms, jitter 0.5 ms")):
        for row in preview_rows(name, case):
            print(row, flush=True)
    print()
    print("With preview 0.1 s: 5 mm step 3 -> 8 mm at 0.4 s (settling ±0.25 / ±0.5 mm [ms] | offset at 1.5 s [mm])")
    print()
    print("| plant | step settling ±0.25 / ±0.5 mm [ms] | step offset at 1.5 s [mm] |")
    print("|---|---|---|")
    for name in ("M0", "M1"):
        print(f"| {name} | {step_cells(name, 'nominal', 0.1)} |", flush=True)
    print()
    print("With preview 0.1 s: constant set-points held 6 s")
    print()
    print("| plant | hold | p-p 2-4 s [mm] | duty changes/s 2-4 s | p-p 4-6 s [mm] | duty changes/s 4-6 s "
          "| offset at 6 s [mm] |")
    print("|---|---|---|---|---|---|---|")
    for name in ("M0", "M1"):
        for x_from, x_to in ((0.0, 8e-3), (3e-3, 8e-3), (0.0, 15e-3)):
            print(hold_row(name, x_from, x_to, 0.1), flush=True)


def ramps_tables() -> None:
    print("clutch_ramps: RMS |x_pst - x_ref| [mm] against the causal bound and the physically rate-limited bound")
    print()
    print("| plant | case | RMS vs set-point [mm] | causal bound [mm] | rate-limited bound [mm] | ratio | "
          "RMS vs x_r [mm] | slow-ramp lag [ms] | switchings |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name, case in (("M0", "nominal"), ("M0", "p_sup=6 bar"), ("M0", "p_sup=10 bar"), ("M1", "nominal"),
                       ("M2", "nominal")):
        print(ramps_row(name, case), flush=True)
    print()
    print("Robustness on clutch_ramps (plant changed, controller nominal); 5 mm step 3 -> 8 mm at 0.4 s")
    print()
    print("| plant | case | RMS vs set-point [mm] | bound [mm] | RMS vs x_r [mm] | slow-ramp lag [ms] | "
          "step settling ±0.25 / ±0.5 mm [ms] | step offset at 1.5 s [mm] | switchings |")
    print("|---|---|---|---|---|---|---|---|---|")
    for name in ("M0", "M1"):
        for case in CASES:
            print(robustness_row(name, case), flush=True)


def delay_tables() -> None:
    print("RMS e / RMS vs set-point [mm]; with delay: mean (max) over 3 seeds of RMS e / mean RMS vs set-point;"
          " last column: largest change against lockstep at 2 ms (either measure, any seed)")
    print()
    print("| plant | profile | tuning | lockstep | delay 1 ms | delay 2 ms | delay 3 ms | max change at 2 ms [mm] |")
    print("|---|---|---|---|---|---|---|---|")
    for name in ("M0", "M1"):
        for profile in (clutch_engagement, clutch_ramps):
            for tuning in TUNINGS:
                print(delay_row(name, profile, tuning), flush=True)
    print()
    print("Held set-points (default tuning), over 2-4 s: p-p [mm] / mean - set-point [mm] / duty changes per s")
    print()
    print("| plant | hold | lockstep | delay 1 ms | delay 2 ms | delay 3 ms |")
    print("|---|---|---|---|---|---|")
    for name in ("M0", "M1"):
        for x_from, x_to in ((0.0, 3e-3), (0.0, 8e-3), (3e-3, 8e-3), (0.0, 15e-3)):
            print(delay_hold_row(name, x_from, x_to), flush=True)


def plots(folder: Path) -> None:
    from epc_ros.plotting import plot_closed_loop

    folder.mkdir(parents=True, exist_ok=True)
    for name in ("M0", "M1"):
        path = folder / f"controller_ramps_{name}.png"
        plot_closed_loop(ramps_run(name, "nominal"), path, f"{name}: clutch_ramps, default ControllerParams")
        print(f"wrote {path}", file=sys.stderr)
    path = folder / "controller_ramps_M1_preview.png"
    plot_closed_loop(ramps_run("M1", "nominal", 0.1), path, "M1: clutch_ramps, t_preview = 0.1 s")
    print(f"wrote {path}", file=sys.stderr)


def main(argv: list[str]) -> None:
    if "--plots" in argv:
        plots(Path(argv[argv.index("--plots") + 1]))
    if "--preview-only" in argv:
        preview_tables()
        return
    ramps_tables()
    print()
    preview_tables()
    if "--ramps-only" in argv:
        return
    print()
    print("| plant | hold | p-p 2-4 s [mm] | duty changes/s 2-4 s | p-p 4-6 s [mm] | duty changes/s 4-6 s "
          "| offset at 6 s [mm] |")
    print("|---|---|---|---|---|---|---|")
    for name in ("M0", "M1", "M2"):
        for x_from, x_to in ((0.0, 8e-3), (3e-3, 8e-3), (0.0, 15e-3)):
            print(hold_row(name, x_from, x_to), flush=True)
    print()
    print("clutch_engagement (steps): RMS / max |x_pst - x_r|, RMS |x_pst - x_ref| [mm]")
    print()
    print("| plant | case | RMS e [mm] | max e [mm] | RMS vs set-point [mm] | switchings |")
    print("|---|---|---|---|---|---|")
    for name in ("M0", "M1", "M2"):
        for case in ("nominal", "p_sup=6 bar", "p_sup=10 bar", "F_l +20%", "F_l -20%"):
            print(engagement_row(name, case), flush=True)
    print()
    delay_tables()


if __name__ == "__main__":
    main(sys.argv[1:])
