"""The input-validation layer shared by the offline tools.

:func:`guarded` runs a tool's ``run(argv)`` so that every way it can end is one of:
- its own exit status (0 success; 1 where a tool defines it, e.g. ``--check`` differences);
- bad input (an error of :data:`INPUT_ERRORS`, or a file it cannot read or write, a full
  disk): one line ``PROG: error: ...`` on stderr, exit status 2;
- a closed stdout (``epc-sim ... | head -1``): quiet, exit status 141 (as if by SIGPIPE);
- Ctrl-C: ``PROG: interrupted``, exit status 130;
- a bug: one line ``PROG: internal error: ...``, exit status 1 (``EPC_ROS_DEBUG=1``
  re-raises it with its traceback).
Never a traceback. Python warnings become one line ``PROG: warning: ...`` each.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import NoReturn

from tqdm import tqdm

from ..control.profiles import ProfileError
from ..evaluation.indices import DeviationError
from ..faults.scenario import Command, FaultError, Scenario, parse_command
from ..io.atomic import check_interrupted, deferred_signals, remembered_interrupts
from ..io.bag_meta import BagError
from ..io.table import TableError
from ..oneline import EXIT_USAGE, fail, one_line
from ..schema import ParameterError, outside
from ..simulation import ScheduleError, SolverError

EXIT_SIGPIPE = 128 + 13
EXIT_INTERRUPTED = 128 + 2


class UsageError(ValueError):
    """A flag value that is out of its range or inconsistent with another."""


INPUT_ERRORS: tuple[type[Exception], ...] = (
    UsageError, ParameterError, ScheduleError, ProfileError, TableError, BagError, DeviationError,
    SolverError, FaultError,
)
"""Errors that mean "this input cannot be used" (each with a message naming the problem)."""


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr, exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {one_line(message)}\n")


def seconds(flag: str, value: float, *, low: float, high: float, low_open: bool = True) -> float:
    """``value`` if it is a finite number of seconds in (low, high] (``[low, high]`` with
    ``low_open=False``); raises UsageError naming ``flag`` and the range."""
    interval = outside(value, low, high, low_open=low_open)
    if interval is not None:
        raise UsageError(f"{flag}={value!r} s is outside {interval} s")
    return value


def fault_commands(scenario: Scenario | None, items: list[str]) -> list[Command]:
    """The ``--command ID=on@T`` items for ``scenario``; UsageError without a scenario."""
    if items and scenario is None:
        raise UsageError("--command needs --faults (the scenario that defines the fault ids)")
    return [parse_command(item, scenario) for item in items] if scenario is not None else []


def output_file(flag: str, path: Path) -> Path:
    """``path`` if a file can be created there (checked before a long run, not after it);
    raises UsageError naming ``flag`` for a directory or a missing parent directory."""
    if path.is_dir():
        raise UsageError(f"cannot write {flag} {path}: is a directory")
    if not path.resolve().parent.is_dir():
        raise UsageError(f"cannot write {flag} {path}: no such directory {path.resolve().parent}")
    return path


@contextmanager
def _one_line_warnings(prog: str) -> Iterator[None]:
    def show(message, category, filename, lineno, file=None, line=None):
        print(f"{prog}: warning: {one_line(str(message))}", file=sys.stderr)

    with warnings.catch_warnings():
        warnings.showwarning = show
        yield


def _quiet_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null so the interpreter's final flush
    does not complain."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def _pass_undecodable_bytes() -> None:
    """Let stdout write back the bytes of file names that are not UTF-8 (Python holds them
    as lone surrogates) instead of failing with UnicodeEncodeError."""
    reconfigure = getattr(sys.stdout, "reconfigure", None)
    if reconfigure is not None:
        try:
            reconfigure(errors="surrogateescape")
        except (OSError, ValueError):
            pass


def guarded(prog: str, run: Callable[[list[str] | None], int], argv: list[str] | None = None) -> int:
    """Exit status of ``run(argv)`` with every failure turned into one stderr line."""
    _pass_undecodable_bytes()
    try:
        with _one_line_warnings(prog), remembered_interrupts():
            status = run(argv)
            check_interrupted()
            sys.stdout.flush()
        return status
    except SystemExit as exc:  # argparse: --help (0) and usage errors (2, already one line)
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_SIGPIPE
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except INPUT_ERRORS as exc:
        return fail(prog, exc)
    except OSError as exc:  # unreadable input, unwritable output, full disk
        where = f"{exc.filename}: " if exc.filename else ""
        return fail(prog, f"{where}{exc.strerror or exc}")
    except MemoryError:
        return fail(prog, "out of memory (input too large)")
    except Exception as exc:  # a bug: still no traceback for the user
        if os.environ.get("EPC_ROS_DEBUG"):
            raise
        text = one_line(f"{type(exc).__name__}: {exc}")
        print(f"{prog}: internal error: {text} (EPC_ROS_DEBUG=1 shows the traceback)", file=sys.stderr)
        return 1


PROGRESS_DELAY_TTY = 0.5
PROGRESS_DELAY_LOG = 10.0
"""Seconds before a progress bar appears: on a terminal (cleared when done), and when stderr
is a file or pipe (a long batch run then logs its state every 10 s and its final state;
short runs and tests print nothing)."""


@contextmanager
def progress_bar(total: float, desc: str, unit: str) -> Iterator[Callable[[float], None]]:
    """A tqdm bar on stderr to ``total``; yields ``update(done)`` (absolute, not increment)."""
    tty = sys.stderr.isatty()
    delay = PROGRESS_DELAY_TTY if tty else PROGRESS_DELAY_LOG
    with deferred_signals():  # a bar cut in __init__ or close() prints noise from __del__
        bar = tqdm(total=total, desc=desc, unit=unit, delay=delay, mininterval=0.2 if tty else delay,
                   file=sys.stderr, leave=not tty, dynamic_ncols=tty,
                   bar_format=None if tty else "{desc}: {n:.4g}/{total:.4g} {unit} ({elapsed})")

    def update(done: float) -> None:
        check_interrupted()  # also where a swallowed Ctrl-C stops a long run
        bar.update(done - bar.n)

    try:
        yield update
    finally:
        with deferred_signals():
            bar.close()
