"""evaluation/recording.py: the plant's conditions, a recording's score and its JSON report (no ROS)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from epc_ros import topics
from epc_ros.evaluation.recording import plant_conditions, score_recording, write_report
from epc_ros.faults import load_scenario
from epc_ros.faults.run import FAULTS_KEY, recorded_scenario
from epc_ros.io.bag_writer import BagWriter
from epc_ros.models.parameters import Parameters, load_parameter_file, symbols

ROOT = Path(__file__).resolve().parents[2]
CALIBRATED = ROOT / "bags" / "calibration" / "M1_calibrated.yaml"
FAULTS = ROOT / "launch_scripts" / "faults" / "supply_valve_stuck.yaml"


def test_conditions_read_the_plants_files_and_encode_every_value():
    """model and disturbances as custom_data strings, the parameter file's overrides from the
    file, the faults file's scenario as one JSON line; empty values left out."""
    out, problems = plant_conditions({"model": "M1", "p_sup": 9.5e5, "T_amb": 293, "model_params_file": str(CALIBRATED),
                                      "faults_file": str(FAULTS), "p_amb": ""})
    assert problems == []
    assert out["model"] == "M1" and out["p_sup"] == "950000.0" and out["T_amb"] == "293.0" and "p_amb" not in out
    overrides = {k: v for k, v in load_parameter_file(CALIBRATED).items() if k in symbols(Parameters)}
    assert overrides and all(out[k] == repr(float(v)) for k, v in overrides.items())
    assert recorded_scenario(out).as_dict() == load_scenario(FAULTS).as_dict()
    assert "model_params_file" not in out and "faults_file" not in out


def test_a_file_that_cannot_be_read_is_a_line_and_left_out(tmp_path):
    """A missing parameter file and a bad scenario: one line each, the rest still encoded."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("faults:\n  - {id: x, kind: nope, target: sl}\n")
    out, problems = plant_conditions({"model": "M0", "model_params_file": str(tmp_path / "none.yaml"),
                                      "faults_file": str(bad)})
    assert out == {"model": "M0"} and FAULTS_KEY not in out
    assert len(problems) == 2 and "bad.yaml" in problems[0] and "none.yaml" in problems[1]


def recording(path: Path, x_offset: float = 0.0) -> dict[str, int]:
    """A small recording: duty, p_ch, x_pst every 1 ms, x_ref every 2 ms; its counts."""
    with BagWriter(path) as w:
        for k in range(20):
            t = k * 1_000_000
            w.write(topics.DUTY["sl"], t, 0.5)
            w.write(topics.P_CH, t, 1e5 + 1e3 * k)
            w.write(topics.X_PST, t, 1e-3 + x_offset)
            if k % 2 == 0:
                w.write(topics.X_REF, t, 1e-3)
    return {topics.DUTY["sl"]: 20, topics.P_CH: 20, topics.X_PST: 20, topics.X_REF: 10}


def test_score_and_report(tmp_path):
    """Against itself chi = 0; x_pst 0.1 mm off its set-point: tracking RMS and max 0.1 mm; the
    report holds each part; a reference that cannot be read is the report's error, not a raise."""
    ref, cand = tmp_path / "ref", tmp_path / "cand"
    recording(ref)
    counts = recording(cand, x_offset=1e-4)
    score = score_recording(cand, ref, counts)
    assert score.deviation is not None and score.deviation.chi_p == 0.0 and score.deviation.chi_x > 0.0
    assert score.tracking is not None and score.tracking.n == 20
    assert score.tracking.rms_error == pytest.approx(1e-4) and score.tracking.max_error == pytest.approx(1e-4)
    assert score.fault_events == () and score.deviation_error is None
    report = tmp_path / "out" / "cand.json"
    report.parent.mkdir()
    write_report(report, cand, counts, {"model": "M1"}, ref, score)
    doc = json.loads(report.read_text())
    assert doc["messages"] == counts and doc["conditions"] == {"model": "M1"} and doc["fault_events"] == []
    assert doc["deviation"]["chi"] == score.deviation.chi and doc["tracking"]["n"] == 20
    assert doc["reference_bag"] == str(ref) and list(report.parent.iterdir()) == [report]  # no temporary left
    broken = score_recording(cand, tmp_path / "nothing", counts)
    assert broken.deviation is None and "nothing" in (broken.deviation_error or "")
    write_report(report, cand, counts, {}, tmp_path / "nothing", broken)
    assert "error" in json.loads(report.read_text()) and "deviation" not in json.loads(report.read_text())
