"""Hostile ``-p name:=value`` for every node (hypothesis): a node that comes up with parameters
equal to its validated configs, or one line on stderr and exit 2 - never a traceback
(in-process through ``_common.start``)."""

from __future__ import annotations

import dataclasses
import itertools

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rclpy.context import Context

from epc_ros.control import ControllerParams
from epc_ros.models.parameters import Disturbances
from epc_ros.nodes._common import start
from epc_ros.nodes.controller import ControllerNode, ControllerNodeConfig
from epc_ros.nodes.evaluator import EvaluatorConfig, EvaluatorNode
from epc_ros.nodes.plant import PlantConfig, PlantNode
from epc_ros.nodes.replay import ReplayConfig, ReplayNode

NODES = {
    "plant": (PlantNode, (PlantConfig, Disturbances)),
    "controller": (ControllerNode, (ControllerNodeConfig, ControllerParams)),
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

    @settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck), database=None)
    @given(st.lists(st.tuples(st.sampled_from(names(node)), VALUES), min_size=1, max_size=3))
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
        else:
            assert "Traceback" not in err, (args, err)
            for n in built:  # what tools see is what the node uses: its validated configs
                for cls, config in n.configs.items():
                    for f in dataclasses.fields(cls):
                        value = n.get_parameter(f.name).value
                        assert (tuple(value) if isinstance(value, list) else value) == getattr(config, f.name), f.name
                n.destroy_node()
            context.try_shutdown()

    check()
