"""cli.common.guarded: every way a tool's run can end becomes an exit status and at most
one stderr line; the flag helpers refuse values out of range."""

from __future__ import annotations

import os
import signal
import time
import warnings
from pathlib import Path

import pytest

from epc_ros.cli import common
from epc_ros.cli.common import UsageError, guarded, output_file, seconds
from epc_ros.io.atomic import atomic_text
from epc_ros.models.parameters import ParameterError


def _raises(exc: BaseException):
    def run(argv):
        raise exc
    return run


@pytest.mark.parametrize("exc, status, line", [
    (ParameterError("p_sup=1e+30 [Pa] is outside"), 2, "tool: error: p_sup=1e+30 [Pa] is outside"),
    (UsageError("--t-end=inf s\nis outside"), 2, "tool: error: --t-end=inf s is outside"),
    (FileNotFoundError(2, "No such file or directory", "/x.csv"), 2, "tool: error: /x.csv: No such file or directory"),
    (OSError(28, "No space left on device"), 2, "tool: error: No space left on device"),
    (MemoryError(), 2, "tool: error: out of memory (input too large)"),
    (KeyboardInterrupt(), common.EXIT_INTERRUPTED, "tool: interrupted"),
    (ZeroDivisionError("float division by zero"), 1,
     "tool: internal error: ZeroDivisionError: float division by zero (EPC_ROS_DEBUG=1 shows the traceback)"),
])
def test_every_failure_is_one_line(capsys, monkeypatch, exc, status, line):
    """Input errors, OS errors, Ctrl-C and bugs: the documented status and one line."""
    monkeypatch.delenv("EPC_ROS_DEBUG", raising=False)
    assert guarded("tool", _raises(exc)) == status
    assert capsys.readouterr().err.splitlines() == [line]


def test_broken_pipe_is_quiet(capfd, monkeypatch):
    """A BrokenPipeError (stdout closed by its reader): exit 141 and nothing on stderr."""
    monkeypatch.setattr(common, "_quiet_stdout", lambda: None)  # keep pytest's stdout
    assert guarded("tool", _raises(BrokenPipeError(32, "Broken pipe"))) == common.EXIT_SIGPIPE
    assert capfd.readouterr().err == ""


def test_debug_re_raises_bugs(monkeypatch):
    """EPC_ROS_DEBUG=1: a bug keeps its traceback (for developers)."""
    monkeypatch.setenv("EPC_ROS_DEBUG", "1")
    with pytest.raises(ZeroDivisionError):
        guarded("tool", _raises(ZeroDivisionError("x")))


def test_usage_errors_and_warnings_are_one_line(capsys):
    """argparse errors keep their status; a Python warning is one ``warning:`` line."""
    def run(argv):
        warnings.warn("overflow encountered\n in exp", RuntimeWarning, stacklevel=1)
        return 0

    assert guarded("tool", run) == 0
    assert capsys.readouterr().err.splitlines() == ["tool: warning: overflow encountered in exp"]
    parser = common.OneLineParser(prog="tool")
    parser.add_argument("--x", type=float)
    assert guarded("tool", lambda argv: parser.parse_args(argv) and 0, ["--x", "abc"]) == 2
    assert capsys.readouterr().err.splitlines() == ["tool: error: argument --x: invalid float value: 'abc'"]
    assert guarded("tool", lambda argv: parser.parse_args(argv) and 0, ["a\x0cb\u2028c"]) == 2
    assert capsys.readouterr().err.splitlines() == ["tool: error: unrecognized arguments: a b c"]


def test_seconds_checks_the_range():
    """seconds(): finite and inside (low, high] (or [low, high]); the flag is named."""
    assert seconds("--d", 0.0, low=0.0, high=1.0, low_open=False) == 0.0
    assert seconds("--d", 1.0, low=0.0, high=1.0) == 1.0
    for value in (0.0, 1.5, float("nan"), float("inf")):
        with pytest.raises(UsageError, match=r"--d=.* s is outside \(0, 1\] s"):
            seconds("--d", value, low=0.0, high=1.0)


def test_output_file_is_checked_before_the_run(tmp_path):
    """output_file(): a directory or a missing parent is refused, naming the flag."""
    assert output_file("--out", tmp_path / "o.csv") == tmp_path / "o.csv"
    with pytest.raises(UsageError, match="cannot write --out .*: is a directory"):
        output_file("--out", tmp_path)
    with pytest.raises(UsageError, match="--plot .*: no such directory"):
        output_file("--plot", tmp_path / "none" / "p.png")
    assert isinstance(output_file("--out", Path("o.csv")), Path)


def test_a_swallowed_ctrl_c_still_interrupts_and_leaves_no_file(tmp_path, capsys):
    """Ctrl-C whose KeyboardInterrupt Python swallows (inside an import lock's or a weakref's
    callback: seen in CI, where a run then finished with exit 0 and wrote its output) still
    ends the tool with 'interrupted', exit 130, and no output file."""
    out = tmp_path / "out.csv"

    def run(argv):
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.5)  # the handler runs here
        except KeyboardInterrupt:
            pass  # what such a callback does with it
        with atomic_text(out) as fh:
            fh.write("t\n0\n")
        return 0

    assert guarded("epc-x", run, []) == common.EXIT_INTERRUPTED
    assert list(tmp_path.iterdir()) == []
    assert capsys.readouterr().err == "epc-x: interrupted\n"
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
    with atomic_text(out) as fh:  # the remembered interrupt was that run's: a later write completes
        fh.write("t\n0\n")
    assert out.read_text() == "t\n0\n"
