"""Closed-loop figures of the M2-based controller (issue 5), printed as Markdown tables.

For each plant (M0, M1, M2) and case (nominal; p_sup 6 and 10 bar; clutch load F_l scaled
+-20 %, plant only): RMS/max error over the ``clutch_engagement`` profile against the
filtered reference x_r and against the raw set-point x_ref, settling of the 5 mm step
(``step_5mm``) within +-0.25 and +-0.5 mm, valve switchings. Then constant set-point holds
(0 -> 8 mm, 3 -> 8 mm, 0 -> 15 mm; windows 2-4 s and 4-6 s): position peak-to-peak, duty changes per
second, offset. Default ControllerParams throughout; the controller keeps the nominal model.

Run: ``python test/benchmarks/closed_loop_figures.py`` (about a minute).
"""

from __future__ import annotations

import numpy as np

from epc_ros.control import PositionController
from epc_ros.control.closed_loop import figures, run_closed_loop, settling_time
from epc_ros.control.profiles import clutch_engagement, from_knots, step_5mm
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


def main() -> None:
    print("| plant | case | RMS e [mm] | max e [mm] | RMS vs set-point [mm] | 5 mm step settling ±0.25 / ±0.5 mm [ms] | switchings |")
    print("|---|---|---|---|---|---|---|")
    for name in ("M0", "M1", "M2"):
        for case in CASES:
            print(profile_row(name, case), flush=True)
    print()
    print("| plant | hold | p-p 2-4 s [mm] | duty changes/s 2-4 s | p-p 4-6 s [mm] | duty changes/s 4-6 s | offset at 6 s [mm] |")
    print("|---|---|---|---|---|---|---|")
    for name in ("M0", "M1", "M2"):
        for x_from, x_to in ((0.0, 8e-3), (3e-3, 8e-3), (0.0, 15e-3)):
            print(hold_row(name, x_from, x_to), flush=True)


if __name__ == "__main__":
    main()
