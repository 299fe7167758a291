"""Replay of a recorded bag into the plant reproduces the bag's outputs."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from epc_ros import topics
from epc_ros.evaluation import deviation_of
from epc_ros.io.trace_bag import trace_from_bag, write_trace_bag
from epc_ros.models import make_model
from epc_ros.nodes.replay import load_recording
from epc_ros.simulation import reference_clutch_cycle, simulate

T_END = 1.0
CHI_LOCKSTEP = 1e-4
"""Lockstep replay (simulated time): chi of the replayed run against the bag."""
RATE = 0.1  # slowed: a CPU-starved plant applies a duty change late in simulated time
CHI_CLOCKED = 0.05
"""Replay as the clock source: a stalled plant process applies a queued duty change late
(by the stall x RATE of simulated time); chi (relative RMS, EPC_MODEL.md eq. 33) < 5 %
(0.2-2.3 % seen on a loaded 2-core machine)."""


@pytest.fixture
def reference_bag(tmp_path):
    """An offline M1 run of the reference clutch cycle, as a bag."""
    path = tmp_path / "reference"
    write_trace_bag(path, simulate(make_model("M1"), reference_clutch_cycle(), T_END))
    return path


def test_lockstep_replay_of_bag_reproduces_outputs(graph, tmp_path, reference_bag):
    """The bag's duty cycles answered per step (sim time) reproduce its outputs: chi < 1e-4."""
    bag = tmp_path / "replayed"
    probe = graph.probe(record=[topics.X_PST])
    ev = graph.spawn("evaluator", {"bag": str(bag), "use_sim_time": True, "reference_bag": str(reference_bag)})
    graph.spawn("plant", {"model": "M1", "clock_mode": "sim", "lockstep": True, "t_end": T_END,
                          "wait_for_subscribers": 3, "start_delay": 1.5})
    graph.spawn("replay", {"file": str(reference_bag), "lockstep": True, "use_sim_time": True})
    assert graph.wait_for(lambda: probe.count(topics.X_PST) == 1001, timeout=60)
    graph.wait_for(lambda: False, timeout=0.3)
    assert graph.stop(ev) == 0
    report = json.loads(Path(f"{bag}.json").read_text())
    assert report["messages"][topics.X_PST] == 1001
    assert report["deviation"]["chi"] < CHI_LOCKSTEP and report["deviation"]["coverage"] == pytest.approx(1.0)


def test_clocked_replay_of_bag_reproduces_outputs(graph, tmp_path, reference_bag):
    """A bag replayed slowed down as the clock source into a plant on that clock comes back within CHI_CLOCKED."""
    bag = tmp_path / "replayed"
    ev = graph.spawn("evaluator", {"bag": str(bag), "reference_bag": str(reference_bag),
                                   "use_sim_time": True, "stamp_outputs": "receipt"})
    graph.spawn("plant", {"model": "M1", "use_sim_time": True})
    probe = graph.probe(record=[topics.X_PST, topics.JOINT_STATES])
    assert graph.wait_for(lambda: graph.count_subscribers(topics.DUTY["sl"]) >= 2, timeout=30)
    replay = graph.spawn("replay", {"file": str(reference_bag), "publish_clock": True, "rate": RATE,
                                    "wait_for_subscribers": 2})  # plant, evaluator
    assert replay.wait(timeout=60) == 0  # exits at the end of the bag
    assert probe.count(topics.X_PST) > 500  # the plant stepped on the replay's clock
    # its samples are stamped on that clock: the recording's time base, t_k = stamp - t0
    _, t0_ns = load_recording(reference_bag, (topics.X_PST,), 1e-3)
    stamps, x_stamped = probe.stamped(topics.JOINT_STATES)
    assert stamps.size > 500 and np.all(np.diff(stamps) > 0)
    t_k = (stamps - t0_ns) * 1e-9
    assert t_k[0] >= 0.0 and t_k[-1] <= T_END + 1e-9
    ref = trace_from_bag(reference_bag)
    x_at_stamp = np.interp(t_k, ref.t, ref.x_pst)
    err = np.sqrt(np.mean((x_stamped - x_at_stamp) ** 2)) / np.sqrt(np.mean(x_at_stamp ** 2))
    assert err < CHI_CLOCKED, err  # a stamp off by the replay's lag would be far worse (next line)
    assert err < 0.5 * np.sqrt(np.mean((x_stamped - np.interp(t_k + 0.05, ref.t, ref.x_pst)) ** 2)) \
        / np.sqrt(np.mean(x_at_stamp ** 2))
    graph.wait_for(lambda: False, timeout=0.3)
    assert graph.stop(ev) == 0
    dev = deviation_of(trace_from_bag(reference_bag), trace_from_bag(bag))
    assert dev.coverage > 0.97  # the plant's last tick on the replay's clock may be a few ms short
    assert dev.chi < CHI_CLOCKED, dev
    report = json.loads(Path(f"{bag}.json").read_text())
    assert report["deviation"]["chi"] == pytest.approx(dev.chi)
