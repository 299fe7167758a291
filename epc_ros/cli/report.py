"""``epc-report``: the simplification report (deviations, size index, Fig. 5-style plots).

Re-simulates M1 and M2, uncalibrated and with the calibrated parameters (every variant of
``cross_validation.yaml`` when ``epc-calibrate`` wrote one, else the parameter files), on
every reference bag, shows the cross-validation table, times the models, writes the PNGs
and the Markdown report and prints the Markdown on stdout. Errors: one line, exit status 2.
"""

from __future__ import annotations

import sys
from pathlib import Path

from ..evaluation.calibration import CV_FILE, load_cross_validation
from ..evaluation.report import Variant, build_report, render_markdown
from ..io.atomic import atomic_text
from ..io.formats import load_trace
from ..models.parameters import load_parameter_file
from ..simulation import REFERENCE_CASES
from .calibrate import bag_dirs
from .common import OneLineParser, UsageError, guarded

PROG = "epc-report"


def run(argv: list[str] | None = None) -> int:
    """Run the tool on ``argv``; its exit status (errors: one stderr line, status 2)."""
    return guarded(PROG, _run, argv)


def _run(argv: list[str] | None) -> int:
    ap = OneLineParser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("--bags", type=Path, default=Path("bags"), help="reference bags (default bags)")
    ap.add_argument("--calibration", type=Path, default=Path("bags/calibration"),
                    help="directory with <model>_calibrated.yaml (default bags/calibration)")
    ap.add_argument("--docs", type=Path, default=Path("docs"),
                    help="writes DOCS/simplification_report.md and DOCS/img/*.png (default docs)")
    args = ap.parse_args(argv)
    for flag, path in (("--bags", args.bags), ("--docs", args.docs)):
        if not path.is_dir():
            raise UsageError(f"{flag} {path}: not a directory")
    order = {c.name: k for k, c in enumerate(REFERENCE_CASES)}
    paths = sorted(bag_dirs(args.bags), key=lambda p: (order.get(p.name, len(order)), p.name))
    if not paths:
        raise UsageError(f"--bags {args.bags}: no bags found (directories with a metadata.yaml)")
    refs = {p.name: load_trace(p, bag_only=True) for p in paths}
    variants = [Variant("M0", "M0", {})]
    calibrated: dict[str, dict[str, float]] = {}
    cv_path = args.calibration / CV_FILE
    try:
        cv = load_cross_validation(cv_path) if cv_path.is_file() else None
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    for model in ("M1", "M2"):
        variants.append(Variant(model, model, {}))
        path = args.calibration / f"{model}_calibrated.yaml"
        in_file = load_parameter_file(path) if path.is_file() else None
        if cv is None:
            if in_file is not None:
                calibrated[f"{model} calibrated"] = in_file
                variants.append(Variant(f"{model} calibrated", model, in_file))
            continue
        for entry in cv["variants"]:
            if entry["model"] == model:
                variants.append(Variant(str(entry["label"]), model, dict(entry["parameters"])))
                calibrated[str(entry["label"])] = dict(entry["parameters"])
        best = cv.get("best", {}).get(model)
        if best is not None and in_file != calibrated.get(best):
            raise UsageError(f"{path} does not hold {best} of {cv_path}: re-run epc-calibrate")
    (args.docs / "img").mkdir(exist_ok=True)
    report = build_report(refs, tuple(variants), args.docs / "img")
    text = render_markdown(report, args.docs, calibrated, cv)
    with atomic_text(args.docs / "simplification_report.md") as fh:
        fh.write(text + "\n")
    print(text)
    return 0


def main(argv: list[str] | None = None) -> None:
    """Console entry point."""
    sys.exit(run(argv))


if __name__ == "__main__":
    main()
