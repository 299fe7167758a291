"""Typed parameters and QoS overrides on the real graph (issue 14): the descriptors carry the
ranges the nodes enforce, out-of-range values set at run time through the parameter services
are refused with a reason and the old value kept, a QoS override lets a best-effort sensor match."""

from __future__ import annotations

import dataclasses
import math
import re
import sys
import time
from pathlib import Path

import pytest
from rclpy.node import Node
from rclpy.qos import ReliabilityPolicy, qos_profile_sensor_data
from std_msgs.msg import Float64

from epc_ros import topics
from epc_ros.control import ControllerParams
from epc_ros.ecu import EcuParams
from epc_ros.models.parameters import Disturbances
from epc_ros.nodes.config import RealtimeConfig
from epc_ros.nodes.controller import ControllerNode, ControllerNodeConfig
from epc_ros.nodes.evaluator import EvaluatorConfig
from epc_ros.nodes.plant import PlantConfig, PlantNode
from epc_ros.nodes.replay import ReplayConfig
from epc_ros.schema import table_row

QUIET_PLANT = {"model": "M1", "clock_mode": "sim", "lockstep": True}
"""A plant that waits for lockstep partners that never come: parameters served, no stepping load."""


def test_descriptors_carry_ranges_and_read_only_flags(graph):
    """What `ros2 param describe` shows: the physical range of p_sup, rate_hz's limits and
    read-only flag, the model's choices, the controller's gains as > 0."""
    graph.add(PlantNode, **QUIET_PLANT)
    graph.add(ControllerNode)
    d = graph.describe_parameters("epc_plant", "p_sup", "rate_hz", "lockstep_timeout", "model", "max_catch_up")
    (p_sup,) = d["p_sup"].floating_point_range
    assert (p_sup.from_value, p_sup.to_value) == (1e5, 2e6) and not d["p_sup"].read_only
    (rate,) = d["rate_hz"].floating_point_range
    assert (rate.from_value, rate.to_value) == (1.0, 1e4) and d["rate_hz"].read_only
    assert not d["lockstep_timeout"].read_only and d["lockstep_timeout"].floating_point_range[0].from_value == 1e-3
    assert d["model"].additional_constraints == "one of: M0, M1, M2" and d["model"].read_only
    assert d["max_catch_up"].integer_range[0].from_value == 1
    (lam,) = graph.describe_parameters("epc_controller", "lambda_c")["lambda_c"].floating_point_range
    assert 0.0 < lam.from_value < 1e-300 and lam.to_value == sys.float_info.max


@pytest.mark.parametrize("values,named", [
    ({"p_sup": 3.0e6}, "p_sup"),                 # above its physical range (ROS' range check)
    ({"p_sup": 1.0e5}, "p_sup"),                 # in range, but not above p_amb (the node's check)
    ({"p_amb": 1.0e4}, "p_amb"),
    ({"T_amb": math.nan}, "T_amb"),
    ({"U_sup": "high"}, "U_sup='high': expected double, got string"),  # wrong type
    ({"rate_hz": 500.0}, "rate_hz"),             # read-only
    ({"model": "M0"}, "model"),                  # read-only
    ({"lockstep_timeout": -1.0}, "lockstep_timeout"),
])
def test_out_of_range_values_at_run_time_are_refused(graph, values, named):
    """Through /epc_plant/set_parameters: refused, the reason names the parameter, nothing changes."""
    plant = graph.add(PlantNode, **QUIET_PLANT)
    before = {name: plant.get_parameter(name).value for name in values}
    d_before, config_before = plant.stepper.model.d, plant.config
    (res,) = graph.set_parameters("epc_plant", **values)
    assert not res.successful and named in res.reason, res.reason
    assert {name: plant.get_parameter(name).value for name in values} == before
    assert plant.stepper.model.d == d_before and plant.config == config_before


def test_valid_changes_at_run_time_are_applied(graph):
    """The counter-check: an in-range disturbance reaches the model, a timeout the config,
    a controller gain a rebuilt controller; an impossible gain is refused."""
    plant = graph.add(PlantNode, **QUIET_PLANT)
    ctrl = graph.add(ControllerNode)
    (res,) = graph.set_parameters("epc_plant", p_sup=8.0e5)
    assert res.successful and plant.stepper.model.d.p_sup == 8.0e5 and plant.conditions["p_sup"] == "800000.0"
    (res,) = graph.set_parameters("epc_plant", lockstep_timeout=2.5)
    assert res.successful and plant.config.lockstep_timeout == 2.5
    (res,) = graph.set_parameters("epc_controller", lambda_c=0.0)
    assert not res.successful and "lambda_c" in res.reason
    old = ctrl.controller
    lam = ctrl.params.lambda_c * 2.0
    (res,) = graph.set_parameters("epc_controller", lambda_c=lam)
    assert res.successful and ctrl.params.lambda_c == lam and ctrl.controller is not old


def test_qos_override_decides_whether_a_best_effort_sensor_matches(graph):
    """A best-effort sensor (rclpy's sensor-data QoS) on p_ch / x_pst (Float64: a controller with
    ``measurements:=float64``): a real-time controller with the defaults (best-effort inputs)
    matches and controls on its samples; one started with
    ``qos_overrides.<topic>.subscription.reliability:=reliable`` reports a reliable subscription
    and never matches it (a reliable reader does not match a best-effort writer)."""
    override = {f"qos_overrides./strict{t}.subscription.reliability": "reliable" for t in (topics.P_CH, topics.X_PST)}
    strict = graph.add(ControllerNode, namespace="/strict", measurements="float64", **override)
    plain = graph.add(ControllerNode, measurements="float64")
    sensor = graph.add(lambda **kw: Node("sensor", **kw))
    pubs = {ns: [sensor.create_publisher(Float64, f"{ns}{t}", qos_profile_sensor_data) for t in (topics.P_CH, topics.X_PST)]
            for ns in ("/strict", "")}
    (info,) = sensor.get_subscriptions_info_by_topic("/strict" + topics.P_CH)
    assert info.qos_profile.reliability == ReliabilityPolicy.RELIABLE
    (info,) = sensor.get_subscriptions_info_by_topic(topics.P_CH)
    assert info.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
    assert graph.wait_matched(pubs[""])
    assert [p.get_subscription_count() for p in pubs["/strict"]] == [0, 0]  # reliable reader, best-effort writer

    def sample_and_check() -> bool:
        """One sensor sample into both namespaces (best effort: repeated until one gets through)."""
        for p_ch, x_pst in pubs.values():
            p_ch.publish(Float64(data=3.0e5))
            x_pst.publish(Float64(data=0.004))
        time.sleep(0.01)
        return plain.n_steps > 0
    assert graph.wait_for(sample_and_check, timeout=20)
    for _ in range(50):
        sample_and_check()
    assert plain.n_steps >= 10 and strict.n_steps == 0


def test_real_time_inputs_are_best_effort_and_lockstep_inputs_reliable(graph):
    """The newest value is what a real-time input needs; a reliable reader would hold every later
    sample behind a lost one until the writer's next heartbeat (docs/topics.md, "Topics and QoS")."""
    graph.add(PlantNode, model="M1", wait_for_subscribers=1)
    graph.add(ControllerNode)
    graph.add(ControllerNode, namespace="/ls", lockstep=True)
    probe = graph.probe(record=())

    def reliability(topic: str) -> dict[str, ReliabilityPolicy]:
        return {i.node_name: i.qos_profile.reliability for i in probe.get_subscriptions_info_by_topic(topic)}
    wanted = {topics.DUTY["sl"]: "epc_plant", topics.X_REF: "epc_controller",
              topics.JOINT_STATES: "epc_controller", topics.CHAMBER_PRESSURE: "epc_controller"}
    assert graph.wait_for(lambda: all(node in reliability(t) for t, node in wanted.items()), timeout=20)
    for topic, node in wanted.items():
        assert reliability(topic)[node] == ReliabilityPolicy.BEST_EFFORT, topic
    assert graph.wait_for(lambda: "epc_controller" in reliability("/ls" + topics.X_PST), timeout=20)
    assert reliability("/ls" + topics.X_PST)["epc_controller"] == ReliabilityPolicy.RELIABLE
    assert reliability("/ls" + topics.X_REF)["epc_controller"] == ReliabilityPolicy.RELIABLE


ROOT = Path(__file__).resolve().parents[2]
DOC_TABLES = {"parameters.md": ((PlantConfig, RealtimeConfig, Disturbances), (EvaluatorConfig,), (ReplayConfig, RealtimeConfig)),
              "controller_parameters.md": ((ControllerNodeConfig, RealtimeConfig), (ControllerParams,), (EcuParams,))}
"""The config classes of each parameter table of each page in docs/, in order."""
DOC_EXTRA = {"faults.<id>.active"}
"""Parameters declared per entry of a file, not from a config field."""
DOC_SUMMARISED = {(EvaluatorConfig, "bag"), (EvaluatorConfig, "topics"), (ReplayConfig, "topics")}
"""Fields whose default (a time stamp) or choices (every topic name) the docs summarise."""


def test_every_parameter_table_in_docs_is_held_to_the_schema():
    """No page of docs/ (or the README) has a parameter table that DOC_TABLES does not check."""
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    with_tables = {p.name for p in pages if re.search(r"^\| parameter \| default \|", p.read_text(), re.M)}
    assert with_tables == set(DOC_TABLES)


@pytest.mark.parametrize("page", DOC_TABLES)
def test_docs_parameter_tables_are_the_field_schema(page):
    """Each parameter table of the page lists exactly its configs' fields, each row with the
    default, unit, range or choices and read-only flag the schema gives (``table_row``); a row
    naming several fields summarises them."""
    text = (ROOT / "docs" / page).read_text()
    tables: list[list[str]] = []
    inside = False
    for line in text.splitlines():
        if line.startswith("| parameter | default |"):
            tables.append([])
            inside = True
        elif inside and line.startswith("| `"):
            tables[-1].append(line)
        elif not line.startswith("|"):
            inside = False
    assert len(tables) == len(DOC_TABLES[page])
    for rows, classes in zip(tables, DOC_TABLES[page]):
        named = {name: row for row in rows for name in re.findall(r"`([^`]+)`", row.split("|")[1])}
        fields = {f.name: (cls, f) for cls in classes for f in dataclasses.fields(cls)}
        assert set(named) == set(fields) | (DOC_EXTRA & set(named)), (classes, set(named) ^ set(fields))
        for name, (cls, f) in fields.items():
            row = named[name]
            if row.startswith(f"| `{name}` |") and (cls, name) not in DOC_SUMMARISED:
                assert row.startswith(table_row(f)), (row, table_row(f))


def test_a_set_of_values_that_gives_no_working_law_is_refused_and_the_controller_lives(graph):
    """Each value within its range, the set not (CI: ``a_ref`` 1.0 after a huge ``omega_ref`` made the
    rebuild overflow in the post-set callback, and the parameter service died): refused with the
    reason, nothing changed, the node answers the next change."""
    ctl = graph.add(ControllerNode)
    (res,) = graph.set_parameters("epc_controller", omega_ref=1e103)
    assert not res.successful and "no working law" in res.reason, res.reason
    assert ctl.params.omega_ref == 120.0 and ctl.get_parameter("omega_ref").value == 120.0
    (res,) = graph.set_parameters("epc_controller", a_ref=1.0)
    assert res.successful and ctl.params.a_ref == 1.0 and ctl.controller.params.a_ref == 1.0
