"""epc-eval: output as the contract specifies, one-line errors with exit status 2."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from epc_ros import topics
from epc_ros.cli.eval import run
from epc_ros.io.bag_writer import BagWriter

REF = "reference_clutch_cycle"


def test_json_output_has_exactly_the_three_indices(bags_dir, capsys):
    """--json prints one object {chi_p, chi_x, chi}; a bag against itself gives zeros."""
    assert run(["--reference", str(bags_dir / REF), "--candidate", str(bags_dir / REF), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out == {"chi_p": 0.0, "chi_x": 0.0, "chi": 0.0}


def test_supply_pressure_bag_deviates(bags_dir, capsys):
    """The 6 bar supply bag deviates from the reference cycle with chi = hypot(chi_p, chi_x)."""
    assert run(["--reference", str(bags_dir / REF), "--candidate",
                str(bags_dir / f"{REF}_p_sup_6bar"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["chi"] > 0.1
    assert out["chi"] == pytest.approx((out["chi_p"] ** 2 + out["chi_x"] ** 2) ** 0.5)


def test_partial_candidate_warns_on_stderr(bags_dir, capsys):
    """A 1.2 s candidate against a 2 s reference: indices over the overlap, a warning, exit 0."""
    assert run(["--reference", str(bags_dir / REF), "--candidate", str(bags_dir / "steps_big")]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "covers 60.0 %" in err[0]


def _one_line_error(argv: list[str], capsys) -> str:
    assert run(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert captured.out == "" and len(lines) == 1
    return lines[0]


def test_missing_path(bags_dir, tmp_path, capsys):
    """A path that does not exist is named in a one-line error."""
    line = _one_line_error(["--reference", str(tmp_path / "nope"), "--candidate", str(bags_dir / REF)], capsys)
    assert "nope: no such file or directory" in line


def test_directory_that_is_not_a_bag(bags_dir, tmp_path, capsys):
    """A directory without metadata.yaml is refused."""
    line = _one_line_error(["--reference", str(bags_dir / REF), "--candidate", str(tmp_path)], capsys)
    assert "not a rosbag2 bag" in line


def test_bag_without_output_topics(bags_dir, tmp_path, capsys):
    """A bag with duty cycles but no /epc/x_pst is refused naming the topic."""
    with BagWriter(tmp_path / "duty_only") as w:
        w.write(topics.DUTY["sl"], 0, 1.0)
        w.write(topics.P_CH, 0, 1e5)
    line = _one_line_error(["--reference", str(bags_dir / REF), "--candidate", str(tmp_path / "duty_only")], capsys)
    assert "/epc/x_pst" in line


def test_bag_without_duty_messages(bags_dir, tmp_path, capsys):
    """A bag without duty-cycle messages cannot be aligned."""
    with BagWriter(tmp_path / "no_duty") as w:
        for k in range(3):
            w.write(topics.P_CH, k * 1000, 1e5)
            w.write(topics.X_PST, k * 1000, 0.0)
    line = _one_line_error(["--reference", str(tmp_path / "no_duty"), "--candidate", str(bags_dir / REF)], capsys)
    assert "no duty-cycle messages" in line


def test_no_overlap(bags_dir, tmp_path, capsys):
    """A candidate whose samples all lie after the reference's span is refused."""
    csv = tmp_path / "late.csv"
    csv.write_text("t,p_ch,x_pst\n5.0,1e5,0\n6.0,1e5,0\n")
    line = _one_line_error(["--reference", str(bags_dir / REF), "--candidate", str(csv)], capsys)
    assert "no overlap" in line


def test_console_script_exit_status(tmp_path):
    """The installed epc-eval exits 2 with one stderr line for a missing reference."""
    env = {**os.environ, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_DOMAIN_ID": "83"}
    exe = os.path.join(os.path.dirname(sys.executable), "epc-eval")
    proc = subprocess.run([exe, "--reference", str(tmp_path / "a"), "--candidate", str(tmp_path / "b")],
                          capture_output=True, text=True, env=env, timeout=60)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1


def test_fault_events_recorded_in_a_bag_are_printed(tmp_path, capsys):
    """A bag with /epc/fault_events: after the indices one line per event, in order (not with --json)."""
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
    from rclpy.serialization import serialize_message

    bag = tmp_path / "events"
    with BagWriter(bag) as w:
        w.add_topic(topics.FAULT_EVENTS, topics.DIAGNOSTIC_STATUS)
        for k in range(3):
            w.write(topics.DUTY["sl"], k * 1_000_000, 0.5)
            w.write(topics.P_CH, k * 1_000_000, 1e5 + k)
            w.write(topics.X_PST, k * 1_000_000, 1e-3)
        for state, t in (("active", "0.001000000"), ("cleared", "0.002000000")):
            values = [KeyValue(key=k, value=v) for k, v in (("id", "x_drop"), ("state", state), ("t_command", t),
                                                            ("t_step", t))]
            w.write_raw(topics.FAULT_EVENTS, 2_000_000, serialize_message(DiagnosticStatus(values=values)))
    assert run(["--reference", str(bag), "--candidate", str(bag)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[1:] == [f"{role} fault event x_drop: {state} at {t} s (commanded {t} s)"
                         for role in ("reference", "candidate")
                         for state, t in (("active", "0.001000000"), ("cleared", "0.002000000"))]
    assert run(["--reference", str(bag), "--candidate", str(bag), "--json"]) == 0
    assert len(capsys.readouterr().out.strip().splitlines()) == 1
