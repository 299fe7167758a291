"""epc-faults: a tiny campaign's rows make physical sense, a rerun resumes, the engine gives the
same rows as in-process, bad grids are one line and exit 2."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest
import yaml

from epc_ros.campaign import load_spec, parse_spec, run_campaign
from epc_ros.campaign.run import evaluate_group
from epc_ros.cli.faults import run as faults_run

TINY = {
    "model": "M1", "duration": 0.7, "profiles": 1, "seed": 11,
    "operating_points": {"p_sup": [6e5, 1e6], "U_sup": 24},
    "ecu": {"timeout_reaction": "exhaust"},
    "faults": [
        {"kind": "dropout", "target": "x_pst", "at": 0.3},
        {"kind": "bias", "target": "x_pst", "bias": [0.05, 1e-4], "at": 0.3},
        {"kind": "supply_lost", "at": 0.3},
        {"kind": "setpoint_loss", "at": 0.3},
    ],
}


@pytest.fixture(scope="module")
def tiny_rows():
    spec = parse_spec(TINY)
    res = run_campaign(spec)
    assert res.computed == len(spec) == 12 and res.failed == 0
    return {(r["p_sup"], r["kind"], r["severity"]): r for r in res.rows}


@pytest.mark.parametrize("p_sup", [6e5, 1e6])
def test_the_rows_make_physical_sense(tiny_rows, p_sup):
    row = {(k, s): r for (p, k, s), r in tiny_rows.items() if p == p_sup}
    nominal = row[("none", "")]
    assert (nominal["injected"], nominal["manifested"], nominal["detected"], nominal["max_error"]) == (0, 0, 0, 0.0)
    # a position sensor that stops: P0805-31 50 ms after the last sample (one step before the fault),
    # the valves closed at once
    drop = row[("dropout", "")]
    assert drop["injected"] and drop["code"] == "P0805-31"
    assert 0.049 - 1e-9 <= drop["detection_latency"] <= 0.05 + 1e-9 and drop["reaction_time"] == 0.0
    # 50 mm of bias is out of range: P0806-29 after four samples (three steps), valves closed
    big = row[("bias", "bias=0.05")]
    assert big["code"] == "P0806-29" and math.isclose(big["detection_latency"], 0.003, abs_tol=1e-9)
    assert big["reaction_time"] == 0.0 and big["safe_state"] == 1
    # 0.1 mm of bias moves the piston by at most that: neither manifested nor detected
    small = row[("bias", "bias=0.0001")]
    assert small["injected"] and not small["manifested"] and not small["detected"]
    assert small["max_error"] < 0.2e-3
    # a vented supply: no monitor for it yet (nothing raised), but it manifests against the nominal run
    lost = row[("supply_lost", "")]
    assert lost["injected"] and not lost["detected"] and math.isnan(lost["ftti_margin"])
    # the set-point stream stops: U0101-87 within the timeout of the last set-point, exhaust at once
    loss = row[("setpoint_loss", "")]
    assert loss["code"] == "U0101-87" and 0.02 < loss["detection_latency"] <= 0.031 + 1e-9
    assert loss["reaction_time"] == 0.0


def test_manifestation_and_the_ftti_follow_the_position_error(tiny_rows):
    for r in tiny_rows.values():
        if r["kind"] == "none":
            continue
        assert r["manifested"] == (r["t_manifest"] == r["t_manifest"])  # a time exactly when manifested
        if r["max_error"] > 1e-3:
            assert r["manifested"] and r["t_error"] >= r["t_manifest"] >= r["t_fault"]
        if r["detected"]:
            assert (math.isinf(r["ftti_margin"])) == (r["max_error"] <= 1e-3)


def write(tmp_path: Path, doc) -> Path:
    path = tmp_path / "grid.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def read_rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_a_rerun_resumes_and_computes_only_the_missing_rows(tmp_path, capsys):
    grid = write(tmp_path, {**TINY, "operating_points": {"p_sup": 8e5}})
    out = tmp_path / "rows.csv"
    spec = load_spec(grid)
    full = run_campaign(spec, out=out)
    assert full.computed == 6
    lines = out.read_text().splitlines()
    out.write_text("\n".join(lines[:1] + lines[1:3] + lines[5:]) + "\n")  # two rows lost
    again = run_campaign(spec, out=out)
    assert (again.computed, again.resumed) == (2, 4)
    assert out.read_text().splitlines() == lines
    assert faults_run([str(grid), "--out", str(out)]) == 0  # everything there: no cluster, the report only
    assert "6 scenarios (0 computed, 6 from an earlier run)" in capsys.readouterr().out
    report = out.with_suffix(".md").read_text()
    assert "| dropout | 1 | 0 | - | 1 |" in report  # the valves closed at a hold: the piston stays and "0 of 1 nominal runs raised a code" in report


def test_the_cli_on_one_worker_gives_the_in_process_rows(tmp_path, png_size):
    grid = write(tmp_path, {**TINY, "operating_points": {"T_amb": [263.0, 313.0]}, "faults": TINY["faults"][:2]})
    out = tmp_path / "rows.csv"
    assert faults_run([str(grid), "--out", str(out), "--workers", "1"]) == 0
    spec = load_spec(grid)
    here = [r for g in spec.groups() for _, r in evaluate_group(spec, (g, tuple(range(1 + len(spec.faults)))))]
    rows = read_rows(out)
    assert [r["scenario"] for r in rows] == [str(k) for k in range(len(spec))]
    assert [(r["kind"], r["code"], r["t_detect"]) for r in rows] == [
        (r["kind"], r["code"], repr(r["t_detect"])) for r in here]
    assert png_size(out.with_suffix(".png"))[0] > 0


@pytest.mark.parametrize("change, field", [
    ({"faults": [{"kind": "stuck_closed", "target": "xx", "at": 0.3}]}, "target"),
    ({"faults": [{"kind": "area_factor", "target": "sl", "factor": 2.0, "at": 0.3}]}, "factor"),
    ({"faults": [{"kind": "melted", "target": "sl", "at": 0.3}]}, "kind"),
    ({"faults": [{"kind": "leak", "target": "chamber", "area": 1e-6}]}, "at"),
    ({"faults": [{"kind": "leak", "area": 1e-6, "at": 9.0}]}, "at"),
    ({"operating_points": {"p_sup": [6e5, -1.0]}}, "p_sup"),
    ({"operating_points": {"Q_sup": 1.0}}, "Q_sup"),
    ({"profiles": 0}, "profiles"),
    ({"model": "M9"}, "model"),
    ({"ecu": {"timeout_reaction": "panic"}}, "timeout_reaction"),
    ({"colour": "red"}, "colour"),
])
def test_a_bad_grid_is_one_line_naming_the_field_and_exit_2(tmp_path, capsys, change, field):
    grid = write(tmp_path, {**TINY, **change})
    out = tmp_path / "rows.csv"
    assert faults_run([str(grid), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("epc-faults: error: ") and field in err, err
    assert not out.exists()


def test_an_out_of_another_campaign_is_refused(tmp_path, capsys):
    out = tmp_path / "rows.csv"
    small = {**TINY, "operating_points": {"p_sup": 8e5}, "faults": []}
    run_campaign(parse_spec(small), out=out)
    before = out.read_text()
    assert faults_run([str(write(tmp_path, {**small, "seed": 12})), "--out", str(out)]) == 2
    assert "different sweep" in capsys.readouterr().err and out.read_text() == before


def test_ctrl_c_while_the_cluster_starts_is_one_line_and_exit_130(tmp_path, monkeypatch, capsys):
    """A Ctrl-C while the embedded cluster starts (its KeyboardInterrupt swallowed there, as
    Python does inside some callbacks): 'interrupted', exit 130, nothing written."""
    import contextlib
    import os
    import signal
    import time

    import epc_ros.cli.engine as engine_cli

    @contextlib.contextmanager
    def starting_cluster(*_args, **_kwargs):
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.5)  # the handler runs here
        except KeyboardInterrupt:
            pass
        yield None

    monkeypatch.setattr(engine_cli, "local_client", starting_cluster)
    out = tmp_path / "rows.csv"
    assert faults_run([str(write(tmp_path, TINY)), "--out", str(out)]) == 130
    assert capsys.readouterr().err == "epc-faults: interrupted\n"
    assert not out.exists() and not out.with_name("rows.csv.sweep.json").exists()
