"""epc-sim as ROS_INTERFACE.md specifies: CSV in, CSV out, --set, exit 2 on bad input."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from epc_ros.cli.sim import run
from epc_ros.io.trace_csv import load_trace_csv
from epc_ros.models import make_model
from epc_ros.models.parameters import Disturbances, replace
from epc_ros.simulation import DutySchedule, simulate

ROOT = Path(__file__).resolve().parents[2]
DUTY = ROOT / "launch_scripts/manoeuvres/reference_clutch_cycle.csv"


def test_output_matches_library_and_grid(tmp_path):
    """--out writes t,p_ch,x_pst,... on the --dt-out grid; values equal simulate()."""
    out = tmp_path / "o.csv"
    assert run(["--model", "M1", "--duty", str(DUTY), "--t-end", "0.5", "--dt-out", "0.002", "--out", str(out)]) == 0
    assert out.read_text().splitlines()[0].startswith("t,p_ch,x_pst")
    tr = load_trace_csv(out)
    assert tr.t.size == 251 and tr.t[-1] == pytest.approx(0.5)
    ref = simulate(make_model("M1"), DutySchedule.from_csv(DUTY), 0.5, dt_out=0.002)
    np.testing.assert_allclose(tr.p_ch, ref.p_ch, rtol=1e-9)


def test_set_overrides_a_disturbance(tmp_path):
    """--set p_sup=7e5 gives the same result as the library with that disturbance."""
    out = tmp_path / "o.csv"
    assert run(["--model", "M2", "--duty", str(DUTY), "--t-end", "0.3", "--set", "p_sup=7e5", "--out", str(out)]) == 0
    ref = simulate(make_model("M2", d=replace(Disturbances(), {"p_sup": 7e5})), DutySchedule.from_csv(DUTY), 0.3)
    np.testing.assert_allclose(load_trace_csv(out).p_ch, ref.p_ch, rtol=1e-9)


def test_stdout_without_out():
    """Without --out the CSV goes to stdout (the installed command)."""
    proc = subprocess.run(
        [sys.executable, "-m", "epc_ros.cli.sim", "--model", "M0", "--duty", str(DUTY), "--t-end", "0.01"],
        capture_output=True, text=True, check=True,
    )
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("t,p_ch,x_pst,i_sl") and len(lines) == 12


@pytest.mark.parametrize(
    "csv_text, extra, needle",
    [
        ("t,sl,bl,se\n0,0,0,0\n", [], "missing column"),
        ("t,sl,bl,se,be\n0,0,0,0,0\n0,1,0,0,0\n", [], "increase"),
        ("t,sl,bl,se,be\n0,0,0,2,0\n", [], "se"),
        ("t,sl,bl,se,be\n0,nan,0,0,0\n", [], "nan is not a finite number"),
        ("t,sl,bl,se,be\n0,0,0,0,0\n1,0,0,0,0\n", ["--set", "p_supp=1"], "p_supp"),
        ("t,sl,bl,se,be\n0,0,0,0,0\n1,0,0,0,0\n", ["--set", "p_sup=-5"], "p_sup"),
        ("t,sl,bl,se,be\n0,0,0,0,0\n1,0,0,0,0\n", ["--model", "M9"], "M9"),
    ],
)
def test_bad_input_one_line_exit_2_no_file(tmp_path, csv_text, extra, needle):
    """Bad input: one-line error naming the problem on stderr, exit 2, no output file."""
    duty = tmp_path / "d.csv"
    duty.write_text(csv_text)
    out = tmp_path / "o.csv"
    args = ["--model", "M1", "--duty", str(duty), "--out", str(out)] + extra
    proc = subprocess.run([sys.executable, "-m", "epc_ros.cli.sim", *args], capture_output=True, text=True)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and needle in proc.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == [duty]
