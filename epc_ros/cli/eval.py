"""``epc-eval``: deviation indices (eq. 33-34) of a candidate trace against a reference.

Inputs are rosbag2 bags (see ROS_INTERFACE.md) or trace CSV files as written by ``epc-sim``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..evaluation import DeviationError, deviation_of
from ..io.bags import BagError, trace_from_bag
from ..io.trace_csv import load_trace_csv
from ..simulation import Trace
from .common import OneLineParser, fail


def load_trace(path: Path) -> Trace:
    """A trace from a bag directory (aligned on its first duty message) or a trace CSV."""
    if not path.exists():
        raise DeviationError(f"{path}: no such file or directory")
    if path.suffix.lower() == ".csv":
        return load_trace_csv(path)
    return trace_from_bag(path)


def run(argv: list[str] | None = None) -> int:
    ap = OneLineParser(prog="epc-eval", description=__doc__.splitlines()[0])
    ap.add_argument("--reference", required=True, type=Path, help="reference bag or CSV")
    ap.add_argument("--candidate", required=True, type=Path, help="candidate bag or CSV")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args(argv)
    try:
        ref, cand = load_trace(args.reference), load_trace(args.candidate)
        dev = deviation_of(ref, cand)
    except (DeviationError, BagError, OSError, ValueError) as exc:
        return fail("epc-eval", exc)
    if args.json:
        print(json.dumps({"chi_p": dev.chi_p, "chi_x": dev.chi_x, "chi": dev.chi}))
    else:
        print(f"chi_p = {dev.chi_p:.4f}  chi_x = {dev.chi_x:.4f}  chi = {dev.chi:.4f}"
              f"  ({100 * dev.chi:.2f} %, over {dev.t_start:.3f}-{dev.t_end:.3f} s)")
    return 0


def main(argv: list[str] | None = None) -> None:
    """Console entry point."""
    sys.exit(run(argv))


if __name__ == "__main__":
    main()
