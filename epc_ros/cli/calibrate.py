"""``epc-calibrate``: fit the lumped effective areas of M1/M2 (A6) to reference bags.

Prints chi before -> after on each calibration bag and each held-out bag, and writes the
calibrated areas as a parameter file (``parameters:`` A_eff_* [m^2], ``meta:`` the fit)
that the plant and ``load_parameter_file`` read. Errors: one line, exit status 2.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..evaluation import DeviationError
from ..evaluation.calibration import GROUPS, calibrate
from ..io.bags import BagError, trace_from_bag
from ..models.parameters import ParameterError, save_parameter_file
from ..simulation import SolverError
from .common import OneLineParser, fail, guarded


def bag_dirs(root: Path) -> list[Path]:
    """The bag directories (with a metadata.yaml) directly under ``root``, sorted."""
    return sorted(p.parent for p in root.glob("*/metadata.yaml"))


def run(argv: list[str] | None = None) -> int:
    ap = OneLineParser(prog="epc-calibrate", description=__doc__.splitlines()[0])
    ap.add_argument("--model", choices=("M1", "M2"), default="M1", help="model to calibrate (default M1)")
    ap.add_argument("--reference", action="append", type=Path, default=[], metavar="BAG",
                    help="calibration bag (repeatable; default bags/reference_clutch_cycle)")
    ap.add_argument("--held-out", type=Path, default=Path("bags"), metavar="DIR",
                    help="evaluate on every other bag under DIR too (default bags)")
    ap.add_argument("--mode", choices=sorted(GROUPS), default="factors",
                    help="factors: one load and one exhaust factor; areas: all four (default factors)")
    ap.add_argument("--out", type=Path, default=None,
                    help="parameter file to write (default bags/calibration/<model>_calibrated.yaml)")
    args = ap.parse_args(argv)
    refs_paths = args.reference or [Path("bags/reference_clutch_cycle")]
    out = args.out or Path("bags/calibration") / f"{args.model}_calibrated.yaml"
    try:
        refs = {p.name: trace_from_bag(p) for p in refs_paths}
        held = {p.name: trace_from_bag(p) for p in bag_dirs(args.held_out) if p.name not in refs}
        result = calibrate(args.model, refs, held_out=held, mode=args.mode)
        out.parent.mkdir(parents=True, exist_ok=True)
        save_parameter_file(out, result.overrides, meta=result.meta())
    except (BagError, DeviationError, ParameterError, SolverError, OSError, ValueError) as exc:
        return fail("epc-calibrate", exc)
    print(f"{args.model} ({args.mode}): " + ", ".join(f"{g} x{f:.4f}" for g, f in result.factors.items())
          + f"  [{result.n_simulations} simulations]")
    for name in result.before:
        tag = "calibration" if name in refs else "held-out"
        b, a = result.before[name], result.after[name]
        print(f"  {name:38s} {tag:11s} chi {100 * b.chi:6.2f} % -> {100 * a.chi:6.2f} %"
              f"  (chi_p {100 * a.chi_p:5.2f}, chi_x {100 * a.chi_x:5.2f})")
    print(f"wrote {out}")
    return 0


def main(argv: list[str] | None = None) -> None:
    """Console entry point."""
    sys.exit(guarded("epc-calibrate", run, argv))


if __name__ == "__main__":
    main()
