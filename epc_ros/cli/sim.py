"""``epc-sim``: offline simulation of M0/M1/M2 from a duty-schedule CSV (no ROS).

Limits: the run ends at --t-end (default: the schedule's last t) in (0, 3600] s; --dt-out
lies in [1e-6 s, t_end] and the output has at most 1 000 001 rows; the duty CSV is UTF-8
text of at most 16 MiB. Bad input ends in one line on stderr and exit status 2, with no
output file (it is written to a temporary file and renamed when complete; a signal or
full disk removes the temporary file). A closed stdout ends quietly (exit status 141).
"""

from __future__ import annotations

import sys
from contextlib import ExitStack
from pathlib import Path

from ..faults.run import simulate_faulted
from ..faults.scenario import load_scenario
from ..io.atomic import atomic_text
from ..io.trace_csv import write_trace_csv
from ..models import MODELS, make_model
from ..models.parameters import parse_assignments, split_overrides
from ..simulation import DutySchedule, simulate
from ..simulation.simulate import MAX_SAMPLES, MAX_T_END, MIN_DT_OUT, check_horizon
from . import common
from .common import OneLineParser, UsageError, fault_commands, progress_bar

PROG = "epc-sim"


def _parser() -> OneLineParser:
    ap = OneLineParser(prog=PROG, description=__doc__.split("\n\n")[0].strip("`"),
                       epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("--model", required=True, choices=sorted(MODELS), help="model to simulate")
    ap.add_argument("--duty", required=True, type=Path, help="CSV with header t,sl,bl,se,be")
    ap.add_argument("--t-end", type=float, default=None,
                    help=f"end time [s], at most {MAX_T_END:g} (default: the schedule's last t)")
    ap.add_argument("--dt-out", type=float, default=1e-3,
                    help=f"output interval [s], {MIN_DT_OUT:g} to t_end, at most {MAX_SAMPLES} rows (default 0.001)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="override a disturbance or parameter by its EPC_MODEL.md symbol (physical ranges:"
                         " docs/input_validation.md)")
    ap.add_argument("--out", type=Path, default=None, help="output CSV (default: stdout)")
    ap.add_argument("--faults", type=Path, default=None, metavar="F.yaml",
                    help="fault scenario (docs/faults.md): the plant is stepped every --dt-out, p_ch and x_pst"
                         " are the published values (nan: dropped), p_ch_true and x_pst_true follow; the"
                         " fault events go to stderr")
    ap.add_argument("--command", action="append", default=[], metavar="ID=on@T",
                    help="with --faults: activate (on) or clear (off) fault ID at the first step at or after T [s]"
                         " (offline stand-in for the plant's faults.<id>.active; repeatable)")
    return ap


def run(argv: list[str] | None = None) -> int:
    """Run the tool on ``argv``; its exit status (errors: one stderr line, status 2)."""
    return common.guarded(PROG, _run, argv)


def _run(argv: list[str] | None) -> int:
    args = _parser().parse_args(argv)
    p, d = split_overrides(parse_assignments(args.set))
    schedule = DutySchedule.from_csv(args.duty)
    t_name = "--t-end" if args.t_end is not None else "the schedule's last t (the default --t-end)"
    t_end = schedule.t_end if args.t_end is None else args.t_end
    try:
        check_horizon(t_end, args.dt_out, (t_name, "--dt-out"))
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    model = make_model(args.model, p, d)
    scenario = load_scenario(args.faults) if args.faults is not None else None
    commands = fault_commands(scenario, args.command)
    with ExitStack() as stack:
        # the output's temporary file is created before the run: an unwritable --out fails now
        out = sys.stdout
        if args.out is not None:
            out = stack.enter_context(atomic_text(common.output_file("--out", args.out)))
        columns = None
        with progress_bar(t_end, f"{PROG} {args.model}", "s") as update:
            if scenario is None:
                trace = simulate(model, schedule, t_end, dt_out=args.dt_out, progress=update)
            else:
                run = simulate_faulted(model, schedule, scenario, t_end, dt_out=args.dt_out, commands=commands,
                                       progress=update)
                trace, columns = run.trace, {"p_ch_true": run.p_ch_true, "x_pst_true": run.x_pst_true}
        if scenario is not None:
            for event in run.events:
                if event.state == "armed":
                    continue  # every fault is armed at t = 0
                print(f"{PROG}: {event.describe()}", file=sys.stderr)
        with progress_bar(trace.t.size, f"{PROG} writing", "rows") as update:
            write_trace_csv(trace, out, update, columns)
    return 0


def main(argv: list[str] | None = None) -> None:
    """Console entry point."""
    sys.exit(run(argv))


if __name__ == "__main__":
    main()
