"""``epc-faults``: the fault campaign: a grid of faults x operating points x clutch profiles
in closed loop with the ECU, offline on Dask; one row per scenario, a markdown report and a plot.

Rows go to RESULTS.csv as they finish; Ctrl-C or SIGTERM leaves the finished rows there and
the same command again computes only the rest. Bad arguments or grid: one line on stderr,
exit status 2, no output file.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Any

from ..campaign import CampaignError, load_spec, run_campaign, write_report
from ..campaign.run import results_file
from ..io.atomic import remembered_interrupts
from ..models import MODELS, ParameterError
from ..oneline import fail
from ..sweep import ResumeError, SweepResult
from .common import OneLineParser
from .engine import add_engine_options, check_engine_options, run_on_engine, summary

PROG = "epc-faults"


def _parser() -> OneLineParser:
    ap = OneLineParser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("grid", type=Path, help="campaign YAML: faults, operating points, profiles (docs/ecu.md)")
    ap.add_argument("--out", required=True, type=Path, help="results CSV (resumed if it holds part of this campaign)")
    ap.add_argument("--report", type=Path, default=None, help="markdown report (default: OUT with .md)")
    ap.add_argument("--plot", type=Path, default=None, help="PNG of the detection times (default: OUT with .png)")
    ap.add_argument("--model", choices=sorted(MODELS), default=None, help="plant model (default: the grid's, or M1)")
    ap.add_argument("--profiles", type=int, default=None, help="random clutch profiles per operating point")
    ap.add_argument("--seed", type=int, default=None, help="the first profile's seed")
    ap.add_argument("--duration", type=float, default=None, help="length of each scenario [s]")
    add_engine_options(ap)
    ap.add_argument("--overwrite", action="store_true", help="recompute everything even if --out holds rows")
    return ap


def _overrides(args: Any) -> dict[str, Any]:
    """The grid's top-level fields the flags replace."""
    return {k: v for k, v in (("model", args.model), ("profiles", args.profiles), ("seed", args.seed),
                              ("duration", args.duration)) if v is not None}


def _check_paths(args: Any) -> None:
    for opt, path in (("--out", args.out), ("--report", args.report), ("--plot", args.plot)):
        if path is not None and not path.resolve().parent.is_dir():
            raise ParameterError(f"{opt}: no such directory: {path.parent}")


def run(argv: list[str] | None = None) -> int:
    """Run the tool on ``argv``; its exit status."""
    with remembered_interrupts():
        return _run(argv)


def _run(argv: list[str] | None) -> int:
    args = _parser().parse_args(argv)
    start = time.perf_counter()
    try:
        check_engine_options(args)
        _check_paths(args)
        spec = load_spec(args.grid, _overrides(args))
        done = results_file(spec, args.out).resume(args.overwrite)  # an --out of another campaign: refused now
    except (ParameterError, CampaignError, ResumeError, OSError) as exc:
        return fail(PROG, exc)
    report = args.report or args.out.with_suffix(".md")
    plot = args.plot or args.out.with_suffix(".png")

    def work(client: Any) -> SweepResult:
        info: dict[str, object] = {"model": spec.model, "command": sys.argv[1:] if argv is None else argv}
        return run_campaign(spec, client, out=args.out, overwrite=args.overwrite, batch_size=args.batch_size,
                            progress=True, info=info)

    ran = run_on_engine(PROG, args, len(done) < len(spec), start, work)
    if isinstance(ran, int):
        return ran
    status = summary(PROG, ran, start, args.out)
    if status is not None:
        return status
    wall = time.perf_counter() - start
    try:
        write_report(report, spec, ran.res.rows, wall=wall, where=ran.ran_on, plot=plot)
    except OSError as exc:
        return fail(PROG, f"cannot write {report}: {exc.strerror or exc}")
    print(f"{PROG}: report {report}, plot {plot}")
    return 0


def main(argv: list[str] | None = None) -> None:
    """Console entry point."""
    sys.exit(run(argv))


if __name__ == "__main__":
    main()
