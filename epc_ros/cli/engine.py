"""The Dask engine's command-line options and their handling, shared by ``epc-sweep`` and
``epc-faults``: ``--scheduler`` / ``--workers`` / ``--batch-size`` / ``--dashboard``, the
client they give, the run on it (SIGTERM handled as Ctrl-C is: exit 143 instead of 130), and
its summary."""

from __future__ import annotations

import argparse
import importlib.util
import signal
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager, nullcontext
from dataclasses import dataclass
from typing import Any

from ..io.atomic import check_interrupted
from ..models import ParameterError
from ..oneline import fail
from ..sweep import EngineError, ResumeError, SweepResult, local_client, remote_client
from ..sweep.engine import cores

EXIT_INTERRUPTED, EXIT_TERMINATED = 130, 143


def add_engine_options(ap: argparse.ArgumentParser) -> None:
    """``--scheduler`` or ``--workers``, ``--batch-size``, ``--dashboard``."""
    eng = ap.add_mutually_exclusive_group()
    eng.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on this existing Dask scheduler")
    eng.add_argument("--workers", type=int, default=None,
                     help=f"embedded cluster: worker processes (default {cores()})")
    ap.add_argument("--batch-size", type=int, default=None,
                    help="scenarios per task (default: about 6 tasks per worker)")
    ap.add_argument("--dashboard", nargs="?", const="127.0.0.1:8787", default=None, metavar="HOST:PORT",
                    help="embedded cluster: serve Dask's dashboard (default address 127.0.0.1:8787; needs bokeh)")


def check_engine_options(args: Any) -> None:
    """ParameterError for a bad engine option."""
    for opt, value in (("--workers", args.workers), ("--batch-size", args.batch_size)):
        if value is not None and value < 1:
            raise ParameterError(f"{opt} must be >= 1, got {value}")
    if args.scheduler is not None and "://" not in args.scheduler:
        raise ParameterError(f"--scheduler expects an address like tcp://HOST:PORT, got {args.scheduler!r}")
    if args.dashboard is not None:
        if args.scheduler is not None:
            raise ParameterError("--dashboard is for the embedded cluster; an existing one serves its own")
        if importlib.util.find_spec("bokeh") is None:
            raise ParameterError("--dashboard needs the bokeh package (pip install 'bokeh>=3.1')")


def engine_client(args: Any, needed: bool) -> AbstractContextManager[Any]:
    """The client the options ask for; none (a null context) if nothing is left to compute."""
    if not needed:
        return nullcontext()
    if args.scheduler is not None:
        return remote_client(args.scheduler)
    return local_client(args.workers, dashboard=args.dashboard)


def where(args: Any, client: Any) -> str:
    """Where the work ran, for the summary line."""
    if client is None:
        return "no cluster needed"
    workers = len(client.scheduler_info()["workers"])
    return f"{workers} worker{'' if workers == 1 else 's'} on {args.scheduler or 'the embedded local cluster'}"


class Termination:
    """Whether SIGTERM (rather than Ctrl-C) stopped the run."""

    def __init__(self) -> None:
        self.terminated = False

    @property
    def status(self) -> int:
        """The exit status of an interrupted run."""
        return EXIT_TERMINATED if self.terminated else EXIT_INTERRUPTED


@contextmanager
def sigterm_as_interrupt() -> Iterator[Termination]:
    """Meanwhile SIGTERM raises KeyboardInterrupt, as Ctrl-C does."""
    term = Termination()

    def on_sigterm(signum: int, frame: Any) -> None:
        term.terminated = True
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, on_sigterm)
    try:
        yield term
    finally:
        signal.signal(signal.SIGTERM, old)


@dataclass(frozen=True)
class EngineRun:
    """A run that completed or was cut: its result, where it ran, the start-up time [s]."""

    res: SweepResult
    ran_on: str
    t_up: float
    term: Termination


def run_on_engine(prog: str, args: Any, needed: bool, start: float,
                  work: Callable[[Any], SweepResult]) -> EngineRun | int:
    """``work(client)`` on the engine the options ask for (none if nothing is ``needed``); an exit
    status instead if it could not run or was interrupted before it began (one line each).
    ``start``: perf_counter time the tool started."""
    ran_on = "no cluster needed"
    try:
        with sigterm_as_interrupt() as term, engine_client(args, needed) as client:
            check_interrupted()  # a Ctrl-C swallowed while the cluster started
            ran_on = where(args, client)
            if args.dashboard is not None and client is not None:
                print(f"{prog}: dashboard at {client.dashboard_link}", file=sys.stderr)
            t_up = time.perf_counter() - start
            res = work(client)
    except (EngineError, ResumeError) as exc:
        return fail(prog, exc)
    except OSError as exc:  # writing the results (disk full, directory removed ...)
        return fail(prog, f"cannot write {args.out}: {exc.strerror or exc}")
    except KeyboardInterrupt:  # before the run started, or while the cluster shut down
        print(f"{prog}: interrupted", file=sys.stderr)
        return term.status
    return EngineRun(res, ran_on, t_up, term)


def summary(prog: str, run: EngineRun, start: float, out: Any) -> int | None:
    """Print the run's summary line (and, if it is incomplete, what is missing); the exit status
    of an interrupted or incomplete run, None for a complete one."""
    res, n = run.res, len(run.res.rows)
    wall = time.perf_counter() - start
    rate = res.computed / wall if wall > 0 else float("nan")
    print(f"{prog}: {n} scenarios ({res.computed} computed, {res.resumed} from an earlier run), "
          f"{res.failed} failed; wall {wall:.2f} s (start-up {run.t_up:.2f} s), {rate:.1f} scenarios/s "
          f"({res.computed / res.wall_time if res.wall_time > 0 else 0.0:.1f}/s computing), {run.ran_on}")
    if not (res.interrupted or res.lost):
        return None
    for lost in res.lost:
        print(f"{prog}: not computed: {lost}", file=sys.stderr)
    print(f"{prog}: {'interrupted' if res.interrupted else 'incomplete'}: {res.done} of {n} scenarios in "
          f"{out}; rerun the same command to compute the other {n - res.done}", file=sys.stderr)
    return run.term.status if res.interrupted else 1
