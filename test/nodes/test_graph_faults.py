"""Fault scenarios on the graph (issue 22): the plant's ``faults_file``, ``faults.<id>.active``,
``/epc/fault_events``, the evaluator's bag (metadata, the events topic, samples at their steps
through a sensor dropout) and report.

Command-to-effect (wall clock): the wall time of the start of the plant step that applied a
``faults.<id>.active`` set minus the wall time of the parameter callback; the promise is the
next plant step (1 ms at 1 kHz).
"""

from __future__ import annotations

import json
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticStatus

from epc_ros import topics
from epc_ros.faults import Scenario, load_scenario
from epc_ros.faults.run import FAULTS_KEY, recorded_scenario, simulate_faulted
from epc_ros.io.bag_read import fault_events, read_bag
from epc_ros.io.trace_bag import trace_from_bag
from epc_ros.models import make_model
from epc_ros.nodes.evaluator import EvaluatorNode
from epc_ros.nodes.faults import QOS as EVENTS_QOS
from epc_ros.nodes.plant import PlantNode
from epc_ros.nodes.replay import ReplayNode
from epc_ros.simulation import reference_clutch_cycle

LOCKSTEP_SCENARIO = """\
faults:
  - {id: sl_closed, kind: stuck_closed, target: sl, trigger: {at: 0.2}}
  - {id: x_bias, kind: bias, target: x_pst, bias: 1.0e-3, trigger: {at: 0.3}, duration: 0.1}
"""
DROPOUT_SCENARIO = """\
faults:
  - {id: x_drop, kind: dropout, target: x_pst, trigger: {at: 0.1}, duration: 0.02}
"""
COMMAND_SCENARIO = """\
faults:
  - {id: x_bias, kind: bias, target: x_pst, bias: 0.01, trigger: {on: command}}
"""
N_COMMANDS = 20


class Events:
    """/epc/fault_events as received: the values of each DiagnosticStatus (and its level, name)."""

    def __init__(self, graph) -> None:
        self._lock = threading.Lock()
        self.items: list[dict[str, str]] = []
        node = graph.probe(name="fault_events_probe", record=())
        node.create_subscription(DiagnosticStatus, topics.local(topics.FAULT_EVENTS), self._on, EVENTS_QOS)

    def _on(self, msg: DiagnosticStatus) -> None:
        with self._lock:
            self.items.append({"name": msg.name, "level": msg.level[0], "message": msg.message,
                               **{kv.key: kv.value for kv in msg.values}})

    def all(self) -> list[dict[str, str]]:
        with self._lock:
            return list(self.items)


def scenario_file(tmp_path: Path, text: str) -> str:
    path = tmp_path / "faults.yaml"
    path.write_text(text)
    return str(path)


def test_lockstep_with_faults_equals_offline_and_the_bag_names_them(graph, tmp_path, duty_csv):
    """Lockstep plant with a scenario == simulate_faulted of the same file (the offline plant of
    epc-sim/epc-closed-loop --faults); the events carry the step they took effect; the
    evaluator's bag says which faults it had and holds the events as a topic (epc-eval prints
    both), its report has the events."""
    t_end, n = 0.7, 701
    faults = scenario_file(tmp_path, LOCKSTEP_SCENARIO)
    probe = graph.probe()
    events = Events(graph)
    bag = tmp_path / "run"
    evaluator = graph.add(EvaluatorNode, bag=str(bag), use_sim_time=True)
    plant = graph.add(PlantNode, model="M0", clock_mode="sim", lockstep=True, t_end=t_end, faults_file=faults,
                      wait_for_subscribers=3, start_delay=1.0)  # probe, evaluator, replay
    graph.add(ReplayNode, file=str(duty_csv), lockstep=True)
    assert graph.wait_for(lambda: probe.count(topics.X_PST) >= n, timeout=90), probe.count(topics.X_PST)
    assert graph.wait_for(lambda: evaluator.counts[topics.X_PST] == n, timeout=10), evaluator.counts
    _, p_ch, x_pst = probe.outputs(rate_hz=1000.0)
    run = simulate_faulted(make_model("M0"), reference_clutch_cycle(), load_scenario(faults), t_end, dt_out=1e-3)
    assert p_ch.size == run.trace.t.size == n
    np.testing.assert_array_equal(np.column_stack([p_ch, x_pst]), np.column_stack([run.trace.p_ch, run.trace.x_pst]))
    # the faults matter: a closed supply valve from 0.2 s, the published x_pst biased 0.3-0.4 s
    nominal = simulate_faulted(make_model("M0"), reference_clutch_cycle(), Scenario(), t_end, dt_out=1e-3)
    np.testing.assert_array_equal(p_ch[:201], nominal.trace.p_ch[:201])
    assert np.max(np.abs(p_ch[201:] - nominal.trace.p_ch[201:])) > 1e4
    np.testing.assert_allclose(x_pst[300:400] - run.x_pst_true[300:400], 1e-3, rtol=1e-9)
    np.testing.assert_array_equal(probe.array(topics.STATE)[:, 0], run.trace.states[:, 0])  # /epc/state is true
    # events: those of the offline run, in order, with their commanded and step times
    assert graph.wait_for(lambda: len(events.all()) == len(run.events), timeout=5), events.all()
    got = [(e["id"], e["state"], float(e["t_command"]), float(e["t_step"])) for e in events.all()]
    assert got == [(e.id, e.state, e.t_command, e.t_step) for e in run.events]
    assert ("sl_closed", "active", 0.2, 0.2) in got and ("x_bias", "cleared", 0.4, 0.4) in got
    first = events.all()[2]
    assert first["name"] == "epc_plant/fault/sl_closed" and first["level"] == 1 and first["kind"] == "stuck_closed"
    assert plant.faults.active_ids() == ("sl_closed",)
    # triggers are mirrored into the parameters
    assert graph.wait_for(lambda: plant.get_parameter("faults.sl_closed.active").value, timeout=2)
    assert not plant.get_parameter("faults.x_bias.active").value
    evaluator.finish()
    recorded = read_bag(bag)
    assert recorded_scenario(recorded.custom_data).as_dict() == load_scenario(faults).as_dict()
    report = json.loads(Path(f"{bag}.json").read_text())
    assert report["conditions"][FAULTS_KEY] == recorded.custom_data[FAULTS_KEY]
    assert [(e["id"], e["state"]) for e in report["fault_events"]] == [(e.id, e.state) for e in run.events]
    recorded_events = [(e["id"], e["state"], float(e["t_command"]), float(e["t_step"])) for e in fault_events(bag)]
    assert recorded_events == got and report["messages"][topics.FAULT_EVENTS] == len(got)
    # each event at the stamp of the step that published it (t_step; /clock = SIM_EPOCH + t)
    t_events = (recorded.times[topics.FAULT_EVENTS] - recorded.times[topics.STATE][0]) * 1e-9
    np.testing.assert_allclose(t_events, [e[3] for e in got], atol=1.5e-3)
    res = subprocess.run([sys.executable, "-m", "epc_ros.cli.eval", "--reference", str(bag), "--candidate", str(bag)],
                         env=graph.env, capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    assert "fault sl_closed: stuck_closed sl at 0.2 s" in res.stdout and "fault x_bias: bias x_pst" in res.stdout
    assert "candidate fault event sl_closed: active at 0.200000000 s (commanded 0.200000000 s)" in res.stdout


def test_a_sensor_dropout_leaves_every_recorded_sample_at_its_step(graph, tmp_path):
    """An x_pst dropout 0.1-0.12 s (no /epc/x_pst, no /epc/joint_states): the evaluator's bag
    has x_pst at its twin's header stamps, the gap where the steps were dropped, every x_pst
    the true position of its own step (ideal sensor), and the trace pairs them so."""
    faults = scenario_file(tmp_path, DROPOUT_SCENARIO)
    probe = graph.probe(record=(topics.JOINT_STATES,))
    bag = tmp_path / "dropout"
    evaluator = graph.add(EvaluatorNode, bag=str(bag), use_sim_time=True)
    plant = graph.add(PlantNode, model="M1", clock_mode="sim", real_time_factor=0.5, t_end=0.25, faults_file=faults,
                      wait_for_subscribers=2, start_delay=1.5)  # probe, evaluator
    assert graph.wait_matched(list(probe.duty_pubs.values()), 2)  # plant, evaluator
    probe.publish_duty(1.0, 0.0, 0.0, 0.0)  # filling: the piston moves through the dropout
    assert graph.wait_for(lambda: plant.loop is not None and not plant.loop.running, timeout=30), plant.n_steps
    n = plant.n_steps
    assert graph.wait_for(lambda: evaluator.counts[topics.STATE] == n, timeout=10), (evaluator.counts, n)
    evaluator.finish()
    rec = read_bag(bag)
    t_step, t_x = rec.times[topics.STATE], rec.times[topics.X_PST]
    assert np.array_equal(rec.times[topics.P_CH], t_step) and np.array_equal(t_x, rec.stamps[topics.JOINT_STATES])
    assert np.array_equal(rec.times[topics.JOINT_STATES], t_x)
    steps, x_steps = (np.round((t - plant._epoch_ns) * 1e-6).astype(int) for t in (t_step, t_x))  # [ms]
    in_gap = (steps >= 100) & (steps < 120)  # of the steps published (a starved plant skips some)
    assert in_gap.sum() > 10 and np.array_equal(np.setdiff1d(steps, x_steps), steps[in_gap])
    i_x = rec.custom_data["state_names"].split(",").index("x_pst")
    x_true = rec.values[topics.STATE][np.searchsorted(t_step, t_x), i_x]
    np.testing.assert_array_equal(rec.values[topics.X_PST], x_true)
    assert np.ptp(rec.values[topics.X_PST][x_steps >= 120][:20]) > 0  # it moves after the gap
    trace = trace_from_bag(bag, align="start")
    assert trace.t.size == n and trace.states.shape == (n, 3)
    kept = np.isin(t_step, t_x)
    np.testing.assert_array_equal(trace.x_pst[kept], trace.states[kept, i_x])
    assert [(e["id"], e["state"]) for e in fault_events(bag)] == [
        ("x_drop", "armed"), ("x_drop", "active"), ("x_drop", "cleared")]


@pytest.mark.realtime
def test_fault_parameter_takes_effect_at_the_next_wall_clock_step(graph, tmp_path):
    """On the wall clock each set of faults.x_bias.active is in effect at the next step: the
    event says the step (t_step), the published x_pst is biased from exactly that step's stamp
    on (cleared: from that step on unbiased), and the set-to-step wall time is printed."""
    faults = scenario_file(tmp_path, COMMAND_SCENARIO)
    probe = graph.probe(record=(topics.JOINT_STATES,))
    events = Events(graph)
    plant = graph.add(PlantNode, model="M1", faults_file=faults, wait_for_subscribers=1)
    assert graph.wait_for(lambda: probe.count(topics.JOINT_STATES) > 100, timeout=20)
    for i in range(N_COMMANDS):
        on = i % 2 == 0
        (res,) = graph.set_parameters("epc_plant", **{"faults.x_bias.active": on})
        assert res.successful, res.reason
        assert graph.wait_for(lambda i=i: len(events.all()) == 2 + i, timeout=5), events.all()
        e = events.all()[-1]
        assert e["state"] == ("active" if on else "cleared")
        t_command, t_step = float(e["t_command"]), float(e["t_step"])
        assert t_step > 0.0 and abs(t_step - t_command) < 0.05, e  # stamped on the plant's own clock
        stamp = plant._epoch_ns + round(t_step * 1000) * 1_000_000
        assert graph.wait_for(lambda stamp=stamp: probe.stamped(topics.JOINT_STATES)[0][-1] > stamp, timeout=5)
        stamps, x = probe.stamped(topics.JOINT_STATES)
        j = int(np.searchsorted(stamps, stamp))
        assert stamps[j] == stamp
        jump = x[j] - x[j - 1]  # the piston rests: the step is the bias alone
        assert abs(jump - (0.01 if on else -0.01)) < 1e-6, (i, jump)
        graph.wait_for(lambda: False, timeout=0.05)
    lat = np.array(plant.faults.latency) * 1e3
    assert lat.size == N_COMMANDS
    print(f"\ncommand-to-effect over {lat.size} sets [ms]: p50 {np.percentile(lat, 50):.3f} "
          f"p99 {np.percentile(lat, 99):.3f} max {lat.max():.3f}")
    late_max = plant.timing().late_max * 1e3  # the stepping loop's own worst lateness [ms]
    print(f"step lateness max {late_max:.3f} ms")
    assert np.percentile(lat, 50) < 1.5  # the next 1 ms step, with the stepping thread's wake-up
    # on a shared machine a step may start late, but the set waits for no later step than the next
    assert lat.max() < 1.0 + late_max + 1.0


def test_bad_faults_file_and_unknown_fault_parameters_are_refused(graph, tmp_path, diagnostics):
    """A bad faults_file: one line naming entry and field, exit 2; an unknown faults.<id>.active:
    exit 2 at start-up, refused at run time; a known one set true at start-up is in effect from
    step 0, and /diagnostics says so."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("faults:\n  - {id: leak, kind: leak, target: chamber, area: 1, trigger: {at: 0.1}}\n")
    good = scenario_file(tmp_path, COMMAND_SCENARIO)
    for args, named in ((["-p", f"faults_file:={bad}"], "faults[0] (id 'leak'): area=1"),
                        (["-p", f"faults_file:={tmp_path / 'none.yaml'}"], "none.yaml"),
                        (["-p", f"faults_file:={good}", "-p", "faults.x.active:=true"], "faults.x.active"),
                        (["-p", "faults.x_bias.active:=true"], "faults.x_bias.active")):
        res = subprocess.run([sys.executable, "-m", "epc_ros.nodes.plant", "--ros-args", *args], env=graph.env,
                             capture_output=True, text=True, timeout=60)
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 2 and len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
        assert named in lines[0], lines[0]
    events = Events(graph)
    plant = graph.add(PlantNode, model="M1", faults_file=good, **{"faults.x_bias.active": True})
    (res,) = graph.set_parameters("epc_plant", **{"faults.x.active": True})
    assert not res.successful
    (res,) = graph.set_parameters("epc_plant", **{"faults.x_bias.active": "yes"})
    assert not res.successful and "expected bool" in res.reason
    # a start-up override true of a known fault: in effect from step 0
    assert graph.wait_for(lambda: len(events.all()) == 2, timeout=10), events.all()
    assert [(e["state"], e["t_command"], e["t_step"]) for e in events.all()] == [
        ("armed", "0.000000000", "0.000000000"), ("active", "0.000000000", "0.000000000")]
    assert plant.faults.active_ids() == ("x_bias",) and plant.faults.latency == []
    assert graph.wait_for(lambda: any(diagnostics.values(s).get("faults active") == "x_bias"
                                      for _, s in diagnostics.of("/epc_plant: plant")), timeout=10)


def test_a_disturbance_change_keeps_the_faults_in_effect(graph, tmp_path):
    """p_sup set while a supply valve is stuck closed: the new model still has the valve closed
    (sl fully commanded, the chamber stays at ambient)."""
    faults = scenario_file(tmp_path, "faults:\n  - {id: sl_closed, kind: stuck_closed, target: sl, trigger: {at: 0.0}}\n")
    probe = graph.probe(record=(topics.P_CH,))
    plant = graph.add(PlantNode, model="M1", faults_file=faults)
    assert graph.wait_for(lambda: plant.faults.active_ids() == ("sl_closed",), timeout=20)
    assert graph.wait_matched(list(probe.duty_pubs.values()))
    probe.publish_duty(1.0, 0.0, 0.0, 0.0)
    (res,) = graph.set_parameters("epc_plant", p_sup=8.0e5)
    assert res.successful, res.reason
    assert graph.wait_for(lambda: plant.stepper.model.d.p_sup == 8.0e5, timeout=5)
    assert plant.stepper.model.faults.area_factor[0] == 0.0 and plant.faulted.base.d.p_sup == 8.0e5
    n = probe.count(topics.P_CH)
    assert graph.wait_for(lambda: probe.count(topics.P_CH) > n + 200, timeout=10)
    assert plant.u[0] == 1.0 and np.max(probe.array(topics.P_CH)) < 1.0e5 + 1.0  # nothing passed sl
