"""``epc-eval``: deviation indices (eq. 33-34) of a candidate trace against a reference.

Inputs are rosbag2 bags (see ROS_INTERFACE.md), aligned on their first duty-cycle message,
or trace CSV files as written by ``epc-sim`` (t = 0 is their start). The indices cover the
reference's span from t = 0; if the candidate covers only part of it, they cover that
part and a one-line warning on stderr says how much (the exit status stays 0).
``--plot PNG`` also draws candidate against reference (epc_ros.plotting.plot_run) and
prints the PNG's path on stderr. A bag recorded with a fault scenario (custom_data
``faults``) gets its faults listed after the indices, one line each, then the fault events it
recorded (``/epc/fault_events``: id, state, step time and commanded time), one line each
(neither with ``--json``).
Errors (missing path, not a bag, a corrupt bag, missing topics, a CSV that is not a trace
of at least two samples, NaN or inf in t, p_ch or x_pst, no overlap): one line on
stderr, exit status 2.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..evaluation import FULL_COVERAGE, deviation_of
from ..faults.run import recorded_scenario
from ..io.bag_read import fault_events
from ..io.formats import load_trace, resolve
from ..io.trace_bag import setpoint_from_bag
from ..trace import Trace
from . import common
from .common import OneLineParser

PROG = "epc-eval"


def run(argv: list[str] | None = None) -> int:
    """Run the tool on ``argv``; its exit status (errors: one stderr line, status 2)."""
    return common.guarded(PROG, _run, argv)


def _run(argv: list[str] | None) -> int:
    ap = OneLineParser(prog=PROG, description=__doc__.splitlines()[0].strip("`"))
    ap.add_argument("--reference", required=True, type=Path, help="reference bag or trace CSV")
    ap.add_argument("--candidate", required=True, type=Path, help="candidate bag or trace CSV")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--plot", type=Path, default=None, metavar="PNG",
                    help="draw reference against candidate (and their difference) into PNG")
    args = ap.parse_args(argv)
    if args.plot is not None:
        common.output_file("--plot", args.plot)
    ref, cand = load_trace(args.reference), load_trace(args.candidate)
    dev = deviation_of(ref, cand)
    if dev.coverage < FULL_COVERAGE:
        print(f"{PROG}: warning: the candidate covers {100 * dev.coverage:.1f} % of the reference span;"
              f" indices over {dev.t_start:.3f}-{dev.t_end:.3f} s only", file=sys.stderr)
    if args.json:
        print(json.dumps({"chi_p": dev.chi_p, "chi_x": dev.chi_x, "chi": dev.chi}))
    else:
        print(f"chi_p = {dev.chi_p:.4f}  chi_x = {dev.chi_x:.4f}  chi = {dev.chi:.4f}"
              f"  ({100 * dev.chi:.2f} %, over {dev.t_start:.3f}-{dev.t_end:.3f} s)")
        for role, path, trace in (("reference", args.reference, ref), ("candidate", args.candidate, cand)):
            scenario = recorded_scenario(trace.conditions, str(path))
            for fault in scenario.faults if scenario is not None else ():
                print(f"{role} fault {fault.describe()}")
        for role, path in (("reference", args.reference), ("candidate", args.candidate)):
            kind, where = resolve(path)
            for e in fault_events(where) if kind == "bag" else ():
                print(f"{role} fault event {e.get('id')}: {e.get('state')} at {e.get('t_step')} s "
                      f"(commanded {e.get('t_command')} s)")
    if args.plot is not None:
        print(f"{PROG}: plot {plot_comparison(args.reference, args.candidate, ref, cand, args.plot)}",
              file=sys.stderr)
    return 0


def plot_comparison(ref_path: Path, cand_path: Path, ref: Trace, cand: Trace, png: Path) -> Path:
    """The PNG of ``cand`` against ``ref``, with the set-point of whichever is a bag
    recording ``/epc/x_ref`` (the candidate's first)."""
    from ..plotting import plot_run

    setpoint = None
    for path in (cand_path, ref_path):
        kind, where = resolve(path)
        if setpoint is None and kind == "bag":
            setpoint = setpoint_from_bag(where)
    title = f"{cand_path.name} against {ref_path.name}"
    return plot_run(cand, png, reference=ref, setpoint=setpoint, title=title)[0]


def main(argv: list[str] | None = None) -> None:
    """Console entry point."""
    sys.exit(run(argv))


if __name__ == "__main__":
    main()
