"""Closed-loop figures of the M2-based controller (issue 5), printed as Markdown tables.

For each plant (M0, M1, M2) and case (nominal; p_sup 6 and 10 bar; clutch load F_l scaled
+-20 %, plant only): RMS/max error over the ``clutch_engagement`` profile against the
filtered reference x_r and against the raw set-point x_ref, settling of the 5 mm step
(``step_5mm``) within +-0.25 and +-0.5 mm, valve switchings. Then constant set-point holds
(0 -> 8 mm, 3 -> 8 mm, 0 -> 15 mm; windows 2-4 s and 4-6 s): position peak-to-peak, duty changes per
second, offset. Default ControllerParams throughout; the controller keeps the nominal model.

Then the real-time loop's delay and jitter (issue 8; ``run_closed_loop(delay=, jitter=)``):
RMS errors on ``clutch_engagement`` and ``clutch_ramps`` in lockstep and with loop delays of
1, 2 and 3 ms and 0.5 ms jitter (3 seeds each), for the default parameters and with the delay
compensation ``t_delay`` = 2 ms; constant set-points held 4 s with delay, last 2 s.

Run: ``python test/benchmarks/closed_loop_figures.py [--delay-only]`` (about 30 s here with the
compiled models; ``--delay-only`` prints the delay tables alone).
"""

from __future__ import annotations

import sys

import numpy as np

from epc_ros.control import ControllerParams, PositionController, replace_params
from epc_ros.control.closed_loop import figures, run_closed_loop, settling_time
from epc_ros.control.profiles import clutch_engagement, clutch_ramps, from_knots, step_5mm
from epc_ros.models import make_model
from epc_ros.models.parameters import Disturbances, Parameters, replace

CASES: dict[str, tuple[dict[str, float], dict[str, float]]] = {
    "nominal": ({}, {}),
    "p_sup=6e5": ({}, {"p_sup": 6e5}),
    "p_sup=10e5": ({}, {"p_sup": 10e5}),
    **{
        f"F_l {'+' if s > 1 else '-'}20%": ({f"a{k}": s * getattr(Parameters(), f"a{k}") for k in range(4)}, {})
        for s in (1.2, 0.8)
    },
}


def plant(name: str, case: str):
    p_ov, d_ov = CASES[case]
    return make_model(name, replace(Parameters(), p_ov), replace(Disturbances(), d_ov))


def profile_row(name: str, case: str) -> str:
    prof, step = clutch_engagement(), step_5mm()
    res = run_closed_loop(plant(name, case), PositionController(), prof, prof.t_end)
    fig = figures(res)
    res_s = run_closed_loop(plant(name, case), PositionController(), step, step.t_end)
    ts = [settling_time(res_s, 0.4, band) * 1e3 for band in (0.25e-3, 0.5e-3)]
    return (f"| {name} | {case} | {fig.rms_error * 1e3:.3f} | {fig.max_error * 1e3:.3f} | "
            f"{fig.rms_error_set * 1e3:.2f} | {ts[0]:.0f} / {ts[1]:.0f} | {fig.switches} |")


def hold_row(name: str, x_from: float, x_to: float) -> str:
    prof = from_knots([(0.0, x_from), (0.05, x_from), (0.051, x_to), (6.0, x_to)])
    res = run_closed_loop(make_model(name), PositionController(), prof, 6.0)
    cells = []
    for a, b in ((2.0, 4.0), (4.0, 6.0)):
        w = (res.t >= a) & (res.t < b)
        changes = np.count_nonzero(np.any(np.diff(res.duty[w], axis=0) != 0.0, axis=1)) / (b - a)
        cells.append(f"{np.ptp(res.x_pst[w]) * 1e3:.3f} | {changes:.1f}")
    return (f"| {name} | {x_from * 1e3:.0f} -> {x_to * 1e3:.0f} mm | {' | '.join(cells)} | "
            f"{abs(res.x_pst[-1] - x_to) * 1e3:.3f} |")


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


def main() -> None:
    if "--delay-only" in sys.argv[1:]:
        delay_tables()
        return
    print("| plant | case | RMS e [mm] | max e [mm] | RMS vs set-point [mm] "
          "| 5 mm step settling ±0.25 / ±0.5 mm [ms] | switchings |")
    print("|---|---|---|---|---|---|---|")
    for name in ("M0", "M1", "M2"):
        for case in CASES:
            print(profile_row(name, case), flush=True)
    print()
    print("| plant | hold | p-p 2-4 s [mm] | duty changes/s 2-4 s | p-p 4-6 s [mm] | duty changes/s 4-6 s "
          "| offset at 6 s [mm] |")
    print("|---|---|---|---|---|---|---|")
    for name in ("M0", "M1", "M2"):
        for x_from, x_to in ((0.0, 8e-3), (3e-3, 8e-3), (0.0, 15e-3)):
            print(hold_row(name, x_from, x_to), flush=True)
    print()
    delay_tables()


if __name__ == "__main__":
    main()
