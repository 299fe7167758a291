"""The evaluator killed with SIGKILL mid-run: epc-bag-recover makes its bag readable, at
most the last second of what was published is missing."""

from __future__ import annotations

import random
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from mcap_ros2.reader import read_ros2_messages

from epc_ros import topics
from epc_ros.io.bag_meta import BagError
from epc_ros.io.bag_read import read_bag
from epc_ros.models import make_model
from epc_ros.nodes.plant import PlantNode
from epc_ros.nodes.replay import ReplayNode

LOSS_BOUND = 1.0
"""[s] at most this much of the last messages before the kill may be missing."""
RECOVER = Path(sys.executable).with_name("epc-bag-recover")


def recover(bag: Path) -> subprocess.CompletedProcess:
    """``epc-bag-recover BAG`` (the console script of this environment)."""
    return subprocess.run([str(RECOVER), str(bag)], capture_output=True, text=True, timeout=120)


class Published:
    """(monotonic time, plant.n_steps) sampled every 5 ms: what the plant had published when."""

    def __init__(self, plant: PlantNode) -> None:
        self.samples: list[tuple[float, int]] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(plant,), daemon=True)
        self._thread.start()

    def _run(self, plant: PlantNode) -> None:
        while not self._stop.wait(0.005):
            self.samples.append((time.monotonic(), plant.n_steps))

    def by(self, t: float) -> int:
        """Steps published at time ``t`` [s, monotonic] at least (the last sample before it)."""
        return max((n for ts, n in self.samples if ts <= t), default=0)

    def stop(self) -> None:
        self._stop.set()
        self._thread.join()


def test_sigkilled_recorder_loses_at_most_the_last_second(graph, tmp_path, duty_csv):
    """Plant (M1, 1 kHz, wall clock) driven by a replay of the clutch cycle, evaluator
    recording in a process of its own, kill -9 after 2-3.5 s of outputs. The bag is refused
    until epc-bag-recover rebuilds it; then rosbags and the mcap reader read the same
    messages: on p_ch and x_pst every one the plant had published up to 1 s before the kill
    (its step count), gap-free and bit for bit what an independent subscriber received, the
    last stamped (DDS reception time) within 1 s of the kill; custom_data the plant's
    conditions and state names."""
    bag = tmp_path / "killed"
    proc = graph.spawn("evaluator", {"bag": str(bag)})
    probe = graph.probe(record=[topics.P_CH, topics.X_PST])
    plant = graph.add(PlantNode, model="M1", real_time_factor=1.0, t_end=60.0,
                      wait_for_subscribers=2, start_delay=2.0)  # probe, evaluator
    graph.add(ReplayNode, file=str(duty_csv), wait_for_subscribers=2, start_delay=2.0)  # plant, evaluator
    published = Published(plant)
    assert graph.wait_for(lambda: probe.count(topics.X_PST) > 0, timeout=60), "plant never published"
    run_for = random.uniform(2.0, 3.5)
    time.sleep(run_for)
    killed_at, killed_ns = time.monotonic(), time.time_ns()
    proc.send_signal(signal.SIGKILL)
    assert proc.wait(10) == -signal.SIGKILL
    published.stop()
    must = published.by(killed_at - LOSS_BOUND)
    assert must > 500, (must, plant.n_steps)  # the bound is tested on a real second of data
    why = f"killed after {run_for:.2f} s, {plant.n_steps} steps published"

    with pytest.raises(BagError, match="epc-bag-recover"):
        read_bag(bag)
    done = recover(bag)
    assert done.returncode == 0, done.stderr
    rec = read_bag(bag)  # rosbags, after the CRC checks
    kept = sum(v.size for v in rec.times.values())
    assert done.stdout.strip() == f"{bag}: recovered, kept {kept} messages" or \
        done.stdout.startswith(f"{bag}: recovered, kept {kept} messages,"), done.stdout
    by_mcap: dict[str, list] = {}
    for m in read_ros2_messages(str(next(bag.glob("*.mcap")))):
        by_mcap.setdefault(m.channel.topic, []).append(m)
    assert {t: len(v) for t, v in by_mcap.items()} == {t: v.size for t, v in rec.times.items()}
    assert rec.custom_data["model"] == "M1" and rec.custom_data["p_sup"] == "950000.0", rec.custom_data
    assert rec.custom_data["state_names"] == ",".join(make_model("M1").state_names)
    for topic in (topics.P_CH, topics.X_PST):
        got, stamps = rec.values.get(topic, np.zeros(0)), rec.times.get(topic, np.zeros(0, np.int64))
        assert got.size >= must, (topic, got.size, must, why)
        assert np.array([m.ros_msg.data for m in by_mcap[topic]]).tobytes() == got.tobytes(), topic
        _, sent = probe.series(topic)
        n = min(got.size, sent.size)
        assert n >= must and got[:n].tobytes() == sent[:n].tobytes(), (topic, n, why)  # no gap, nothing changed
        assert (np.diff(stamps) > 0).all() and stamps[-1] >= killed_ns - LOSS_BOUND * 1e9, (topic, why)
    assert rec.times[topics.STATE].size >= must
    assert recover(bag).stdout.startswith(f"{bag}: intact")


def test_recover_cli_on_what_is_not_a_bag(tmp_path):
    """epc-bag-recover on a missing path, a file, an empty directory or a directory with a
    non-MCAP file: one line on stderr naming the path, exit 2, nothing written."""
    (tmp_path / "file").write_text("x")
    (tmp_path / "empty").mkdir()
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "junk.mcap").write_bytes(b"PK\x03\x04" * 100)
    for target in ("missing", "file", "empty", "junk"):
        before = sorted(p.name for p in tmp_path.rglob("*"))
        done = recover(tmp_path / target)
        assert done.returncode == 2, (target, done)
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("epc-bag-recover: error:") and target in lines[0], done.stderr
        assert sorted(p.name for p in tmp_path.rglob("*")) == before
