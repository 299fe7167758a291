"""epc-sim --faults and epc-closed-loop --faults, and the faulted loops behind them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from epc_ros.cli import closed_loop as closed_loop_cli
from epc_ros.cli import sim
from epc_ros.control import PositionController
from epc_ros.control.closed_loop import run_closed_loop
from epc_ros.control.profiles import step_5mm
from epc_ros.faults.run import simulate_faulted
from epc_ros.models import make_model
from epc_ros.simulation import DutySchedule, reference_clutch_cycle, simulate

ROOT = Path(__file__).resolve().parents[2]
DUTY = ROOT / "launch_scripts/manoeuvres/reference_clutch_cycle.csv"
FAULTS = ROOT / "launch_scripts/faults"


def _csv(path: Path) -> tuple[list[str], np.ndarray]:
    lines = path.read_text().splitlines()
    return lines[0].split(","), np.genfromtxt(lines[1:], delimiter=",")


def test_empty_scenario_steps_like_the_dense_simulation(model_name, scenario):
    """Without faults the grid-stepped run follows simulate() to the solver's tolerance."""
    sched = reference_clutch_cycle()
    ref = simulate(make_model(model_name), sched, 1.0)
    run = simulate_faulted(make_model(model_name), sched, scenario(), 1.0)
    assert np.array_equal(run.trace.p_ch, run.p_ch_true)
    np.testing.assert_allclose(run.p_ch_true, ref.p_ch, rtol=2e-3)
    np.testing.assert_allclose(run.x_pst_true, ref.x_pst, rtol=0, atol=2e-5)


def test_epc_sim_writes_published_and_true_outputs(tmp_path, capsys):
    """epc-sim --faults: header t,p_ch,x_pst,...,p_ch_true,x_pst_true; a dropout is nan in
    p_ch and not in p_ch_true; the events (not the arming) on stderr; reproducible."""
    out = tmp_path / "o.csv"
    args = ["--model", "M1", "--duty", str(DUTY), "--t-end", "1.0", "--faults", str(FAULTS / "all_kinds.yaml")]
    assert sim.run([*args, "--out", str(out)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert "epc-sim: fault p_drop (dropout p_ch) active at step t=0.700000 s (commanded 0.700000 s)" in err
    assert not any("armed" in line for line in err)
    header, data = _csv(out)
    assert header[:3] == ["t", "p_ch", "x_pst"] and header[-2:] == ["p_ch_true", "x_pst_true"]
    t = data[:, 0]
    dropped = (t >= 0.7 - 1e-9) & (t < 0.75 - 1e-9)
    assert np.all(np.isnan(data[dropped, 1])) and np.all(np.isfinite(data[:, -2]))
    assert np.all(np.isfinite(data[~dropped, 1]))
    again = tmp_path / "again.csv"
    assert sim.run([*args, "--out", str(again)]) == 0
    assert again.read_bytes() == out.read_bytes()


@pytest.mark.parametrize("text,expected", [
    ("faults:\n  - {id: a, kind: stuck_closed, target: zz, trigger: {at: 0}}\n", "target: 'zz' is no target"),
    ("faults:\n  - {id: a, kind: melt, target: sl, trigger: {at: 0}}\n", "kind: unknown kind 'melt'"),
    ("faults:\n  - {id: a, kind: leak, target: chamber, area: 1, trigger: {at: 0}}\n", "area=1 [m^2] is outside"),
    ("faults:\n  - {id: a, kind: leak, target: chamber, area: 1e-7, trigger: {at: -1}}\n", "is in the past"),
    ("faults:\n  - {id: a, kind: gain, target: x_pst, gain: 1, trigger: {at: 0}}\n"
     "  - {id: a, kind: gain, target: p_ch, gain: 1, trigger: {at: 0}}\n", "is already the id of faults[0]"),
])
@pytest.mark.parametrize("tool", ["sim", "closed_loop"])
def test_bad_scenario_one_line_exit_2_no_output(tmp_path, capsys, text, expected, tool):
    """A bad scenario file: exit 2, one stderr line naming the entry and field, no output file."""
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    out = tmp_path / "o.csv"
    if tool == "sim":
        status = sim.run(["--model", "M1", "--duty", str(DUTY), "--faults", str(bad), "--out", str(out)])
        prog = "epc-sim"
    else:
        status = closed_loop_cli.run(["--model", "M2", "--no-step", "--faults", str(bad), "--out", str(out)])
        prog = "epc-closed-loop"
    captured = capsys.readouterr()
    assert status == 2 and captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{prog}: error: {bad}: faults[") and expected in lines[0]
    assert not out.exists()


def test_closed_loop_with_an_empty_scenario_is_the_nominal_loop_bit_for_bit(scenario):
    """The fault stage without faults changes nothing in the offline loop."""
    prof = step_5mm()
    a = run_closed_loop(make_model("M1"), PositionController(), prof, 1.0)
    b = run_closed_loop(make_model("M1"), PositionController(), prof, 1.0, faults=scenario())
    for name in ("p_ch", "x_pst", "v_pst", "sigma_v", "duty"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert np.array_equal(b.x_meas, b.x_pst)


def test_closed_loop_controller_sees_the_stuck_sensor(scenario):
    """A position sensor stuck at 0.5 s: the controller gets the frozen value, the piston moves on."""
    sc = scenario({"id": "s", "kind": "stuck", "target": "x_pst", "trigger": {"at": 0.5}})
    res = run_closed_loop(make_model("M1"), PositionController(), step_5mm(), 1.0, faults=sc)
    k = 500
    assert np.all(res.x_meas[k:] == res.x_pst[k])
    assert np.ptp(res.x_pst[k:]) > 1e-4
    assert [(e.id, e.state, e.t_step) for e in res.events if e.state != "armed"] == [("s", "active", 0.5)]


def test_closed_loop_dropout_holds_the_last_sample(scenario):
    """A dropout of x_pst: the controller keeps the last published sample."""
    sc = scenario({"id": "d", "kind": "dropout", "target": "x_pst", "trigger": {"at": 0.45}, "duration": 0.02})
    res = run_closed_loop(make_model("M1"), PositionController(), step_5mm(), 0.6, faults=sc)
    assert np.all(res.x_meas[450:470] == res.x_pst[449])
    assert res.x_meas[470] == res.x_pst[470]


def test_closed_loop_physical_fault_changes_the_run(scenario):
    """A stuck-closed bl during the 5 mm step slows the stroke: a worse tracking error."""
    prof = step_5mm()
    nominal = run_closed_loop(make_model("M1"), PositionController(), prof, 1.0)
    sc = scenario({"id": "b", "kind": "stuck_closed", "target": "bl"}, {"id": "s", "kind": "stuck_closed",
                                                                       "target": "sl", "trigger": {"at": 0.45}})
    faulted = run_closed_loop(make_model("M1"), PositionController(), prof, 1.0, faults=sc)
    assert faulted.x_pst[-1] < nominal.x_pst[-1] - 1e-3


def test_epc_closed_loop_prints_the_events(tmp_path, capsys):
    """epc-closed-loop --faults prints the events; --out gets p_meas,x_meas."""
    out = tmp_path / "cl.csv"
    status = closed_loop_cli.run(["--model", "M1", "--no-step", "--t-end", "1.0", "--faults",
                                  str(FAULTS / "supply_valve_stuck.yaml"), "--out", str(out)])
    text = capsys.readouterr().out
    assert status == 0
    assert "fault bl_stuck (stuck_closed bl) active at step t=0.100000 s" in text
    assert "fault bl_stuck (stuck_closed bl) cleared at step t=0.200000 s" in text
    header, _ = _csv(out)
    assert header[-2:] == ["p_meas", "x_meas"]


def test_schedule_rows_between_grid_points_are_kept(scenario):
    """A duty row between two steps still switches there (the step is split)."""
    sched = DutySchedule.from_rows([(0.0, 0, 0, 0, 0), (0.0105, 1, 1, 0, 0), (0.05, 1, 1, 0, 0)])
    run = simulate_faulted(make_model("M1"), sched, scenario(), 0.05, dt_out=1e-3)
    ref = simulate(make_model("M1"), sched, 0.05)
    np.testing.assert_allclose(run.p_ch_true, ref.p_ch, rtol=1e-3)


def test_scheduled_commands_arm_and_clear_on_their_steps(tmp_path, capsys):
    """--command p_gone=on@0.4 and =off@0.5 on sensors.yaml's command-triggered dropout:
    p_ch is nan on exactly the steps 0.400 to 0.499."""
    out = tmp_path / "o.csv"
    assert sim.run(["--model", "M2", "--duty", str(DUTY), "--t-end", "0.6", "--faults", str(FAULTS / "sensors.yaml"),
                    "--command", "p_gone=on@0.4", "--command", "p_gone = off @ 0.5", "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "fault p_gone (dropout p_ch) active at step t=0.400000 s (commanded 0.400000 s)" in err
    _, data = _csv(out)
    k_nan = np.flatnonzero(np.isnan(data[:, 1]))
    assert k_nan.tolist() == list(range(400, 500))


def test_a_command_between_steps_acts_at_the_next_step(scenario):
    """A command at 0.1234 s on a 1 ms grid takes effect at the step 0.124 s; clearing a
    time-triggered fault early works the same way."""
    from epc_ros.faults import FaultedPlant
    from epc_ros.faults.scenario import Command
    sc = scenario({"id": "c", "kind": "stuck", "target": "x_pst", "trigger": {"on": "command"}},
                  {"id": "t", "kind": "gain", "target": "p_ch", "gain": 2.0, "trigger": {"at": 0.05}})
    plant = FaultedPlant(make_model("M1"), sc, 1e-3, commands=[Command(0.1234, "c", True), Command(0.2, "t", False)])
    events = []
    for k in range(300):
        if k:
            plant.advance_to(k * 1e-3, [1, 1, 0, 0])
        events += [(e.id, e.state, round(e.t_step, 9), e.t_command) for e in plant.begin_step(k * 1e-3)
                   if e.state != "armed"]
    assert events == [("t", "active", 0.05, 0.05), ("c", "active", 0.124, 0.1234), ("t", "cleared", 0.2, 0.2)]


@pytest.mark.parametrize("argv,expected", [
    (["--command", "p_gone=on@0.4"], "--command needs --faults"),
    (["--faults", str(FAULTS / "sensors.yaml"), "--command", "nope=on@0.4"], "unknown fault id 'nope'"),
    (["--faults", str(FAULTS / "sensors.yaml"), "--command", "p_gone=maybe@0.4"], "expected ID=on@SECONDS"),
    (["--faults", str(FAULTS / "sensors.yaml"), "--command", "p_gone=on@soon"], "'soon' is not a number"),
    (["--faults", str(FAULTS / "sensors.yaml"), "--command", "p_gone=on@-1"], "t=-1.0 s is outside [0, 3600] s"),
])
def test_bad_commands_one_line_exit_2(tmp_path, capsys, argv, expected):
    """A bad --command: one stderr line, exit 2, no output file."""
    out = tmp_path / "o.csv"
    assert sim.run(["--model", "M1", "--duty", str(DUTY), *argv, "--out", str(out)]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("epc-sim: error: ") and expected in lines[0]
    assert not out.exists()


def test_a_faulted_bag_says_which_faults_it_had(tmp_path, capsys):
    """A faulted run written as a bag carries its scenario in custom_data; epc-eval lists it."""
    from epc_ros.cli import eval as eval_cli
    from epc_ros.faults import load_scenario
    from epc_ros.faults.run import recorded_scenario
    from epc_ros.io.bag_read import read_custom_data
    from epc_ros.io.trace_bag import write_trace_bag
    sc = load_scenario(FAULTS / "supply_valve_stuck.yaml")
    run = simulate_faulted(make_model("M1"), reference_clutch_cycle(), sc, 0.5)
    bag = write_trace_bag(tmp_path / "faulted", run.trace)
    again = recorded_scenario(read_custom_data(bag))
    assert again is not None and again.faults == sc.faults
    nominal = write_trace_bag(tmp_path / "nominal", simulate(make_model("M1"), reference_clutch_cycle(), 0.5))
    assert eval_cli.run(["--reference", str(nominal), "--candidate", str(bag)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1:] == ["candidate fault bl_stuck: stuck_closed bl at 0.1 s for 0.1 s"]
