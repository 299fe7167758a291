"""The evaluator: complete bags (rosbags and mcap readers), shutdown by signal, scoring."""

from __future__ import annotations

import json
import math
import signal
import struct
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from mcap_ros2.reader import read_ros2_messages
from rclpy.node import Node
from std_msgs.msg import Float64

from epc_ros import topics
from epc_ros.io.bag_read import read_bag
from epc_ros.io.recorder import OUTPUTS
from epc_ros.io.trace_bag import trace_from_bag, write_trace_bag
from epc_ros.models import make_model
from epc_ros.nodes.evaluator import EvaluatorNode
from epc_ros.nodes.plant import PlantNode
from epc_ros.nodes.qos import QOS
from epc_ros.nodes.replay import ReplayNode
from epc_ros.simulation import reference_clutch_cycle, simulate


def mcap_counts(bag: Path) -> Counter:
    """Messages per topic of a bag's MCAP file(s), read with mcap + mcap-ros2-support."""
    counts: Counter = Counter()
    for f in sorted(bag.glob("*.mcap")):
        for m in read_ros2_messages(str(f)):
            counts[m.channel.topic] += 1
    return counts


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_evaluator_subprocess_keeps_every_message_on_signal(graph, tmp_path, sig):
    """A signalled evaluator subprocess's bag holds every published message and the plant's conditions."""
    bag = tmp_path / "run"
    proc = graph.spawn("evaluator", {"bag": str(bag)})
    probe = graph.probe()
    plant = graph.add(PlantNode, model="M1", clock_mode="sim", real_time_factor=1.0,
                      t_end=0.5, wait_for_subscribers=2, start_delay=1.5)
    assert graph.wait_for(lambda: plant.pub_x_pst.get_subscription_count() >= 2, timeout=20)
    # volatile QoS: publish only once the evaluator (and the plant, for duties) have matched
    assert graph.wait_matched([probe.x_ref_pub]) and graph.wait_matched(list(probe.duty_pubs.values()), 2)
    # the writer side matches first; samples that reach the evaluator's reader before it has
    # matched the writer are dropped by DDS (observed under load: 102 of 200): let it catch up
    graph.wait_for(lambda: False, timeout=2.0)
    for k in range(200):
        probe.publish_duty(0.1 * (k % 10), 0.0, 0.0, 0.05)
        probe.publish_x_ref(1e-3 * k)
    # t_end reached (a loaded machine may make the real-time plant drop steps: count what it sent)
    assert graph.wait_for(lambda: plant.loop is not None and not plant.loop.running, timeout=20), plant.n_steps
    n = plant.n_steps
    # of the 501 steps a starved plant drops some (seen: 233 at twice real time, load 10)
    assert n > 100 and graph.wait_for(lambda: probe.count(topics.X_PST) == n, timeout=5), n
    (res,) = graph.set_parameters("epc_plant", T_amb=300.0)  # reaches the bag via /parameter_events
    assert res.successful
    graph.wait_for(lambda: False, timeout=0.5)
    assert graph.stop(proc, sig) == 0, proc.stdout.read()
    sent = {**probe.sent, **dict.fromkeys(OUTPUTS, n)}
    recorded = read_bag(bag)
    assert {t: v.size for t, v in recorded.times.items()} == sent
    assert dict(mcap_counts(bag)) == sent
    assert recorded.custom_data["model"] == "M1" and recorded.custom_data["p_sup"] == "950000.0"
    assert recorded.custom_data["T_amb"] == "300.0"
    trace = trace_from_bag(bag, align="start")  # outputs of one step share a stamp
    assert trace.t.size == n and trace.states.shape == (n, 3)
    report = json.loads(Path(f"{bag}.json").read_text())
    assert report["messages"] == sent


def test_evaluator_scores_against_reference_bag(graph, tmp_path, duty_csv):
    """A lockstep run scores chi ~ 0 against the offline bag, on /epc/deviation and in the report."""
    t_end = 0.8
    ref = tmp_path / "ref"
    write_trace_bag(ref, simulate(make_model("M1"), reference_clutch_cycle(), t_end))
    bag = tmp_path / "cand"
    probe = graph.probe()
    evaluator = graph.add(EvaluatorNode, bag=str(bag), reference_bag=str(ref), use_sim_time=True)
    graph.add(PlantNode, model="M1", clock_mode="sim", lockstep=True, t_end=t_end,
              wait_for_subscribers=3, start_delay=1.5)  # probe, evaluator, replay
    graph.add(ReplayNode, file=str(duty_csv), lockstep=True)
    ok = graph.wait_for(lambda: evaluator.counts[topics.X_PST] == 801, timeout=30)
    assert ok, (evaluator.counts, evaluator.stamper.clocks, evaluator.stamper.pending, probe.count(topics.X_PST))
    graph.wait_for(lambda: evaluator.counts[topics.DUTY["be"]] == 801, timeout=5)
    evaluator.finish()
    assert graph.wait_for(lambda: probe.count(topics.DEVIATION) == 1, timeout=5)
    chi_p, chi_x, chi = probe.array(topics.DEVIATION)[0]
    assert chi < 1e-4 and chi_p < 1e-4 and chi_x < 1e-4
    report = json.loads(Path(f"{bag}.json").read_text())
    assert report["deviation"]["chi"] == pytest.approx(chi)
    assert report["conditions"]["model"] == "M1"
    assert trace_from_bag(bag).t.size == 801


def test_evaluator_records_remapped_topics_bit_for_bit(graph, tmp_path):
    """Remapped topics are recorded from their new names, every value bit for bit, inputs at step stamps."""
    bag = tmp_path / "remapped"
    proc = graph.spawn("evaluator", {"bag": str(bag), "topics": [topics.P_CH, topics.X_REF]},
                       extra_args=["-r", f"{topics.X_REF}:=/elsewhere/x_ref"])
    node = Node("remap_probe", context=graph.context)
    graph.nodes.append(node)
    p_ch = node.create_publisher(Float64, topics.P_CH, QOS)
    moved = node.create_publisher(Float64, "/elsewhere/x_ref", QOS)
    unmoved = node.create_publisher(Float64, topics.X_REF, QOS)
    assert graph.wait_matched([p_ch, moved], settle=2.0)
    values = [math.nextafter(float(k), math.inf) * (-1) ** k for k in range(50)]
    for v in values:
        p_ch.publish(Float64(data=v))
        moved.publish(Float64(data=-v))
        unmoved.publish(Float64(data=1e9))  # remapped away: not recorded
        time.sleep(0.001)
    graph.wait_for(lambda: False, timeout=0.5)
    assert graph.stop(proc) == 0, proc.stdout.read()
    rec = read_bag(bag)
    assert rec.values[topics.P_CH].tobytes() == struct.pack("<50d", *values)
    assert rec.values[topics.X_REF].tobytes() == struct.pack("<50d", *(-v for v in values))
    t_p, t_x = rec.times[topics.P_CH], rec.times[topics.X_REF]
    assert (np.diff(t_p) > 0).all() and np.isin(t_x, t_p).all()  # inputs: the stamp of a received step
    assert dict(mcap_counts(bag)) == {topics.P_CH: 50, topics.X_REF: 50}
