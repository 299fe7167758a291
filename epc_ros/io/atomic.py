"""Atomic file writes: the target appears complete or not at all.

The data goes to a hidden temporary file beside the target, renamed onto it when
complete. Any error (a full disk, a broken pipe, an exception) removes the temporary
file. So do SIGTERM and SIGHUP while the file is open, as long as nobody else handles
them (their default action kills the process without cleanup): the handler raises,
the temporary file is removed, then the signal is delivered again with its default
action, so the process ends as the sender asked.

A target that exists and is no regular file (``/dev/null``, ``/dev/stdout``, a FIFO) is
written in place, never replaced.
"""

from __future__ import annotations

import os
import signal
import stat
import tempfile
import threading
from collections.abc import Iterator
from contextlib import AbstractContextManager, contextmanager
from pathlib import Path
from types import FrameType
from typing import IO, Any, TextIO, cast

CLEANUP_SIGNALS: tuple[signal.Signals, ...] = (signal.SIGTERM, signal.SIGHUP)


class _Terminated(BaseException):
    """Raised by the temporary handler of a cleanup signal (not an Exception: nothing
    on the way out should swallow it)."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


def _raise(signum: int, frame: FrameType | None) -> None:
    raise _Terminated(signum)


@contextmanager
def _cleanup_on_signals() -> Iterator[None]:
    """While inside: SIGTERM/SIGHUP that would kill the process raise _Terminated."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.getsignal(s) for s in CLEANUP_SIGNALS}
    ours = [s for s, h in previous.items() if h == signal.SIG_DFL]
    for s in ours:
        signal.signal(s, _raise)
    try:
        yield
    finally:
        for s in ours:
            signal.signal(s, previous[s])


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_text(path: str | Path) -> AbstractContextManager[TextIO]:
    """Open a temporary text file beside ``path`` for writing; rename it onto ``path`` on
    success, remove it on any error or cleanup signal (no partial output file)."""
    return cast("AbstractContextManager[TextIO]", _atomic(path, binary=False))


def atomic_bytes(path: str | Path) -> AbstractContextManager[IO[bytes]]:
    """:func:`atomic_text` for binary data (e.g. a PNG)."""
    return cast("AbstractContextManager[IO[bytes]]", _atomic(path, binary=True))


def _special(path: Path) -> bool:
    """True for an existing target that is no regular file (``/dev/null``, ``/dev/stdout``,
    a FIFO): it is written in place, never replaced by a renamed file."""
    try:
        return not stat.S_ISREG(os.stat(path).st_mode)
    except OSError:
        return False


INTERRUPTING_SIGNALS = {signal.SIGINT, *CLEANUP_SIGNALS}

_interrupted = False


def interrupt(signum: int, frame: FrameType | None) -> None:
    """SIGINT handler: KeyboardInterrupt, as Python's own, and remembered. Python swallows
    an exception raised inside some callbacks (an import lock's, a weakref's, a __del__;
    seen when Ctrl-C hit a lazy import mid-run): the run then went on and wrote its output.
    Remembered, the interrupt stops the next atomic write from completing
    (:func:`check_interrupted`)."""
    global _interrupted
    _interrupted = True
    raise KeyboardInterrupt


def check_interrupted() -> None:
    """Raise KeyboardInterrupt if :func:`interrupt` was called (its own may have been lost)."""
    if _interrupted:
        raise KeyboardInterrupt


def interrupt_handled() -> None:
    """Forget the remembered interrupt: for code that caught its KeyboardInterrupt on purpose
    and goes on to write what it has (a sweep's finished rows)."""
    global _interrupted
    _interrupted = False


@contextmanager
def remembered_interrupts() -> Iterator[None]:
    """While inside (main thread, default Ctrl-C handling): SIGINT goes to :func:`interrupt`.
    The interrupt is remembered within the outermost such scope only: leaving it forgets it (a
    run interrupted in-process leaves the next one's writes alone)."""
    global _interrupted
    ours = (threading.current_thread() is threading.main_thread()
            and signal.getsignal(signal.SIGINT) is signal.default_int_handler)
    if ours:  # the outermost scope (nested ones share it)
        _interrupted = False
        signal.signal(signal.SIGINT, interrupt)
    try:
        yield
    finally:
        if ours:
            _interrupted = False
            signal.signal(signal.SIGINT, signal.default_int_handler)


@contextmanager
def deferred_signals() -> Iterator[None]:
    """While inside (main thread): Ctrl-C, SIGTERM and SIGHUP are held, then delivered on
    leaving. For steps that must not be cut in half: a temporary file whose name is not yet
    recorded, an object half constructed (a tqdm bar cut in ``__init__`` prints an ignored
    exception from its ``__del__``)."""
    pending: list[int] = []
    previous: dict[signal.Signals, Any] = {}
    if threading.current_thread() is threading.main_thread():
        for sig in INTERRUPTING_SIGNALS:
            if signal.getsignal(sig) is not None:
                previous[sig] = signal.signal(sig, lambda signum, frame: pending.append(signum))
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        for signum in pending:
            os.kill(os.getpid(), signum)


def _create_temporary(out: Path, created: list[str], path: str | Path) -> int:
    """A new hidden temporary file beside ``out`` (its name appended to ``created``, its
    descriptor returned). Signals arriving meanwhile are deferred until the name is
    recorded: none can leave an unrecorded file."""
    with deferred_signals():
        try:
            fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", dir=out.parent)
            created.append(tmp)
            return fd
        except OSError as exc:  # name the target, not the temporary
            raise OSError(exc.errno, exc.strerror, str(path)) from None


@contextmanager
def _atomic(path: str | Path, *, binary: bool) -> Iterator[IO]:
    if _special(Path(path)):
        with open(path, "wb") if binary else open(path, "w", newline="") as fh:
            yield fh
        return
    out = Path(path).resolve()
    created: list[str] = []
    try:
        with _cleanup_on_signals():
            try:
                fd = _create_temporary(out, created, path)
                os.fchmod(fd, 0o666 & ~_umask())  # as open() would create it, not mkstemp's 0600
                with (os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", newline="")) as fh:
                    yield fh
                check_interrupted()  # a Ctrl-C that Python swallowed still leaves no file
                os.replace(created[0], out)
            finally:
                for tmp in created:
                    if os.path.exists(tmp):
                        os.unlink(tmp)
    except _Terminated as exc:
        signal.signal(exc.signum, signal.SIG_DFL)
        os.kill(os.getpid(), exc.signum)
        raise SystemExit(128 + exc.signum) from None  # not reached: the default action ends the process
