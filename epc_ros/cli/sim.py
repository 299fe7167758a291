"""``epc-sim``: offline simulation of M0/M1/M2 from a duty-schedule CSV (no ROS).

Exit status 2 with a one-line error on stderr for bad input; the output file is written
only when the whole simulation succeeded (written to a temporary file, then renamed).
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..io.trace_csv import save_trace_csv, write_trace_csv
from ..models import MODELS, ParameterError, make_model
from ..models.parameters import parse_assignments, split_overrides
from ..simulation import DutySchedule, ScheduleError, SolverError, simulate
from .common import OneLineParser, fail


class UsageError(Exception):
    """Bad input: reported as one line on stderr, exit status 2."""


def _parser() -> OneLineParser:
    ap = OneLineParser(prog="epc-sim", description=__doc__.splitlines()[0])
    ap.add_argument("--model", required=True, choices=sorted(MODELS), help="model to simulate")
    ap.add_argument("--duty", required=True, type=Path, help="CSV with header t,sl,bl,se,be")
    ap.add_argument("--t-end", type=float, default=None, help="end time [s] (default: last row)")
    ap.add_argument("--dt-out", type=float, default=1e-3, help="output interval [s] (default 0.001)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="override a disturbance or parameter by its EPC_MODEL.md symbol")
    ap.add_argument("--out", type=Path, default=None, help="output CSV (default: stdout)")
    return ap


def run(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.dt_out is not None and not args.dt_out > 0:
            raise UsageError(f"--dt-out must be > 0, got {args.dt_out}")
        if args.t_end is not None and not args.t_end > 0:
            raise UsageError(f"--t-end must be > 0, got {args.t_end}")
        p, d = split_overrides(parse_assignments(args.set))
        schedule = DutySchedule.from_csv(args.duty)
        trace = simulate(make_model(args.model, p, d), schedule, args.t_end, dt_out=args.dt_out)
    except (UsageError, ParameterError, ScheduleError, SolverError) as exc:
        return fail("epc-sim", exc)
    if args.out is None:
        write_trace_csv(trace, sys.stdout)
        return 0
    try:
        save_trace_csv(trace, args.out)
    except OSError as exc:
        return fail("epc-sim", f"cannot write {args.out}: {exc.strerror}")
    return 0


def main(argv: list[str] | None = None) -> None:
    """Console entry point."""
    sys.exit(run(argv))


if __name__ == "__main__":
    main()
