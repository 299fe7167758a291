"""``epc-closed-loop``: the M2-based position controller on a plant model, offline (no ROS).

Runs an x_ref profile (named, or a ``t,x_ref`` CSV) and a 5 mm step on the chosen model and
prints the closed-loop figures: RMS and max tracking error, settling time, switch count.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import numpy as np

from ..control import PROFILES, ControllerParams, PositionController, XRefProfile, replace_params
from ..control.closed_loop import (
    ClosedLoopResult,
    bound_rms,
    causal_bound_rms,
    figures,
    run_closed_loop,
    settling_time,
)
from ..control.profiles import ProfileError, step_5mm
from ..faults.scenario import load_scenario
from ..io.atomic import atomic_text
from ..models import MODELS, ParameterError, make_model
from ..models.parameters import parse_assignments, split_overrides
from ..plotting import plot_closed_loop
from ..simulation.simulate import check_horizon
from .common import OneLineParser, UsageError, fault_commands, guarded, output_file, seconds

PROG = "epc-closed-loop"

STEP_BAND = 0.25e-3
"""Settling band of the 5 mm step [m] (5 %)."""

MAX_DELAY = 1.0
"""Longest --delay [s]: a loop delay beyond a second is no control loop."""
MAX_NOISE_P = 1e6
"""Largest --noise-p standard deviation [Pa] (10 bar, above any chamber pressure)."""
MAX_NOISE_X = 0.1
"""Largest --noise-x standard deviation [m] (100 mm, above the piston stroke)."""


def _parser() -> OneLineParser:
    ap = OneLineParser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="M1", choices=sorted(MODELS), help="plant model (default M1)")
    ap.add_argument("--profile", default="clutch_engagement",
                    help=f"named profile ({', '.join(PROFILES)}) or a t,x_ref CSV file")
    ap.add_argument("--t-end", type=float, default=None, help="end time [s] (default: profile end)")
    ap.add_argument("--dt", type=float, default=1e-3, help="controller sample time [s] (default 0.001)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="override a plant parameter or disturbance (EPC_MODEL.md symbol)")
    ap.add_argument("--ctl", action="append", default=[], metavar="NAME=VALUE",
                    help="override a ControllerParams field")
    ap.add_argument("--preview", type=float, default=None, metavar="SECONDS",
                    help="set-point preview: the controller is also given the profile this far ahead"
                         " (the ControllerParams field t_preview, in [0, 0.2]; default: its value, 0 = off)")
    ap.add_argument("--noise-p", type=float, default=0.0, help=f"pressure noise std [Pa], at most {MAX_NOISE_P:g}")
    ap.add_argument("--noise-x", type=float, default=0.0, help=f"position noise std [m], at most {MAX_NOISE_X:g}")
    ap.add_argument("--delay", type=float, default=0.0, metavar="SECONDS",
                    help=f"loop delay: duty cycles act this long after the sample [s], at most {MAX_DELAY:g}"
                         " (default 0: lockstep)")
    ap.add_argument("--jitter", type=float, default=0.0, metavar="SECONDS",
                    help="uniform [0, jitter] receipt latency of each sample and of each duty's action [s], < dt")
    ap.add_argument("--faults", type=Path, default=None, metavar="F.yaml",
                    help="fault scenario on the plant (docs/faults.md), in both runs; the profile run's"
                         " fault events are printed, --out gets p_meas,x_meas (what the controller saw)")
    ap.add_argument("--command", action="append", default=[], metavar="ID=on@T",
                    help="with --faults: activate (on) or clear (off) fault ID at the first sample at or after T [s]"
                         " (repeatable)")
    ap.add_argument("--no-step", action="store_true", help="skip the 5 mm step run")
    ap.add_argument("--out", type=Path, default=None, help="CSV of the profile run")
    ap.add_argument("--plot", type=Path, default=None, help="PNG of x_ref vs x_pst")
    return ap


def load_profile(name: str) -> XRefProfile:
    """Named profile or ``t,x_ref`` CSV; raises ProfileError."""
    if name in PROFILES:
        return PROFILES[name]()
    if not Path(name).exists():
        raise ProfileError(f"--profile: neither a named profile ({', '.join(PROFILES)}) nor a file: {name}")
    return XRefProfile.from_csv(name)


def _controller_overrides(items: list[str]) -> ControllerParams:
    values: dict[str, object] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep:
            raise ParameterError(f"--ctl expects NAME=VALUE, got {item!r}")
        values[name.strip()] = text.strip()  # converted to each field's type by replace_params
    return replace_params(ControllerParams(), values)


def write_result_csv(res: ClosedLoopResult, path: Path) -> None:
    """Columns t,x_set,x_r,p_ch,x_pst,v_pst,v_hat,F_d_hat,sigma_v,sl,bl,se,be (SI), then
    p_meas,x_meas for a run with faults."""
    cols = ("t", "x_set", "x_r", "p_ch", "x_pst", "v_pst", "v_hat", "F_d_hat", "sigma_v")
    meas = () if res.p_meas is None else ("p_meas", "x_meas")
    data = np.column_stack([getattr(res, c) for c in cols] + [res.duty] + [getattr(res, c) for c in meas])
    with atomic_text(path) as fh:
        w = csv.writer(fh)
        w.writerow(cols + ("sl", "bl", "se", "be") + meas)
        w.writerows(data.tolist())


def run(argv: list[str] | None = None) -> int:
    """Run the tool on ``argv``; its exit status (errors: one stderr line, status 2)."""
    return guarded(PROG, _run, argv)


def _check_flags(args: argparse.Namespace) -> None:
    """Raise UsageError for a flag value out of its range."""
    if not (math.isfinite(args.dt) and args.dt > 0):
        raise UsageError(f"--dt must be a finite number of seconds > 0, got {args.dt}")
    seconds("--delay", args.delay, low=0.0, high=MAX_DELAY, low_open=False)
    seconds("--jitter", args.jitter, low=0.0, high=args.dt, low_open=False)
    if not args.jitter < args.dt:
        raise UsageError(f"--jitter must be < --dt ({args.dt:g} s), got {args.jitter}")
    for flag, value, high, unit in (("--noise-p", args.noise_p, MAX_NOISE_P, "Pa"),
                                    ("--noise-x", args.noise_x, MAX_NOISE_X, "m")):
        if not (math.isfinite(value) and 0.0 <= value <= high):
            raise UsageError(f"{flag}={value!r} {unit} is outside [0, {high:g}] {unit}")
    for flag, path in (("--out", args.out), ("--plot", args.plot)):
        if path is not None:
            output_file(flag, path)


def _run(argv: list[str] | None) -> int:
    args = _parser().parse_args(argv)
    _check_flags(args)
    scenario = None if args.faults is None else load_scenario(args.faults)
    timing = {"noise_p": args.noise_p, "noise_x": args.noise_x, "delay": args.delay, "jitter": args.jitter,
              "faults": scenario, "fault_commands": fault_commands(scenario, args.command)}
    p, d = split_overrides(parse_assignments(args.set))
    cp = _controller_overrides(args.ctl + ([] if args.preview is None else [f"t_preview={args.preview!r}"]))
    profile = load_profile(args.profile)
    t_end = profile.t_end if args.t_end is None else args.t_end
    try:
        check_horizon(t_end, args.dt, ("--t-end", "--dt"))
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    res = run_closed_loop(make_model(args.model, p, d), PositionController(cp), profile, t_end, args.dt, **timing)
    fig = figures(res)
    loop = f", delay {args.delay * 1e3:g} ms, jitter {args.jitter * 1e3:g} ms" if args.delay or args.jitter else ""
    print(f"model {args.model}, profile {profile.name}, {t_end:g} s{loop}, wall {res.wall_time:.2f} s")
    print(f"  RMS |x_pst - x_r|   {fig.rms_error * 1e3:8.3f} mm")
    print(f"  max |x_pst - x_r|   {fig.max_error * 1e3:8.3f} mm")
    bound = bound_rms(make_model(args.model, p, d), profile, t_end)
    causal = causal_bound_rms(make_model(args.model, p, d), profile, t_end)
    preview = f", preview {cp.t_preview * 1e3:g} ms" if cp.t_preview > 0.0 else ""
    print(f"  RMS |x_pst - x_ref| {fig.rms_error_set * 1e3:8.3f} mm{preview}"
          f" (causal bound {causal * 1e3:.3f} mm: full valves from each move's first sample;"
          f" rate-limited bound {bound * 1e3:.3f} mm)")
    print(f"  valve switchings    {fig.switches:8d}")
    for event in res.events:
        if event.state != "armed":
            print(f"  {event.describe()}")
    if not args.no_step:
        step = step_5mm()
        res_s = run_closed_loop(make_model(args.model, p, d), PositionController(cp), step, step.t_end,
                                args.dt, **timing)
        ts = settling_time(res_s, 0.4, STEP_BAND)
        print(f"  5 mm step settling  {ts * 1e3:8.0f} ms (band +-{STEP_BAND * 1e3:g} mm)")
    if args.out is not None:
        write_result_csv(res, args.out)
    if args.plot is not None:
        plot_closed_loop(res, args.plot, f"{args.model}: {profile.name}")
    return 0


def main(argv: list[str] | None = None) -> None:
    """Console entry point."""
    sys.exit(run(argv))


if __name__ == "__main__":
    main()
