"""``epc-make-bags``: (re)generate the reference bags of ``bags/`` with M0, deterministically.

Each case of :data:`epc_ros.simulation.REFERENCE_CASES` becomes ``OUT/<case>/`` (rosbag2
MCAP, duty cycles, p_ch, x_pst and the full state at 1 kHz; custom_data: the conditions,
``manoeuvre`` and ``case``). ``--check`` regenerates into a temporary directory and
compares the decoded messages and custom_data with the bags in OUT instead, and that each
carries the MCAP CRCs (chunks, data section, summary) its writer puts on (exit 1 on a
difference).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from ..io.bag_diff import diff_bags
from ..io.bag_read import check_bag
from ..io.trace_bag import write_trace_bag
from ..simulation import REFERENCE_CASES, ReferenceCase, reference_case
from ..simulation.simulate import simulate_named
from .common import OneLineParser, UsageError, guarded

PROG = "epc-make-bags"

DT_OUT = 1e-3
"""Sample interval of the reference bags [s] (1 kHz)."""


def make_bag(case: ReferenceCase, out_dir: Path) -> Path:
    """Simulate ``case`` and write it to ``out_dir/<case.name>`` (replacing it)."""
    trace = simulate_named(case.model, case.schedule(), case.overrides, dt_out=DT_OUT)
    return write_trace_bag(out_dir / case.name, trace, overwrite=True,
                           extra={"manoeuvre": case.manoeuvre, "case": case.name})


def run(argv: list[str] | None = None) -> int:
    """Run the tool on ``argv``; its exit status (errors: one stderr line, status 2;
    ``--check`` differences: 1)."""
    return guarded(PROG, _run, argv)


def _run(argv: list[str] | None) -> int:
    ap = OneLineParser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("bags"), help="bag directory (default: bags)")
    ap.add_argument("--only", action="append", default=[], metavar="CASE",
                    help="only this case (repeatable); default: all")
    ap.add_argument("--check", action="store_true",
                    help="compare regenerated bags with those in --out instead of writing")
    args = ap.parse_args(argv)
    try:
        cases = [reference_case(n) for n in args.only] if args.only else list(REFERENCE_CASES)
    except KeyError as exc:
        raise UsageError(exc.args[0]) from None
    if not args.check:
        args.out.mkdir(parents=True, exist_ok=True)
        for case in cases:
            print(f"{make_bag(case, args.out)}")
        return 0
    if not args.out.is_dir():
        raise UsageError(f"--out {args.out}: not a directory (nothing to check)")
    bad = 0
    with tempfile.TemporaryDirectory(prefix="epc-make-bags-") as tmp:
        for case in cases:
            diffs = diff_bags(args.out / case.name, make_bag(case, Path(tmp)))
            if "data" not in check_bag(args.out / case.name).checked.split(", "):
                diffs.append("no MCAP CRCs (regenerate it with epc-make-bags)")
            bad += bool(diffs)
            print(f"{case.name}: " + ("; ".join(diffs) if diffs else "reproduced"))
    return 1 if bad else 0


def main(argv: list[str] | None = None) -> None:
    """Console entry point."""
    sys.exit(run(argv))


if __name__ == "__main__":
    main()
