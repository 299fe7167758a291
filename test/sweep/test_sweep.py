"""epc-sweep as ROS_INTERFACE.md specifies: rows equal single epc-sim / epc-eval runs, the same
rows on a separately started Dask cluster, resume after SIGINT/SIGTERM, bad grids exit 2."""

from __future__ import annotations

import csv
import functools
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from distributed import Client

from epc_ros.cli.eval import run as eval_run
from epc_ros.cli.sim import run as sim_run
from epc_ros.cli.sweep import run as sweep_run
from epc_ros.control import clutch_engagement
from epc_ros.io.trace_csv import load_trace_csv
from epc_ros.simulation import DutySchedule, reference_clutch_cycle
from epc_ros.sweep import (
    EngineError,
    Grid,
    SweepSpec,
    evaluate,
    load_grid,
    map_batches,
    remote_client,
    run_sweep,
)

ROOT = Path(__file__).resolve().parents[2]
DUTY = ROOT / "launch_scripts/manoeuvres/reference_clutch_cycle.csv"
REF = ROOT / "bags/reference_clutch_cycle"
T_END = "0.6"
GRID = "p_sup,T_amb,A_eff_bl\n6.5e5,283,4e-6\n9.5e5,293,\n8e5,303,3e-6\n-2e5,293,4e-6\n"
"""Three scenarios and a non-physical one (p_sup < 0); an empty A_eff_bl cell is refused,
so the second row below fills it."""


def _sweep(*args: str, timeout: float = 300.0) -> subprocess.CompletedProcess[str]:
    """epc-sweep in a process of its own, as a user starts it."""
    return subprocess.run([sys.executable, "-m", "epc_ros.cli.sweep", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def grid_csv(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("grid") / "grid.csv"
    path.write_text(GRID.replace("9.5e5,293,\n", "9.5e5,293,5.5e-6\n"))
    return path


@pytest.fixture(scope="module")
def local_run(grid_csv, tmp_path_factory) -> Path:
    """The M1 sweep of ``grid_csv`` with --reference on the embedded cluster (2 workers)."""
    out = tmp_path_factory.mktemp("local") / "results.csv"
    p = _sweep("--model", "M1", "--duty", str(DUTY), "--grid", str(grid_csv), "--out", str(out), "--t-end", T_END,
               "--dt-out", "0.002", "--reference", str(REF), "--workers", "2", "--plot", str(out.with_suffix(".png")))
    assert p.returncode == 0, p.stderr
    assert "4 scenarios (4 computed, 0 from an earlier run), 1 failed" in p.stdout
    return out


def test_rows_equal_single_epc_sim_and_epc_eval_runs(local_run, grid_csv, tmp_path, capsys):
    """Each ok row's figures are those of `epc-sim --set ...` (to its 10 digits), chi as `epc-eval`."""
    rows = _rows(local_run)
    assert list(rows[0]) == ["p_sup", "T_amb", "A_eff_bl", "p_ch_max", "x_pst_max", "p_ch_end", "x_pst_end",
                             "chi_p", "chi_x", "chi", "status"]
    grid = load_grid(grid_csv)
    assert [float(r["p_sup"]) for r in rows] == [row[0] for row in grid.rows]  # grid order
    for k, row in enumerate(rows[:3]):
        assert row["status"] == "ok"
        sets = [f"--set={name}={value!r}" for name, value in grid.overrides(k).items()]
        csv_k = tmp_path / f"sim{k}.csv"
        assert sim_run(["--model", "M1", "--duty", str(DUTY), "--t-end", T_END, "--dt-out", "0.002",
                        *sets, "--out", str(csv_k)]) == 0
        tr = load_trace_csv(csv_k)
        for name, value in (("p_ch_max", tr.p_ch.max()), ("x_pst_max", tr.x_pst.max()),
                            ("p_ch_end", tr.p_ch[-1]), ("x_pst_end", tr.x_pst[-1])):
            assert f"{float(row[name]):.10g}" == f"{value:.10g}", name
        capsys.readouterr()
        assert eval_run(["--reference", str(REF), "--candidate", str(csv_k), "--json"]) == 0
        chi = json.loads(capsys.readouterr().out)
        for name in ("chi_p", "chi_x", "chi"):
            assert float(row[name]) == pytest.approx(chi[name], rel=1e-7), name
    # physics: more supply pressure fills the chamber higher (rows 0 and 2 differ in p_sup)
    assert float(rows[2]["p_ch_max"]) > float(rows[0]["p_ch_max"])


def test_failing_scenario_is_a_row(local_run):
    """A non-physical override is a row: grid values kept, figures empty, the reason as status."""
    bad = _rows(local_run)[3]
    assert float(bad["p_sup"]) == -2e5
    assert bad["p_ch_max"] == "" and bad["chi"] == ""
    assert bad["status"].startswith("ParameterError: p_sup=-200000.0") and "outside its physical range" in bad["status"]


def test_plot_written(local_run):
    """--plot writes a PNG."""
    png = local_run.with_suffix(".png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000


@pytest.fixture(scope="module")
def dask_cluster(tmp_path_factory):
    """`dask scheduler` on loopback (no dashboard, a free port) and two `dask worker` processes."""
    d = tmp_path_factory.mktemp("dask")
    sched_file = d / "scheduler.json"
    dask = [sys.executable, "-m", "dask"]
    procs = [subprocess.Popen([*dask, "scheduler", "--host", "127.0.0.1", "--no-dashboard", "--port", "0",
                               "--scheduler-file", str(sched_file)], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, cwd=d)]
    try:
        deadline = time.monotonic() + 60
        address = None
        while address is None and time.monotonic() < deadline:  # dask writes the file in place: parse it whole
            try:
                address = json.loads(sched_file.read_text())["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.1)
        assert address is not None, "the dask scheduler never wrote its address"
        assert address.startswith("tcp://127.0.0.1:")
        for n in range(2):
            procs.append(subprocess.Popen([*dask, "worker", address, "--host", "127.0.0.1", "--nthreads", "1",
                                           "--no-dashboard", "--name", f"w{n}"], stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL, cwd=d))
        with Client(address, timeout=60) as client:  # both workers registered before any test uses them
            client.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


def test_existing_cluster_gives_identical_rows(dask_cluster, local_run, grid_csv, tmp_path):
    """--scheduler on a separately started scheduler + 2 workers: the same file, byte for byte."""
    out = tmp_path / "remote.csv"
    p = _sweep("--model", "M1", "--duty", str(DUTY), "--grid", str(grid_csv), "--out", str(out), "--t-end", T_END,
               "--dt-out", "0.002", "--reference", str(REF), "--scheduler", dask_cluster, "--batch-size", "1")
    assert p.returncode == 0, p.stderr
    assert f"2 workers on {dask_cluster}" in p.stdout
    assert out.read_text() == local_run.read_text()


def test_map_batches_on_a_cluster_keeps_item_order(dask_cluster):
    """map_batches on the cluster equals the plain loop, for any batch size."""
    items = [{"p_sup": p} for p in np.linspace(6e5, 1e6, 7)]
    fn = functools.partial(evaluate, SweepSpec("M2", schedule=reference_clutch_cycle(), t_end=0.3))
    expected = [fn(x) for x in items]
    with remote_client(dask_cluster) as client:
        for size in (None, 1, 3, 100):
            assert map_batches(fn, items, client=client, batch_size=size) == expected


def test_workers_of_another_epc_ros_are_refused(dask_cluster, tmp_path, monkeypatch):
    """Workers whose kernel sources differ from the client's: EngineError naming both, no file."""
    import epc_ros.sweep.run as run_module

    monkeypatch.setattr(run_module, "FINGERPRINT", "another-version")
    out = tmp_path / "r.csv"
    expected = r"2 of 2 Dask workers .* run another epc_ros .*here another-version"
    with remote_client(dask_cluster) as client, pytest.raises(EngineError, match=expected):
        run_sweep(SweepSpec("M2", schedule=reference_clutch_cycle(), t_end=0.1), Grid(("p_sup",), ((8e5,),)),
                  client, out=out)
    assert not out.exists() and not out.with_name("r.csv.sweep.json").exists()


# ------------------------------------------------------------------ resume after an interrupt
N_RESUME = 40
"""Scenarios of the resume test: enough that neither run ends before its interrupt (with 16, the
second run, on two workers, once finished all 10 it had left before the test saw its rows)."""


def _wait_rows(path: Path, n: int, proc: subprocess.Popen, timeout: float = 300.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        if path.exists() and len(path.read_text().splitlines()) > n:
            return
        time.sleep(0.05)
    raise AssertionError(f"{path}: fewer than {n} rows before the run ended or {timeout} s passed")


def test_resume_after_sigint_and_sigterm(dask_cluster, tmp_path):
    """Ctrl-C (SIGINT to the process group, embedded cluster) and SIGTERM (to the process, on
    the existing cluster) leave the finished rows; rerunning computes only the missing ones;
    the end result equals an uninterrupted run."""
    grid_csv = tmp_path / "grid.csv"
    grid_csv.write_text("p_sup\n" + "".join(f"{float(p)!r}\n" for p in np.linspace(6e5, 1e6, N_RESUME)))
    out = tmp_path / "r.csv"
    cmd = [sys.executable, "-m", "epc_ros.cli.sweep", "--model", "M1", "--closed-loop", "clutch_engagement",
           "--t-end", "0.8", "--grid", str(grid_csv), "--out", str(out), "--batch-size", "1"]
    seen: list[dict[str, str]] = []
    for sig, engine in ((signal.SIGINT, ["--workers", "1"]), (signal.SIGTERM, ["--scheduler", dask_cluster])):
        proc = subprocess.Popen(cmd + engine, start_new_session=True, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, cwd=ROOT)
        try:
            _wait_rows(out, len(seen) + 2, proc)
            (os.killpg if sig == signal.SIGINT else os.kill)(proc.pid, sig)  # Ctrl-C reaches the group
            stdout, stderr = proc.communicate(timeout=120)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
        assert proc.returncode == (130 if sig == signal.SIGINT else 143), stderr
        assert "Traceback" not in stderr, stderr
        rows = _rows(out)
        assert len(seen) < len(rows) < N_RESUME, "interrupt came too late to test a resume"
        assert rows[:len(seen)] == seen
        assert f"({len(rows) - len(seen)} computed, {len(seen)} from an earlier run)" in stdout
        assert json.loads(out.with_name("r.csv.sweep.json").read_text())["state"] == "interrupted"
        seen = rows
    p = subprocess.run(cmd + ["--scheduler", dask_cluster], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    assert f"({N_RESUME - len(seen)} computed, {len(seen)} from an earlier run)" in p.stdout
    spec = SweepSpec("M1", profile=clutch_engagement(), t_end=0.8)
    whole = tmp_path / "whole.csv"
    res = run_sweep(spec, load_grid(grid_csv), out=whole)  # uninterrupted, in this process
    assert res.computed == N_RESUME and res.failed == 0
    assert out.read_text() == whole.read_text()
    assert all(float(r["rms_error"]) < 2e-3 for r in _rows(out))  # the controller tracks on every plant


def test_ctrl_c_while_the_cluster_starts(tmp_path):
    """Ctrl-C while the embedded cluster starts: it is closed, one line, exit 130, no results,
    no process left behind."""
    import psutil

    grid = tmp_path / "g.csv"
    grid.write_text("p_sup\n" + "".join(f"{6e5 + k * 1e3!r}\n" for k in range(200)))
    out = tmp_path / "r.csv"
    proc = subprocess.Popen([sys.executable, "-m", "epc_ros.cli.sweep", "--model", "M1", "--duty", str(DUTY),
                             "--grid", str(grid), "--out", str(out), "--workers", "2"], start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    try:
        me = psutil.Process(proc.pid)
        deadline = time.monotonic() + 120
        while not me.children() and time.monotonic() < deadline:  # the forkserver: the cluster is starting
            time.sleep(0.02)
        assert me.children(), "the cluster never started"
        os.killpg(proc.pid, signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130 and stderr == "epc-sweep: interrupted\n" and stdout == "", stderr
    assert not out.exists() and not out.with_name("r.csv.sweep.json").exists()
    assert not _session(proc.pid, wait=30.0), "processes of the sweep left behind"


def test_a_ctrl_c_swallowed_while_the_cluster_starts_still_interrupts(tmp_path, monkeypatch, capsys):
    """A Ctrl-C whose KeyboardInterrupt Python swallowed while the cluster started (inside an
    import lock's callback: seen in CI, where the sweep then ran to the end with exit 0):
    'interrupted', exit 130, no results file."""
    import contextlib

    import epc_ros.cli.engine as engine_cli

    @contextlib.contextmanager
    def starting_cluster(*_args, **_kwargs):
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.5)  # the handler runs here
        except KeyboardInterrupt:
            pass  # what such a callback does with it
        yield None  # no cluster: the scenarios would run in this process

    monkeypatch.setattr(engine_cli, "local_client", starting_cluster)
    grid = tmp_path / "g.csv"
    grid.write_text("p_sup\n6e5\n7e5\n")
    out = tmp_path / "r.csv"
    assert sweep_run(["--model", "M1", "--duty", str(DUTY), "--grid", str(grid), "--out", str(out)]) == 130
    assert capsys.readouterr().err.endswith("epc-sweep: interrupted\n")
    assert not out.exists() and not out.with_name("r.csv.sweep.json").exists()


FORKSERVER_SPAWN_SCRIPT = """
import multiprocessing.forkserver, multiprocessing.resource_tracker, os, signal, subprocess, sys, time
from epc_ros.io.atomic import check_interrupted, remembered_interrupts
from epc_ros.sweep import engine

seen = []
def ensure_running():  # as multiprocessing's: the resource tracker first, then the spawn
    multiprocessing.resource_tracker.ensure_running()
    seen.append(signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, set()))
    child = subprocess.run([sys.executable, "-c", "import signal; print(signal.SIGINT in "
                            "signal.pthread_sigmask(signal.SIG_BLOCK, set()))"], capture_output=True, text=True)
    seen.append(child.stdout.strip() == "True")
    os.kill(os.getpid(), signal.SIGINT)  # a Ctrl-C reaches the process group mid-spawn
    time.sleep(0.2)  # the signal would be handled here, were it not held
    seen.append("spawned")

multiprocessing.forkserver.ensure_running = ensure_running
with remembered_interrupts():
    try:
        engine._start_preloaded_forkserver()
        seen.append("not interrupted")
    except KeyboardInterrupt:
        seen.append("interrupted")
    try:
        check_interrupted()
    except KeyboardInterrupt:
        seen.append("remembered")
seen.append(signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, set()))
print(seen)
"""


def test_ctrl_c_while_the_forkserver_is_spawned_is_not_lost():
    """Ctrl-C in the moment the workers' server is spawned (where the signal used to be ignored:
    seen in CI as a sweep that ran to the end with exit 0) is delivered once the spawn is done,
    and remembered. The server starts with SIGINT blocked, also in a fresh process where
    multiprocessing's resource tracker (which unblocks SIGINT after its own spawn; seen in CI as
    a server killed in its start-up) is not running yet. Afterwards nothing is left blocked."""
    out = subprocess.run([sys.executable, "-c", FORKSERVER_SPAWN_SCRIPT], capture_output=True, text=True,
                         cwd=ROOT, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[True, True, 'spawned', 'interrupted', 'remembered', False]", out.stdout


def test_the_workers_server_ignores_ctrl_c_once_preloaded():
    """The preload module turns the inherited block into SIGINT ignored (no pending Ctrl-C kept)."""
    code = ("import os, signal; signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT}); "
            "os.kill(os.getpid(), signal.SIGINT); import epc_ros.sweep._preload; "
            "print(signal.getsignal(signal.SIGINT) is signal.SIG_IGN, "
            "signal.SIGINT in signal.pthread_sigmask(signal.SIG_BLOCK, set()))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert out.returncode == 0 and out.stdout.split() == ["True", "False"], out.stderr


def _session(sid: int, wait: float) -> list[int]:
    """Processes of session ``sid`` (the sweep's forkserver and workers) still alive after up to ``wait`` s."""
    import psutil

    deadline = time.monotonic() + wait
    while True:
        left = []
        for pid in psutil.pids():
            try:
                if os.getsid(pid) == sid and psutil.Process(pid).status() != psutil.STATUS_ZOMBIE:
                    left.append(pid)
            except (OSError, psutil.Error):
                pass
        if not left or time.monotonic() > deadline:
            return left
        time.sleep(0.2)


# ------------------------------------------------------------------ bad input: exit 2, no output
BAD_GRIDS = {
    "unknown symbol": ("p_sup,p_sUp\n8e5,8e5\n", "unknown symbol 'p_sUp'"),
    "NaN": ("p_sup\n8e5\nnan\n", "must be finite"),
    "inf": ("T_amb\ninf\n", "must be finite"),
    "empty": ("", "empty"),
    "header only": ("p_sup\n", "no scenario rows"),
    "not a number": ("p_sup\n8 bar\n", "not a number: '8 bar'"),
    "empty cell": (GRID, "not a number: ''"),
    "ragged": ("p_sup,T_amb\n8e5\n", "1 values for 2 columns"),
    "twice": ("p_sup,p_sup\n8e5,8e5\n", "twice"),
}


@pytest.mark.parametrize("case", sorted(BAD_GRIDS))
def test_bad_grid_exits_2_without_output(case, tmp_path, capsys):
    """A bad grid: one line on stderr naming the problem, exit 2, neither results nor manifest."""
    text, message = BAD_GRIDS[case]
    grid = tmp_path / "g.csv"
    grid.write_text(text)
    out = tmp_path / "r.csv"
    assert sweep_run(["--model", "M1", "--duty", str(DUTY), "--grid", str(grid), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("epc-sweep: error: ") and message in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.csv"]


@pytest.mark.parametrize("args, message", [
    (["--set", "p_sup=7e5"], "p_sup: both a grid column and --set"),
    (["--set", "m_pst=-1"], "m_pst=-1.0"),
    (["--workers", "0"], "--workers must be >= 1"),
    (["--t-end", "nan"], "--t-end must be > 0"),
    (["--scheduler", "localhost"], "tcp://HOST:PORT"),
    (["--reference", "nowhere"], "nowhere: no such file"),
])
def test_bad_arguments_exit_2_without_output(args, message, tmp_path, capsys):
    """Bad options: one line, exit 2, no output."""
    grid = tmp_path / "g.csv"
    grid.write_text("p_sup\n8e5\n")
    out = tmp_path / "r.csv"
    assert sweep_run(["--model", "M1", "--duty", str(DUTY), "--grid", str(grid), "--out", str(out), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not out.exists()


def test_grid_from_a_spreadsheet(tmp_path):
    """A grid saved by a spreadsheet (byte-order mark, CRLF, spaces, blank lines) reads as typed."""
    path = tmp_path / "g.csv"
    path.write_bytes("\ufeffp_sup, T_amb\r\n 7e5 ,283\r\n\r\n8.5E5,  300.5\r\n".encode())
    g = load_grid(path)
    assert g.columns == ("p_sup", "T_amb") and g.rows == ((7e5, 283.0), (8.5e5, 300.5))


def test_results_of_another_sweep_are_refused(tmp_path, capsys):
    """An --out made by another sweep (or by someone else) is neither resumed nor overwritten."""
    grid = Grid(("p_sup",), ((7e5,), (8e5,)))
    out = tmp_path / "r.csv"
    run_sweep(SweepSpec("M2", schedule=DutySchedule.from_csv(DUTY), t_end=0.2), grid, out=out)
    before = out.read_text()
    grid_csv = tmp_path / "g.csv"
    grid_csv.write_text("p_sup\n7e5\n8e5\n")
    assert sweep_run(["--model", "M1", "--duty", str(DUTY), "--t-end", "0.2", "--grid", str(grid_csv),
                      "--out", str(out)]) == 2
    assert "made by a different sweep (differs in: model)" in capsys.readouterr().err
    other = tmp_path / "other.csv"
    other.write_text("a,b\n1,2\n")
    assert sweep_run(["--model", "M1", "--duty", str(DUTY), "--grid", str(grid_csv), "--out", str(other)]) == 2
    assert "not written by epc-sweep" in capsys.readouterr().err
    assert out.read_text() == before and other.read_text() == "a,b\n1,2\n"


def test_in_process_run_equals_evaluate_and_counts_failures():
    """run_sweep without a client: rows in grid order, each the scenario's own evaluate()."""
    grid = Grid(("p_sup", "V_d"), ((7e5, 5.59e-4), (9e5, 0.0), (1e6, 4e-4)))
    spec = SweepSpec("M1", schedule=DutySchedule.from_csv(DUTY), t_end=0.4)
    res = run_sweep(spec, grid)
    assert res.computed == 3 and res.failed == 1 and not res.interrupted
    assert res.rows[1]["status"].startswith("ParameterError: V_d=0.0")
    for k in (0, 2):
        assert res.rows[k] == {**grid.overrides(k), **evaluate(spec, grid.overrides(k))}
        assert res.rows[k]["status"] == "ok" and math.isfinite(res.rows[k]["x_pst_end"])
    # a smaller dead volume fills faster: the higher-pressure, smaller-volume row ends higher
    assert res.rows[2]["x_pst_max"] > res.rows[0]["x_pst_max"]


def test_progress_bar_on_a_terminal_and_summary(tmp_path):
    """On a terminal, stderr shows a tqdm bar up to n/n scenarios; stdout the one-line summary."""
    import fcntl
    import pty
    import struct
    import termios

    grid = tmp_path / "g.csv"
    grid.write_text("p_sup\n7e5\n8e5\n9e5\n")
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    proc = subprocess.Popen([sys.executable, "-m", "epc_ros.cli.sweep", "--model", "M2", "--duty", str(DUTY),
                             "--t-end", "0.3", "--grid", str(grid), "--out", str(tmp_path / "r.csv"),
                             "--workers", "1", "--batch-size", "1"],
                            stdout=subprocess.PIPE, stderr=slave, text=True, cwd=ROOT)
    os.close(slave)
    err = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:  # the terminal closed: the process is done with it
            break
        if not chunk:
            break
        err += chunk
    stdout, _ = proc.communicate(timeout=300)
    os.close(master)
    assert proc.returncode == 0, err.decode(errors="replace")
    bar = err.decode(errors="replace")
    assert "3/3" in bar and "scenario/s" in bar and "100%" in bar, bar
    assert stdout.count("\n") == 1 and "3 scenarios (3 computed, 0 from an earlier run), 0 failed" in stdout
    assert "scenarios/s" in stdout and "1 worker on the embedded local cluster" in stdout
