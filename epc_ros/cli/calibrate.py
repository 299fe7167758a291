"""``epc-calibrate``: fit the lumped effective areas of M1/M2 (A6) to reference bags.

Prints chi before -> after on each calibration bag and each held-out bag, and writes the
calibrated areas as a parameter file (``parameters:`` A_eff_* [m^2], ``meta:`` the fit)
that the plant and ``load_parameter_file`` read. Errors: one line, exit status 2.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..evaluation.calibration import GROUPS, calibrate
from ..io.formats import load_trace
from ..models.parameters import save_parameter_file
from .common import OneLineParser, UsageError, guarded, output_file

PROG = "epc-calibrate"


def bag_dirs(root: Path) -> list[Path]:
    """The bag directories (with a metadata.yaml) directly under ``root``, sorted."""
    return sorted(p.parent for p in root.glob("*/metadata.yaml"))


def run(argv: list[str] | None = None) -> int:
    """Run the tool on ``argv``; its exit status (errors: one stderr line, status 2)."""
    return guarded(PROG, _run, argv)


def _run(argv: list[str] | None) -> int:
    ap = OneLineParser(prog=PROG, description=__doc__.splitlines()[0])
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
    if args.out is not None:
        output_file("--out", out)
    refs = {p.name: load_trace(p, bag_only=True) for p in refs_paths}
    if not args.held_out.is_dir():
        raise UsageError(f"--held-out {args.held_out}: not a directory")
    held = {p.name: load_trace(p, bag_only=True) for p in bag_dirs(args.held_out) if p.name not in refs}
    result = calibrate(args.model, refs, held_out=held, mode=args.mode)
    out.parent.mkdir(parents=True, exist_ok=True)
    save_parameter_file(out, result.overrides, meta=result.meta())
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
    sys.exit(run(argv))


if __name__ == "__main__":
    main()
