"""Real-time scheduling of the wall-clock nodes (thread_priority, lock_memory; timing/realtime.py):
SCHED_FIFO on every thread where the process may, the normal scheduler with one log line where
it may not, never in lockstep, and no busy waiting at real-time priority."""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import pytest

from epc_ros import topics
from epc_ros.timing.realtime import policy_of

pytestmark = pytest.mark.skipif(os.geteuid() != 0, reason="SCHED_FIFO needs root or an rtprio limit here")


def cpu_seconds(pid: int) -> float:
    """utime + stime of a process [s]."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def policies(pid: int) -> set[tuple[str, int]]:
    return {policy_of(pid, int(t)) for t in os.listdir(f"/proc/{pid}/task")}


@pytest.mark.realtime
def test_wall_clock_plant_and_controller_run_fifo_without_busy_waiting(graph):
    probe = graph.probe(record=[topics.JOINT_STATES])
    ctl = graph.spawn("controller")
    plant = graph.spawn("plant", {"model": "M1", "wait_for_subscribers": 2, "start_delay": 0.5})
    assert graph.wait_for(lambda: probe.count(topics.JOINT_STATES) > 200, timeout=60)
    assert policies(plant.pid) == {("FIFO", 50)} and policies(ctl.pid) == {("FIFO", 50)}
    cpu0, ctl0, t0 = cpu_seconds(plant.pid), cpu_seconds(ctl.pid), time.monotonic()
    n0 = probe.count(topics.JOINT_STATES)
    time.sleep(3.0)
    wall = time.monotonic() - t0
    plant_cpu, ctl_cpu = (cpu_seconds(plant.pid) - cpu0) / wall, (cpu_seconds(ctl.pid) - ctl0) / wall
    rate = (probe.count(topics.JOINT_STATES) - n0) / wall
    print(f"plant {plant_cpu:.0%}, controller {ctl_cpu:.0%} of a core, {rate:.0f} samples/s")
    assert rate > 500  # it steps
    assert plant_cpu < 0.6 and ctl_cpu < 0.6  # they sleep between steps: a busy wait would be 100 %
    assert graph.stop(plant) == 0 and graph.stop(ctl) == 0
    assert "real time: SCHED_FIFO 50, memory locked" in plant.stdout.read()


def affinities(pid: int) -> set[tuple[int, ...]]:
    return {tuple(sorted(os.sched_getaffinity(int(t)))) for t in os.listdir(f"/proc/{pid}/task")}


def test_priority_zero_and_lockstep_keep_the_normal_scheduler(graph):
    """thread_priority 0 (here with lock_memory off and one CPU) and a lockstep plant: SCHED_OTHER."""
    probe = graph.probe(record=[topics.X_PST])
    cpu = max(os.sched_getaffinity(0))
    plant = graph.spawn("plant", {"model": "M1", "thread_priority": 0, "lock_memory": False, "cpu_affinity": [cpu]})
    lockstep = graph.spawn("plant", {"model": "M1", "clock_mode": "sim", "lockstep": True},
                           extra_args=["-r", "__ns:=/other"])
    assert graph.wait_for(lambda: probe.count(topics.X_PST) > 100, timeout=60)
    assert policies(plant.pid) == {("OTHER", 0)} and affinities(plant.pid) == {(cpu,)}
    assert policies(lockstep.pid) == {("OTHER", 0)}
    assert graph.stop(plant) == 0
    assert "real time: normal scheduler, CPUs" in plant.stdout.read()


@pytest.mark.realtime
def test_without_the_permission_the_plant_says_so_once_and_steps(graph):
    setpriv = shutil.which("setpriv")
    assert setpriv is not None, "util-linux's setpriv drops the permission"
    probe = graph.probe(record=[topics.X_PST])
    cmd_prefix = [setpriv, "--inh-caps=-sys_nice", "--bounding-set=-sys_nice"]
    plant = graph.spawn("plant", {"model": "M1"}, prefix=cmd_prefix)
    assert graph.wait_for(lambda: probe.count(topics.X_PST) > 500, timeout=60)
    assert policies(plant.pid) == {("OTHER", 0)}
    assert graph.stop(plant) == 0
    log = plant.stdout.read()
    assert log.count("thread_priority=50: not permitted") == 1, log
