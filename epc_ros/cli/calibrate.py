"""``epc-calibrate``: fit M1/M2's effective areas (A6) and valve dead-times to reference bags.

Each variant (``MODEL:MODE``; default ``M1:areas``, ``M1:dead-times``, ``M1:coils``,
``M1:polytropic``, ``M2:dead-times``, ``M2:coils``, ``M2:polytropic``; ``coils``: under M0's
coil law, ``valve_coils = 1``; ``polytropic``: that and the chamber's exponent ``n_pol``) is
fitted jointly on the training bags and cross-validated leave-one-bag-out. Prints, per bag,
chi uncalibrated, on training (fit on all bags) and held out (fit on the others), and
writes, per model, the variant with the lowest RMS held-out chi as a parameter file
(``parameters:`` symbol -> value, as ``--set`` takes them; ``meta:`` the fit) that the
plant and ``load_parameter_file`` read, and every variant's figures to
``cross_validation.yaml`` (read by ``epc-report``). The simulations of every residual and
Jacobian evaluation (all candidates x bags at once) run on the same Dask engine as
``epc-sweep``: an embedded loopback cluster by default, ``--scheduler`` for an existing one,
``--workers 0`` in this process; the figures are identical either way. Errors: one line,
exit status 2.
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from ..evaluation.calibration import CV_FILE, MODES, CrossValidation, Mapper, cross_validate, save_cross_validation
from ..io.formats import load_trace
from ..models.parameters import save_parameter_file
from .common import OneLineParser, UsageError, guarded

PROG = "epc-calibrate"

DEFAULT_VARIANTS: tuple[str, ...] = ("M1:areas", "M1:dead-times", "M1:coils", "M1:polytropic", "M2:dead-times",
                                     "M2:coils", "M2:polytropic")


def bag_dirs(root: Path) -> list[Path]:
    """The bag directories (with a metadata.yaml) directly under ``root``, sorted."""
    return sorted(p.parent for p in root.glob("*/metadata.yaml"))


def parse_variant(text: str) -> tuple[str, str]:
    """``MODEL:MODE`` -> (model, mode); UsageError naming what is wrong."""
    model, sep, mode = text.partition(":")
    if not sep or model not in ("M1", "M2") or mode not in MODES:
        raise UsageError(f"--variant {text!r}: expected MODEL:MODE with MODEL M1 or M2 and "
                         f"MODE one of {', '.join(MODES)}")
    return model, mode


def print_table(results: list[CrossValidation]) -> None:
    """chi [%] per bag: uncalibrated, training and held-out per variant."""
    print("chi [%] per bag: before / training / held-out (leave-one-bag-out)")
    print(f"  {'bag':34s}" + "".join(f" {r.label:>24s}" for r in results))
    for bag in results[0].before:
        cells = []
        for r in results:
            held = f"{100 * r.held_out[bag].chi:6.2f}" if bag in r.held_out else "     -"
            cells.append(f" {100 * r.before[bag].chi:6.2f} / {100 * r.training[bag].chi:5.2f} / {held}")
        print(f"  {bag:34s}" + "".join(f"{c:>25s}" for c in cells))
    print(f"  {'RMS held-out (training)':34s}" + "".join(f" {100 * r.score():24.2f}" for r in results))


@contextmanager
def engine(workers: int | None, scheduler: str | None) -> Iterator[Mapper]:
    """The mapper the fits evaluate their candidates with: ``map`` here (``workers`` 0), or
    batches on the embedded Dask cluster (``workers`` processes, default one per core) or on
    the scheduler at ``scheduler``."""
    if workers == 0 and scheduler is None:
        yield map
        return
    from ..sweep import EngineError, local_client, map_batches, remote_client

    try:
        with remote_client(scheduler) if scheduler is not None else local_client(workers) as client:
            yield lambda fn, jobs: map_batches(fn, list(jobs), client=client)
    except EngineError as exc:
        raise UsageError(str(exc)) from None


def run(argv: list[str] | None = None) -> int:
    """Run the tool on ``argv``; its exit status (errors: one stderr line, status 2)."""
    return guarded(PROG, _run, argv)


def _run(argv: list[str] | None) -> int:
    ap = OneLineParser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("--variant", action="append", default=[], metavar="MODEL:MODE",
                    help=f"model and fit mode (repeatable; modes: {', '.join(MODES)}; "
                         f"default {' '.join(DEFAULT_VARIANTS)})")
    ap.add_argument("--bags", type=Path, default=Path("bags"), metavar="DIR",
                    help="training set: every bag under DIR (default bags)")
    ap.add_argument("--train", action="append", type=Path, default=[], metavar="BAG",
                    help="training bag instead of all under --bags (repeatable)")
    ap.add_argument("--no-cv", action="store_true", help="skip the leave-one-bag-out folds")
    ap.add_argument("--max-nfev", type=int, default=40, metavar="N",
                    help="largest number of residual evaluations per least-squares fit (default 40)")
    ap.add_argument("--out-dir", type=Path, default=Path("bags/calibration"), metavar="DIR",
                    help="writes DIR/<model>_calibrated.yaml (default bags/calibration)")
    eng = ap.add_argument_group("engine (Dask distributed, as epc-sweep)")
    eng.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                     help="run the simulations on this existing Dask scheduler")
    eng.add_argument("--workers", type=int, default=None, metavar="N",
                     help="worker processes of the embedded cluster (default: one per core; 0: no cluster, "
                          "everything in this process)")
    args = ap.parse_args(argv)
    if args.workers is not None and args.workers < 0:
        raise UsageError(f"--workers must be >= 0, got {args.workers}")
    if args.scheduler is not None and ("://" not in args.scheduler or args.workers is not None):
        raise UsageError(f"--scheduler expects tcp://HOST:PORT (and no --workers), got {args.scheduler!r}")
    variants = [parse_variant(v) for v in (args.variant or DEFAULT_VARIANTS)]
    if args.max_nfev < 1:
        raise UsageError(f"--max-nfev must be >= 1, got {args.max_nfev}")
    if not args.train and not args.bags.is_dir():
        raise UsageError(f"--bags {args.bags}: not a directory")
    paths = args.train or bag_dirs(args.bags)
    if not paths:
        raise UsageError(f"--bags {args.bags}: no bags found (directories with a metadata.yaml)")
    refs = {p.name: load_trace(p, bag_only=True) for p in paths}
    with engine(args.workers, args.scheduler) as mapper:
        results = [cross_validate(model, refs, mode, folds=not args.no_cv, max_nfev=args.max_nfev, mapper=mapper,
                                  progress=lambda text: print(f"{PROG}: {text}", file=sys.stderr, flush=True))
                   for model, mode in variants]
    best: dict[str, CrossValidation] = {}
    for r in results:
        if r.fit.model not in best or r.score() < best[r.fit.model].score():
            best[r.fit.model] = r
    args.out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for model, r in best.items():
        path = args.out_dir / f"{model}_calibrated.yaml"
        save_parameter_file(path, r.fit.overrides, meta=r.meta())
        written.append(f"{path} ({r.label})")
    save_cross_validation(args.out_dir / CV_FILE, results, {m: r.label for m, r in best.items()})
    written.append(str(args.out_dir / CV_FILE))
    for r in results:
        vals = ", ".join(f"{k} {v:.4g}" for k, v in r.fit.overrides.items())
        print(f"{r.label}: {vals}  [{r.n_simulations} simulations]")
    print_table(results)
    for w in written:
        print(f"wrote {w}")
    return 0


def main(argv: list[str] | None = None) -> None:
    """Console entry point."""
    sys.exit(run(argv))


if __name__ == "__main__":
    main()
