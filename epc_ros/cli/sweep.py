"""``epc-sweep``: many offline scenarios (a grid of overrides) on a Dask cluster, one row each.

Each grid row is one ``epc-sim`` run (or, with ``--closed-loop``, one ``epc-closed-loop``
run) reduced to its figures; rows go to RESULTS.csv in grid order as they finish. Ctrl-C or
SIGTERM leaves the finished rows there; the same command again computes only the rest.
Bad arguments or grid: one line on stderr, exit status 2, no output file.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path
from typing import Any

from ..control.profiles import ProfileError
from ..evaluation import DeviationError
from ..io.atomic import remembered_interrupts
from ..io.bag_meta import BagError
from ..models import MODELS, ParameterError
from ..models.parameters import parse_assignments, split_overrides
from ..oneline import fail
from ..simulation import DutySchedule, ScheduleError
from ..sweep import GridError, ResultsFile, ResumeError, SweepResult, SweepSpec, load_grid, run_sweep
from ..sweep.plot import plot_sweep
from .closed_loop import load_profile
from .common import OneLineParser
from .engine import add_engine_options, check_engine_options, run_on_engine, summary
from .eval import load_trace

PROG = "epc-sweep"


def _parser() -> OneLineParser:
    ap = OneLineParser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("--model", required=True, choices=sorted(MODELS), help="model of every scenario")
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--duty", type=Path, help="duty schedule CSV t,sl,bl,se,be (open loop, as epc-sim)")
    src.add_argument("--closed-loop", metavar="PROFILE",
                     help="x_ref profile (a name of epc-closed-loop --profile, or a t,x_ref CSV): "
                          "the controller in the loop")
    ap.add_argument("--grid", required=True, type=Path,
                    help="CSV: a header of EPC_MODEL.md symbols, a row per scenario")
    ap.add_argument("--out", required=True, type=Path, help="results CSV (resumed if it holds part of this sweep)")
    ap.add_argument("--t-end", type=float, default=None,
                    help="end time [s] (default: the schedule's or profile's)")
    ap.add_argument("--dt-out", type=float, default=1e-3,
                    help="output interval of open-loop runs [s] (default 0.001)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="override a symbol in every scenario (grid columns may not repeat it)")
    ap.add_argument("--reference", type=Path, default=None,
                    help="bag or trace CSV: adds chi_p, chi_x, chi (as epc-eval)")
    add_engine_options(ap)
    ap.add_argument("--plot", type=Path, default=None,
                    help="PNG of x_pst_max, p_ch_max (and chi) over the first grid column")
    ap.add_argument("--overwrite", action="store_true", help="recompute everything even if --out holds rows")
    return ap


def _check_args(args: Any) -> None:
    for opt, value in (("--dt-out", args.dt_out), ("--t-end", args.t_end)):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise ParameterError(f"{opt} must be > 0, got {value}")
    check_engine_options(args)
    for opt, path in (("--out", args.out), ("--plot", args.plot)):
        if path is not None and not path.resolve().parent.is_dir():
            raise ParameterError(f"{opt}: no such directory: {path.parent}")


def _spec(args: Any, grid_columns: tuple[str, ...]) -> SweepSpec:
    base = parse_assignments(args.set)
    split_overrides(base)  # a bad --set would fail every scenario: refuse it now
    both = sorted(set(base) & set(grid_columns))
    if both:
        raise ParameterError(f"{', '.join(both)}: both a grid column and --set")
    reference = load_trace(args.reference) if args.reference is not None else None
    if args.duty is not None:
        return SweepSpec(args.model, schedule=DutySchedule.from_csv(args.duty), t_end=args.t_end,
                         dt_out=args.dt_out, overrides=base, reference=reference)
    return SweepSpec(args.model, profile=load_profile(args.closed_loop), t_end=args.t_end,
                     overrides=base, reference=reference)


def run(argv: list[str] | None = None) -> int:
    """Run the tool on ``argv``; its exit status. Ctrl-C is remembered (a KeyboardInterrupt
    Python swallows while Dask starts still interrupts: :mod:`epc_ros.io.atomic`)."""
    with remembered_interrupts():
        return _run(argv)


def _run(argv: list[str] | None) -> int:
    args = _parser().parse_args(argv)
    start = time.perf_counter()
    try:
        _check_args(args)
        grid = load_grid(args.grid)
        spec = _spec(args, grid.columns)
        # an --out of another sweep is refused before any work
        done = ResultsFile(args.out, grid, spec.columns, spec.describe()).resume(args.overwrite)
    except (ParameterError, GridError, ScheduleError, ProfileError, DeviationError, BagError, ResumeError,
            OSError, ValueError) as exc:
        return fail(PROG, exc)

    def work(client: Any) -> SweepResult:
        info = {"model": args.model, "command": sys.argv[1:] if argv is None else argv}
        return run_sweep(spec, grid, client, out=args.out, overwrite=args.overwrite, batch_size=args.batch_size,
                         progress=True, info=info)

    ran = run_on_engine(PROG, args, len(done) < len(grid), start, work)
    if isinstance(ran, int):
        return ran
    status = summary(PROG, ran, start, args.out)
    if status is not None:
        return status
    res = ran.res
    if args.plot is not None:
        try:
            plot_sweep(res, grid.columns, args.plot, f"{args.model}: {Path(args.duty or args.closed_loop).name}")
        except OSError as exc:
            return fail(PROG, f"cannot write {args.plot}: {exc.strerror}")
    return 0


def main(argv: list[str] | None = None) -> None:
    """Console entry point."""
    sys.exit(run(argv))


if __name__ == "__main__":
    main()
