"""Node start-up: bad arguments, parameter files and parameters end in one line on stderr
and exit 2 (issue 13), in-process through ``nodes.process.start`` and as real processes; a node
whose fully qualified name is already on the graph refuses to run."""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest
import rclpy
from rclpy.context import Context
from std_msgs.msg import Float64

from epc_ros import topics
from epc_ros.nodes.controller import ControllerNode
from epc_ros.nodes.evaluator import EvaluatorNode
from epc_ros.nodes.plant import PlantNode
from epc_ros.nodes.process import UNIQUE_NAME_WINDOW, start
from epc_ros.nodes.replay import ReplayNode
from epc_ros.oneline import MAX_MESSAGE

NODES = {"plant": PlantNode, "controller": ControllerNode, "evaluator": EvaluatorNode, "replay": ReplayNode}


@pytest.fixture
def files(tmp_path, duty_csv, monkeypatch):
    """Bad parameter files beside a good duty CSV; the cwd is tmp_path (default bag names land there)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "binary.yaml").write_bytes(b"\x00\x01\x7fELF\xff\xfe" * 20)
    (tmp_path / "malformed.yaml").write_text("epc_plant:\n  ros__parameters:\n    model: [M0\n")
    (tmp_path / "a_file").write_text("not a directory\n")
    return {"duty": str(duty_csv), "dir": tmp_path}


def start_status(capfd, node: str, ros_args: list[str]) -> tuple[int | None, list[str]]:
    """Start ``node`` in-process with ``ros_args``: (2 and the stderr lines) or (None, [])
    for a node that came up (then destroyed)."""
    context = Context()
    built = start([NODES[node]], [node, "--ros-args", *ros_args], node, context=context)
    if isinstance(built, int):
        return built, [line for line in capfd.readouterr().err.splitlines() if line.strip()]
    for n in built:
        n.destroy_node()
    context.try_shutdown()
    return None, []


def required(node: str, files: dict) -> list[str]:
    """What ``node`` needs to start at all."""
    return {"replay": ["-p", f"file:={files['duty']}"],
            "evaluator": ["-p", f"bag:={files['dir'] / 'bag'}"]}.get(node, [])


BAD_ARGS = {
    "missing params file": ["--params-file", "/nonexistent/epc_params.yaml"],
    "malformed params file": ["--params-file", "malformed.yaml"],
    "binary params file": ["--params-file", "binary.yaml"],
    "trailing -p": ["-p"],
    "trailing -r": ["-r"],
    "unknown flag": ["--no-such-flag"],
    "bad remap": ["-r", "no_separator"],
    "bad namespace": ["-r", "__ns:=not/absolute"],
    "bad node name": ["-r", "__node:=9lives"],
    "unparsable value": ["-p", "x:={["],
    "bad QoS override": ["-p", "qos_overrides./epc/x_ref.publisher.reliability:=sometimes",
                         "-p", "qos_overrides./epc/x_ref.subscription.reliability:=sometimes",
                         "-p", "qos_overrides./epc/duty/sl.publisher.reliability:=sometimes",
                         "-p", "qos_overrides./epc/duty/sl.subscription.reliability:=sometimes"],
    "untyped QoS override": ["-p", "qos_overrides./epc/x_pst.publisher.depth:=[]",
                             "-p", "qos_overrides./epc/x_pst.subscription.depth:=[]",
                             "-p", "qos_overrides./epc/duty/sl.publisher.reliability:=[]",
                             "-p", "qos_overrides./epc/duty/sl.subscription.reliability:=[]"],
    "QoS depth beyond a C int": ["-p", "qos_overrides./epc/x_pst.publisher.depth:=4294967296",
                                 "-p", "qos_overrides./epc/x_pst.subscription.depth:=4294967296",
                                 "-p", "qos_overrides./epc/duty/sl.publisher.depth:=-4294967296",
                                 "-p", "qos_overrides./epc/duty/sl.subscription.depth:=4294967296"],
    "negative QoS depth": ["-p", "qos_overrides./epc/x_pst.publisher.depth:=-1",
                           "-p", "qos_overrides./epc/x_pst.subscription.depth:=-1",
                           "-p", "qos_overrides./epc/duty/sl.publisher.depth:=-1",
                           "-p", "qos_overrides./epc/duty/sl.subscription.depth:=-1"],
}


@pytest.mark.parametrize("node", NODES)
@pytest.mark.parametrize("case", BAD_ARGS)
def test_bad_ros_args_give_one_line_and_exit_2(capfd, files, node, case):
    """Each node: a bad --ros-args item is one line naming it on stderr, exit 2."""
    status, lines = start_status(capfd, node, [*required(node, files), *BAD_ARGS[case]])
    assert status == 2 and len(lines) == 1, lines
    assert lines[0].startswith(f"{node}: error: ") and "Traceback" not in lines[0]


BAD_PARAMETERS = {
    "plant": [("rate_hz:=1e7", "rate_hz"), ("rate_hz:=1000", "rate_hz"), ("t_end:=-1.0", "t_end"),
              ("real_time_factor:=0.0", "real_time_factor"), ("lockstep_timeout:=-1.0", "lockstep_timeout"),
              ("lockstep_inputs:=[]", "lockstep_inputs"), ("lockstep_inputs:=[sl,valve9]", "valve9"),
              ("model:=M7", "model"), ("p_sup:=-1.0", "p_sup"), ("T_amb:=.nan", "T_amb"),
              ("model_params_file:=/nonexistent.yaml", "nonexistent"), ("model_params_file:=binary.yaml", "binary"),
              ("max_solver_steps:=0", "max_solver_steps"), ("p_sup:=9.0e4", "p_sup")],
    "controller": [("lambda_c:=0.0", "lambda_c"), ("pole_shape:=square", "pole_shape"), ("force_order:=3", "force_order"),
                   ("e_hold_exit:=1.0e-5", "e_hold_exit"), ("rate_hz:=-5.0", "rate_hz"),
                   ("republish_period:=.inf", "republish_period")],
    "evaluator": [("topics:=[]", "topics"), ("topics:=[/epc/nothing]", "/epc/nothing"),
                  ("stamp_inputs:=sometimes", "stamp_inputs"), ("duration:=-2.0", "duration"),
                  ("bag:=/proc/epc_bag", "bag"), ("bag:=a_file", "a_file"), ("bag:=''", "bag")],
    "replay": [("file:=/nonexistent/duty.csv", "nonexistent"), ("file:=binary.yaml", "binary"),
               ("file:=''", "file"), ("rate:=0.0", "rate"), ("topics:=[]", "topics"), ("clock_hz:=0.0", "clock_hz")],
}


@pytest.mark.parametrize("node,assignment,named",
                         [(n, a, w) for n, cases in BAD_PARAMETERS.items() for a, w in cases])
def test_bad_parameters_give_one_line_naming_them(capfd, files, node, assignment, named):
    """An impossible, mistyped or missing parameter (or file it names) is one line naming it, exit 2."""
    status, lines = start_status(capfd, node, [*required(node, files), "-p", assignment])
    assert status == 2 and len(lines) == 1, lines
    assert named in lines[0] and lines[0].startswith(f"{node}: error: "), lines


def test_an_error_quoting_a_long_input_is_cut_as_the_tools_cut_it(capfd, files):
    """A 3000-character file name quoted in its error: one line, cut to MAX_MESSAGE characters as
    every tool's (``epc_ros.oneline``), still naming the parameter."""
    status, lines = start_status(capfd, "replay", ["-p", f"file:=/nonexistent/{'d/' * 1500}x.csv"])
    assert status == 2 and len(lines) == 1, lines
    message = lines[0].removeprefix("replay: error: ")
    assert message.startswith("file='/nonexistent/d/") and message.endswith("...") and len(message) == MAX_MESSAGE


@pytest.mark.parametrize("node", NODES)
def test_nodes_start_with_their_defaults(capfd, files, node):
    """The counter-check: the same path starts each node with good arguments."""
    assert start_status(capfd, node, required(node, files)) == (None, [])


def test_process_exit_status_and_stderr(graph, tmp_path):
    """As a process (`python -m epc_ros.nodes.plant`): exit 2, one line on stderr, no traceback."""
    bad = tmp_path / "binary.yaml"
    bad.write_bytes(os.urandom(256))
    for args in (["--params-file", str(bad)], ["-p", "rate_hz:=0.0"]):
        res = subprocess.run([sys.executable, "-m", "epc_ros.nodes.plant", "--ros-args", *args], env=graph.env,
                             capture_output=True, text=True, timeout=60)
        lines = res.stderr.strip().splitlines()
        assert res.returncode == 2 and len(lines) == 1 and "Traceback" not in res.stderr, res.stderr


def test_second_node_of_the_same_name_refuses_to_start(graph):
    """A plant started while another /epc_plant runs: exit 2, one error line naming it; the first runs on."""
    probe = graph.probe(record=[topics.X_PST])
    params = {"model": "M1", "rate_hz": 50.0}
    first = graph.spawn("plant", params)
    assert graph.wait_for(lambda: probe.count(topics.X_PST) > 0, timeout=60)
    time.sleep(UNIQUE_NAME_WINDOW)  # the first is past its own start-up check
    second = graph.spawn("plant", params)
    try:
        out, _ = second.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        second.kill()
        raise AssertionError("the second /epc_plant did not refuse to start") from None
    errors = [line for line in out.splitlines() if ": error: " in line]
    assert second.returncode == 2 and "Traceback" not in out, out
    assert len(errors) == 1 and errors[0].startswith("plant: error: another node named /epc_plant is on the graph"), out
    n = probe.count(topics.X_PST)
    assert first.poll() is None and graph.wait_for(lambda: probe.count(topics.X_PST) > n + 10, timeout=10)
    third = graph.spawn("plant", params, extra_args=["-r", "__node:=epc_plant_2"])  # the counter-check
    assert graph.wait_for(lambda: "/epc_plant_2" in probe.get_fully_qualified_node_names(), timeout=60)
    assert not graph.wait_for(lambda: third.poll() is not None, timeout=UNIQUE_NAME_WINDOW + 1.0)


# ------------------------------------------------------------------ bounded start (issue 20)
def error_lines(text: str) -> list[str]:
    """The rclpy ERROR lines of a node's output."""
    return [line for line in text.splitlines() if line.startswith("[ERROR]")]


def test_plant_names_its_readers_while_waiting_and_exits_3_after_start_timeout(graph):
    """A plant wanting 2 readers of the piston position, with only the probe there: every 5 s a
    line "1 of 2 readers matched (/epc/x_pst: 1 matched, on the graph: /epc_probe; ...)", after
    start_timeout one error line naming the same, exit status 3; it never stepped."""
    probe = graph.probe(record=[topics.X_PST])
    t0 = time.monotonic()
    plant = graph.spawn("plant", {"model": "M1", "wait_for_subscribers": 2, "start_timeout": 7.0})
    out, _ = plant.communicate(timeout=60)
    waited = time.monotonic() - t0
    missing = ("piston position: 1 of 2 readers matched (/epc/x_pst: 1 matched, on the graph: /epc_probe; "
               "/epc/joint_states: 0 matched, on the graph: none)")
    assert plant.returncode == 3 and "Traceback" not in out, out
    assert [line for line in out.splitlines() if "waiting 5 s to start" in line and missing in line], out
    errors = error_lines(out)
    assert len(errors) == 1 and "start condition not met within start_timeout=7 s" in errors[0], out
    assert missing in errors[0], out
    assert 7.0 <= waited < 30.0 and probe.count(topics.X_PST) == 0


def test_plant_starts_once_its_late_reader_has_matched(graph, capfd, monkeypatch):
    """The counter-check, in-process: the plant waits (what it waits for is named) until a
    second reader joins, then logs both readers and steps; no timeout, exit status 0."""
    monkeypatch.setattr("epc_ros.nodes._startwait.LOG_PERIOD", 0.5)
    probe = graph.probe(record=[topics.X_PST])
    plant = graph.add(PlantNode, model="M1", clock_mode="sim", t_end=0.5, wait_for_subscribers=2, start_timeout=30.0)
    time.sleep(2.0)
    missing = ("piston position: 1 of 2 readers matched (/epc/x_pst: 1 matched, on the graph: /epc_probe; "
               "/epc/joint_states: 0 matched, on the graph: none)")
    assert plant.state == "waiting" and plant.start_missing() == [missing]
    graph.probe(name="late_reader", record=[topics.X_PST])
    assert graph.wait_for(lambda: probe.count(topics.X_PST) > 0, timeout=30)
    assert plant.start_missing() == [] and plant.exit_status == 0 and not plant.done
    err = capfd.readouterr().err
    assert missing in err, err
    assert "start condition met after" in err and "piston position read by /epc_probe, /late_reader" in err, err
    assert not error_lines(err), err


def test_lockstep_plant_names_the_inputs_without_publisher(graph, capfd):
    """Lockstep on sl, bl, se, be and x_ref with publishers on sl and be only: the plant gives
    up after start_timeout with one error line naming bl, se and x_ref; it never stepped."""
    source = rclpy.create_node("duty_source", context=graph.context)
    graph.executor.add_node(source)
    graph.nodes.append(source)
    for valve in ("sl", "be"):
        source.create_publisher(Float64, topics.DUTY[valve], 10)
    plant = graph.add(PlantNode, model="M1", clock_mode="sim", lockstep=True,
                      lockstep_inputs=["sl", "bl", "se", "be", "x_ref"], start_timeout=3.0)
    assert graph.wait_for(lambda: plant.done, timeout=20)
    missing = ["/epc/duty/bl: no publisher", "/epc/duty/se: no publisher", "/epc/x_ref: no publisher"]  # sorted
    assert plant.exit_status == 3 and plant.state == "waiting" and plant.start_missing() == missing
    errors = error_lines(capfd.readouterr().err)
    assert len(errors) == 1 and errors[0].endswith("start condition not met within start_timeout=3 s: "
                                                   + "; ".join(missing) + "; giving up"), errors
    assert plant.n_steps == 0


def test_replay_gives_up_after_start_timeout_naming_the_topics_without_readers(graph, duty_csv, capfd):
    """A timed replay of the four duty cycles and no plant reading them: after start_timeout one error line naming each duty topic with its 0 of 1 readers, nothing
    published, exit status 3."""
    replay = graph.add(ReplayNode, file=str(duty_csv), wait_for_subscribers=1, start_delay=0.0, start_timeout=2.0)
    assert graph.wait_for(lambda: replay.done, timeout=20)
    assert replay.exit_status == 3 and sum(replay.n_published.values()) == 0
    errors = error_lines(capfd.readouterr().err)
    assert len(errors) == 1 and "start_timeout=2 s" in errors[0], errors
    for valve in ("sl", "bl", "se", "be"):
        assert f"/epc/duty/{valve}: 0 of 1 readers matched (on the graph: none)" in errors[0], errors


def test_replay_waiting_for_the_plant_starts_after_its_first_step(graph, duty_csv):
    """wait_for_plant: with its readers there but no plant, the replay waits, naming the
    missing x_pst; once a plant steps, its first duty cycle reaches the probe after the
    plant's first x_pst (the order closed_loop.sh -w relies on)."""
    probe = graph.probe(record=[topics.X_PST, *topics.DUTY.values()])
    replay = graph.add(ReplayNode, file=str(duty_csv), wait_for_subscribers=1, wait_for_plant=True, start_delay=0.2)
    time.sleep(2.0)
    assert replay.start_missing() == ["/epc/x_pst: no message yet (the plant is not stepping; "
                                      "publishers on the graph: none)"]
    assert sum(replay.n_published.values()) == 0
    graph.add(PlantNode, model="M1", clock_mode="sim", t_end=2.0)
    assert graph.wait_for(lambda: probe.count(topics.DUTY["sl"]) > 0, timeout=30)
    t_x, _ = probe.series(topics.X_PST)
    t_sl, _ = probe.series(topics.DUTY["sl"])
    assert t_x.size > 0 and t_sl[0] > t_x[0], (t_x[:1], t_sl[:1])
    assert replay.start_missing() == [] and replay.exit_status == 0


def test_a_failed_start_reports_the_graph_and_each_output(graph):
    """EpcGraph.wait_started, as start_loop uses it: a plant that gives up (2 readers wanted, the
    probe alone there) fails the wait at once, with the readers seen and the plant's own error line."""
    probe = graph.probe(record=[topics.X_PST])
    plant = graph.spawn("plant", {"model": "M1", "wait_for_subscribers": 2, "start_timeout": 3.0})
    with pytest.raises(AssertionError) as failed:
        graph.wait_started(lambda: probe.count(topics.X_PST) > 0, {"plant": plant}, "no x_pst", [topics.X_PST],
                           timeout=60)
    text = str(failed.value)
    assert text.startswith("no x_pst: plant exited\n"), text
    assert "readers of /epc/x_pst: /epc_probe" in text and "--- plant (exit 3):" in text, text
    assert "start condition not met within start_timeout=3 s: piston position: 1 of 2 readers matched" in text, text
