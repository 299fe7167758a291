"""Real-time scheduling of a process (timing/realtime.py), each case in a fresh child process
(the test process itself keeps its scheduler)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest

CHILD = """
import json, sys, threading, time
from epc_ros.timing.realtime import make_realtime, policy_of, threads
import os
early = threading.Thread(target=time.sleep, args=(2.0,), daemon=True)  # a thread that exists before
early.start()
status = make_realtime(int(sys.argv[1]), lock_memory=sys.argv[2] == "1", cpu_affinity=json.loads(sys.argv[3]))
late = threading.Thread(target=time.sleep, args=(2.0,), daemon=True)  # one started afterwards
late.start()
pid = os.getpid()
print(json.dumps({"fifo": status.fifo, "locked": status.locked, "cpus": list(status.cpus), "notes": list(status.notes),
                  "summary": status.summary(), "policies": [policy_of(pid, t) for t in threads()],
                  "affinity": sorted(os.sched_getaffinity(0))}))
"""


def child(priority: int, lock: bool = False, cpus: tuple[int, ...] = (), prefix: tuple[str, ...] = ()) -> dict:
    out = subprocess.run([*prefix, sys.executable, "-c", CHILD, str(priority), "1" if lock else "0", json.dumps(cpus)],
                         capture_output=True, text=True, timeout=60, check=True)
    return json.loads(out.stdout)


needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="SCHED_FIFO needs root or an rtprio limit here")


@needs_root
def test_every_thread_runs_fifo_also_those_started_later():
    got = child(50, lock=True)
    assert got["fifo"] == 50 and got["locked"] and not got["notes"]
    assert len(got["policies"]) >= 3  # main, the early and the late thread
    assert all(p == ["FIFO", 50] for p in got["policies"]), got["policies"]
    assert got["summary"] == "real time: SCHED_FIFO 50, memory locked"


def test_priority_zero_leaves_the_normal_scheduler():
    got = child(0)
    assert got["fifo"] == 0 and all(p == ["OTHER", 0] for p in got["policies"])


@needs_root
def test_without_the_permission_one_note_and_the_normal_scheduler():
    """A process without CAP_SYS_NICE and with RLIMIT_RTPRIO 0 (a user without a limits.conf entry)."""
    setpriv = shutil.which("setpriv")
    prlimit = shutil.which("prlimit")
    if setpriv is None or prlimit is None:
        pytest.fail("util-linux's setpriv and prlimit are needed to drop the permission")
    got = child(50, prefix=(prlimit, "--rtprio=0", setpriv, "--inh-caps=-sys_nice", "--bounding-set=-sys_nice"))
    assert got["fifo"] == 0 and all(p == ["OTHER", 0] for p in got["policies"])
    assert len(got["notes"]) == 1 and "thread_priority=50: not permitted" in got["notes"][0]


def test_cpu_affinity_applies_to_every_thread_and_an_absent_cpu_is_a_note():
    first = min(os.sched_getaffinity(0))
    got = child(0, cpus=(first,))
    assert got["cpus"] == [first] and got["affinity"] == [first]
    got = child(0, cpus=(4096,))
    assert got["cpus"] == [] and "CPU 4096 is not available" in got["notes"][0]
