"""Held set-points under loop delay, with and without the hold's breakaway by pressure
(``ControllerParams.t_break``; docs/controller_figures.md, "Pressure hold").

72 offline holds per plant, each run twice in this script (``t_break`` 0: the trim alone, the
baseline; and the default): set-points 4, 8, 12, 16 mm from rest, 16 -> 8 mm and 12 -> 3 mm,
sample interval 1 and 2 ms, loop delay 0, 2 and 4 ms with jitter 0.9 of the interval, seeds 0
and 1; held 4 s. Prints, over 2-4 s, the largest and the RMS mean offset from the set-point,
the largest peak to peak, and how many holds end more than 0.2 mm off.

Run: ``python test/benchmarks/hold_breakaway.py [M0 M1]`` (about 1 min per plant here).
"""

from __future__ import annotations

import itertools
import sys

import numpy as np

from epc_ros.control import ControllerParams, PositionController, run_closed_loop
from epc_ros.control.closed_loop import hold_state
from epc_ros.models import make_model

MOVES = ((0.0, 4e-3), (0.0, 8e-3), (0.0, 12e-3), (0.0, 16e-3), (16e-3, 8e-3), (12e-3, 3e-3))
"""(from, to) [m]."""


def holds(model: str, t_break: float) -> tuple[np.ndarray, np.ndarray]:
    """Mean offset [m] and peak to peak [m] over 2-4 s of every hold case."""
    plant = make_model(model)
    offsets, spans = [], []
    for (x0, x1), dt, delay, seed in itertools.product(MOVES, (1e-3, 2e-3), (0.0, 2e-3, 4e-3), (0, 1)):
        res = run_closed_loop(plant, PositionController(ControllerParams(t_break=t_break)),
                              lambda t, x0=x0, x1=x1: x1 if t >= 0.05 else x0, 4.0, dt, delay=delay,
                              jitter=0.9 * dt, seed=seed, x0=hold_state(plant, x0) if x0 else None)
        late = res.t >= 2.0
        offsets.append(np.mean(res.x_pst[late]) - x1)
        spans.append(np.ptp(res.x_pst[late]))
    return np.array(offsets), np.array(spans)


def main(models: list[str]) -> None:
    default = ControllerParams().t_break
    print(f"| plant | t_break [s] | max offset [mm] | RMS offset [mm] | max p-p [mm] | holds > 0.2 mm off (of {len(MOVES) * 12}) |")
    print("|---|---|---|---|---|---|")
    for model in models:
        for t_break in (0.0, default):
            off, span = holds(model, t_break)
            print(f"| {model} | {t_break:g} | {np.abs(off).max() * 1e3:.3f} | {np.sqrt(np.mean(off**2)) * 1e3:.3f} "
                  f"| {span.max() * 1e3:.3f} | {np.count_nonzero(np.abs(off) > 0.2e-3)} |", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:] or ["M0", "M1"])
