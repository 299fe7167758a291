"""How an offline tool's process ends when its surroundings fail: a closed stdout (quiet,
exit 141), a full disk (one error line, exit 2), SIGTERM, SIGHUP or Ctrl-C while writing
(no output file and no hidden temporary left behind); and its progress on stderr."""

from __future__ import annotations

import gc
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from epc_ros.cli import common, sim

ROOT = Path(__file__).resolve().parents[2]
DUTY = ROOT / "launch_scripts/manoeuvres/reference_clutch_cycle.csv"
WAIT = 300.0
"""Longest wait for a subprocess [s] (generous: the machine may be loaded)."""


def _sim(*args: str, **kwargs) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "epc_ros.cli.sim", "--model", "M2", "--duty", str(DUTY), *args],
                            **kwargs)


def _no_noise(stderr: str) -> None:
    for word in ("Traceback", "Exception ignored", "BrokenPipe", "error:"):
        assert word not in stderr, stderr


def test_closed_stdout_ends_quietly_with_141():
    """``epc-sim ... | head -1``: the reader goes away after one line; the tool ends with
    exit status 141 (as SIGPIPE would) and nothing on stderr but progress."""
    proc = _sim("--t-end", "2", "--dt-out", "1e-4", stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout.readline().startswith(b"t,p_ch,x_pst")
    proc.stdout.close()
    _, err = proc.communicate(timeout=WAIT)
    assert proc.returncode == common.EXIT_SIGPIPE
    _no_noise(err.decode())


def test_full_disk_on_stdout_is_one_error_line():
    """stdout on /dev/full (a full disk): one error line naming it, exit status 2."""
    with open("/dev/full", "w") as full:
        proc = _sim("--t-end", "0.5", stdout=full, stderr=subprocess.PIPE, text=True)
        _, err = proc.communicate(timeout=WAIT)
    assert proc.returncode == 2
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("epc-sim: error: ") and "No space left" in lines[0], err


def _wait_for_temporary(directory: Path, proc: subprocess.Popen) -> Path:
    """The hidden temporary output file once it exists (created before the run, then
    written at its end)."""
    deadline = time.monotonic() + WAIT
    while time.monotonic() < deadline:
        found = [p for p in directory.iterdir() if p.name.startswith(".out.csv.")]
        if found:
            return found[0]
        assert proc.poll() is None, "the tool ended before it started writing"
        time.sleep(0.005)
    raise AssertionError("no temporary output file appeared")


def _wait_for_rows(tmp: Path, proc: subprocess.Popen) -> None:
    """Until the temporary output holds data (the tool is writing rows)."""
    deadline = time.monotonic() + WAIT
    while time.monotonic() < deadline and tmp.exists() and tmp.stat().st_size == 0:
        assert proc.poll() is None, "the tool ended before it wrote"
        time.sleep(0.005)


@pytest.mark.parametrize("signum, status", [
    (signal.SIGTERM, -signal.SIGTERM),
    (signal.SIGHUP, -signal.SIGHUP),
    (signal.SIGINT, common.EXIT_INTERRUPTED),
])
@pytest.mark.parametrize("phase", ["simulating", "writing"])
def test_signal_leaves_no_file(tmp_path, signum, status, phase):
    """SIGTERM or SIGHUP while simulating or with the output half written: the temporary
    file is removed and the process still dies of the signal; Ctrl-C: the same,
    ``interrupted``, exit 130."""
    out = tmp_path / "out.csv"
    proc = _sim("--t-end", "40", "--dt-out", "2e-4", "--out", str(out), stderr=subprocess.PIPE, text=True)
    tmp = _wait_for_temporary(tmp_path, proc)
    if phase == "writing":
        _wait_for_rows(tmp, proc)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=WAIT)
    assert proc.returncode == status, err
    assert not tmp.exists() and list(tmp_path.iterdir()) == []
    _no_noise(err)
    if signum == signal.SIGINT:
        assert err.strip().splitlines()[-1] == "epc-sim: interrupted"


def test_output_appears_complete_or_not_at_all(tmp_path):
    """An uninterrupted run renames its temporary onto --out: one file with every row,
    created with the usual permissions (not mkstemp's 0600)."""
    out = tmp_path / "out.csv"
    proc = _sim("--t-end", "0.2", "--out", str(out), stderr=subprocess.PIPE, text=True)
    _, err = proc.communicate(timeout=WAIT)
    assert proc.returncode == 0, err
    assert list(tmp_path.iterdir()) == [out] and len(out.read_text().splitlines()) == 202
    umask = os.umask(0o022)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask


def test_long_run_shows_progress_on_stderr(cli, tmp_path, monkeypatch):
    """A run longer than the progress delay reports its simulated time and rows on stderr
    (the delay is set to 0 here; a real run waits 10 s, or 0.5 s on a terminal)."""
    monkeypatch.setattr(common, "PROGRESS_DELAY_LOG", 0.0)
    res = cli.call("epc-sim", sim.run, ["--model", "M2", "--duty", str(DUTY), "--t-end", "1",
                                        "--out", str(tmp_path / "o.csv")], allowed=(0,))
    assert "epc-sim M2: " in res.err and " s (" in res.err
    assert "epc-sim writing: " in res.err and "rows" in res.err


def test_ctrl_c_inside_the_progress_bars_constructor_is_one_clean_line(cli, tmp_path, monkeypatch):
    """Ctrl-C that lands while tqdm builds the bar (CI: a half-built bar's ``__del__``
    printed an ignored AttributeError): the run still ends ``interrupted``, exit 130,
    nothing unraisable, no file."""
    unraisable: list = []
    monkeypatch.setattr(sys, "unraisablehook", unraisable.append)

    class CutBar(common.tqdm):
        def __setattr__(self, name, value):
            super().__setattr__(name, value)
            if name == "disable" and not hasattr(self, "pos"):  # CI's spot: close() needs pos
                os.kill(os.getpid(), signal.SIGINT)

    monkeypatch.setattr(common, "tqdm", CutBar)
    out = tmp_path / "o.csv"
    res = cli.call("epc-sim", lambda argv: common.guarded("epc-sim", sim.run, argv),
                   ["--model", "M2", "--duty", str(DUTY), "--t-end", "1", "--out", str(out)],
                   allowed=(common.EXIT_INTERRUPTED,))
    gc.collect()
    assert unraisable == [] and res.err.strip().splitlines()[-1] == "epc-sim: interrupted"
    assert list(tmp_path.iterdir()) == []
