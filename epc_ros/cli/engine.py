"""The Dask engine's command-line options and their handling, shared by ``epc-sweep`` and
``epc-faults``: ``--scheduler`` / ``--workers`` / ``--batch-size`` / ``--dashboard``, the
client they give, and SIGTERM handled as Ctrl-C is (exit 143 instead of 130)."""

from __future__ import annotations

import argparse
import importlib.util
import signal
from collections.abc import Iterator
from contextlib import AbstractContextManager, contextmanager, nullcontext
from typing import Any

from ..models import ParameterError
from ..sweep import local_client, remote_client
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
