"""Hostile parameter values (hypothesis). At start-up (``-p name:=value``, every node,
in-process through ``nodes.process.start``): a node that comes up with parameters equal to its
validated configs, or one line on stderr and exit 2, never a traceback. At run time (the
real set_parameters service of a stepping plant and of a controller): refused with nothing
changed or applied consistently, never a dead node. ``EPC_FUZZ_EXAMPLES=N``: N examples per
node instead of 40 (start-up) and 60 (run time); the outcome counts are printed (``-s``)."""

from __future__ import annotations

import dataclasses
import itertools
import math
import os

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from rclpy.context import Context

from epc_ros.control import ControllerParams
from epc_ros.models.parameters import Disturbances
from epc_ros.nodes.config import RealtimeConfig
from epc_ros.nodes.controller import ControllerNode, ControllerNodeConfig
from epc_ros.nodes.evaluator import EvaluatorConfig, EvaluatorNode
from epc_ros.nodes.plant import PlantConfig, PlantNode
from epc_ros.nodes.process import start
from epc_ros.nodes.replay import ReplayConfig, ReplayNode
from epc_ros.schema import default_of

EXAMPLES = int(os.environ.get("EPC_FUZZ_EXAMPLES", "0"))
"""Examples per node (0: each test's own number)."""

NODES = {
    "plant": (PlantNode, (PlantConfig, RealtimeConfig, Disturbances)),
    "controller": (ControllerNode, (ControllerNodeConfig, RealtimeConfig, ControllerParams)),
    "evaluator": (EvaluatorNode, (EvaluatorConfig,)),
    "replay": (ReplayNode, (ReplayConfig,)),
}
EXTRA_NAMES = ("use_sim_time", "qos_overrides./epc/x_pst.subscription.depth", "qos_overrides./epc/x_pst.publisher.depth",
               "qos_overrides./epc/duty/sl.publisher.reliability", "qos_overrides./epc/duty/sl.subscription.reliability",
               "qos_overrides./epc/p_ch.subscription.history", "qos_overrides./diagnostics.publisher.durability",
               "no_such_parameter", "")
HOSTILE_TEXT = ["", "''", "-", "nan", ".nan", "-.inf", "1e400", "-0.0", "0", "-1", "1e-320", "9" * 40,
                "true", "~", "null", "[]", "[[]]", "[1, 'a']", "{a: 1}", "!!binary AAAA", "&a x", "*a",
                "M0\x00", "/epc/x_pst", "[/epc/p_ch, epc/nothing]", "'\u00ff\u2603'", "best_effort", "system_default",
                "..", "%s%n", "$(rm -rf /)", " ", "\t"]
VALUES = st.one_of(
    st.sampled_from(HOSTILE_TEXT),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-(2**70), max_value=2**70).map(str),
    st.text(alphabet=st.characters(codec="utf-8", exclude_categories=("Cs",)), max_size=12),
    st.lists(st.sampled_from(["sl", "x_ref", "epc/p_ch", "1.0", "2", "zz"]), max_size=3).map(
        lambda xs: "[" + ",".join(xs) + "]"),
)
_bags = itertools.count()


def names(node: str) -> list[str]:
    """Every parameter the node declares from its configs, and some it does not."""
    return [f.name for cls in NODES[node][1] for f in dataclasses.fields(cls)] + list(EXTRA_NAMES)


@pytest.mark.parametrize("node", NODES)
def test_hostile_parameter_values_never_give_a_traceback(node, duty_csv, tmp_path, monkeypatch, capfd):
    """Any value for any parameter: the node starts, or exit 2 with exactly one 'node: error:' line."""
    monkeypatch.chdir(tmp_path)
    base = {"replay": ["-p", f"file:={duty_csv}"]}.get(node, [])

    outcomes = {"started": 0, "refused": 0}

    @settings(max_examples=EXAMPLES or 40, deadline=None, suppress_health_check=list(HealthCheck), database=None)
    @given(st.lists(st.tuples(st.sampled_from(names(node)), VALUES), min_size=1, max_size=3))
    @example([("qos_overrides./epc/x_pst.publisher.depth", "-1")])  # CI on Jazzy: rcutils' warnings on stderr
    def check(assignments):
        capfd.readouterr()
        args = [*base, *(["-p", f"bag:=bag{next(_bags)}"] if node == "evaluator" else [])]
        for name, value in assignments:
            args += ["-p", f"{name}:={value}"]
        context = Context()
        built = start([NODES[node][0]], [node, "--ros-args", *args], node, context=context)
        err = capfd.readouterr().err
        if isinstance(built, int):
            lines = [line for line in err.splitlines() if line.strip()]
            assert built == 2 and len(lines) == 1 and lines[0].startswith(f"{node}: error: "), (args, err)
            outcomes["refused"] += 1
        else:
            outcomes["started"] += 1
            assert "Traceback" not in err, (args, err)
            for n in built:  # what tools see is what the node uses: its validated configs
                for cls, config in n.configs.items():
                    for f in dataclasses.fields(cls):
                        value = n.get_parameter(f.name).value
                        assert (tuple(value) if isinstance(value, list) else value) == getattr(config, f.name), f.name
                n.destroy_node()
            context.try_shutdown()

    check()
    print(f"start-up fuzz {node}: {sum(outcomes.values())} examples, {outcomes['refused']} refused (exit 2),"
          f" {outcomes['started']} started")


EXPLICIT = {"controller": [("omega_ref", 1e103, False), ("a_ref", 1.0, True), ("t_delay", 911261.7, False),
                          ("a_ref", 1.0, True)]}
"""Run-time sequences run before the drawn ones, with the outcome each must have. CI: ``a_ref``
1.0 after an accepted huge ``omega_ref`` made the rebuild fail in the post-set callback and the
controller's parameter service died; the set is now refused as a whole and ``a_ref`` applies.
2000 examples: ``t_delay`` 911261.7 s was accepted and the law's build in the set callback ran
for minutes (the service stopped answering); its range now ends at T_DELAY_MAX."""

RUN_TIME_VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e7, max_value=1e7),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.booleans(),
    st.text(max_size=8),
    st.lists(st.sampled_from(["triple", "butterworth", "sl", "x_ref", ""]), max_size=3),
    st.lists(st.floats(allow_nan=True), min_size=1, max_size=3),
)


@pytest.mark.parametrize("node", ["plant", "controller"])
def test_hostile_values_at_run_time_are_refused_or_applied_consistently(graph, node):
    """Any value for any parameter through the real set_parameters service, while the plant
    steps: refused with nothing changed, or applied with the config equal to the parameter;
    the node never dies (it still steps and answers)."""
    cls, config_classes = NODES[node]
    target = graph.add(cls, **({"model": "M1", "rate_hz": 200.0} if node == "plant" else {}))
    fqn = target.get_fully_qualified_name()

    def config_value(name):
        (config,) = [c for k, c in target.configs.items() if name in {f.name for f in dataclasses.fields(k)}]
        return getattr(config, name)

    defaults = {f.name: default_of(f) for c in config_classes for f in dataclasses.fields(c)}
    # half the draws among the parameters settable while running, so that some changes are applied
    writable = sorted(f.name for c in config_classes for f in dataclasses.fields(c) if not f.metadata.get("read_only"))
    outcomes = {True: 0, False: 0}

    @st.composite
    def assignment(draw):
        """A parameter and a hostile value, or one near its default (so that some are applied)."""
        name = draw(st.one_of(st.sampled_from(sorted(defaults)), st.sampled_from(writable)))
        d = defaults[name]
        near = (st.floats(0.5, 2.0).map(lambda k: d * k) if isinstance(d, float) and not isinstance(d, bool)
                else st.just(d))
        return name, draw(st.one_of(RUN_TIME_VALUES, near))

    def apply(name, value):
        """Set one parameter through the service: refused with nothing changed, or applied consistently."""
        before = target.get_parameter(name).value
        (res,) = graph.set_parameters(fqn, **{name: value})
        now = target.get_parameter(name).value
        held = tuple(now) if isinstance(now, list) else now
        if res.successful:
            assert held == (tuple(value) if isinstance(value, list) else value) == config_value(name), (name, value)
        else:
            assert res.reason and now == before and config_value(name) == held, (name, value, res.reason)
        return res.successful

    for name, value, applied in EXPLICIT.get(node, []):
        assert apply(name, value) == applied, (name, value)

    @settings(max_examples=EXAMPLES or 60, deadline=None, suppress_health_check=list(HealthCheck), database=None)
    @given(assignment())
    def check(name_value):
        outcomes[apply(*name_value)] += 1

    check()
    print(f"run-time fuzz {node}: {sum(outcomes.values())} examples, {outcomes[False]} refused,"
          f" {outcomes[True]} applied")
    assert outcomes[True] and outcomes[False], outcomes  # both ways were taken (drawn examples alone)
    if node == "plant":
        n = target.n_steps
        assert graph.wait_for(lambda: target.n_steps > n + 20, timeout=10)  # still stepping
        assert all(math.isfinite(v) for v in target.stepper.x)
    (res,) = graph.set_parameters(fqn, **({"p_sup": 9.0e5} if node == "plant" else {"lambda_c": 50.0}))
    assert res.successful  # still answering
