"""Real-time scheduling of a process, the way ros2_control's controller_manager does it.

``thread_priority`` (SCHED_FIFO priority, 1-99; 0: the normal scheduler), ``lock_memory``
(``mlockall``: no page fault in the loop) and ``cpu_affinity`` (the CPUs the process may run
on; empty: all). :func:`make_realtime` applies them to every thread the process has now (the
main thread that spins the executor, the middleware's receive threads, a stepping thread) and,
through the main thread, to every thread it starts later (Linux threads inherit the creating
thread's policy), as ``chrt -a -f -p`` would.

Where the process may not (no ``CAP_SYS_NICE`` and an ``RLIMIT_RTPRIO`` below the priority,
the usual case for a user without a ``limits.conf`` entry), nothing is changed and the
returned :class:`RealtimeStatus` says why in one line: the process runs on the normal
scheduler. No ROS here.

The threads this is applied to must block when they have nothing to do (executor waits,
``sleep`` to a deadline): a busy-waiting thread at SCHED_FIFO takes its core from everything
below it.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import resource
from collections.abc import Sequence
from dataclasses import dataclass

MAX_PRIORITY = 99
"""Highest SCHED_FIFO priority on Linux."""
_MCL_CURRENT, _MCL_FUTURE = 1, 2


@dataclass(frozen=True)
class RealtimeStatus:
    """What :func:`make_realtime` did: ``fifo`` (the priority in force, 0: normal scheduler),
    ``locked`` (memory locked), ``cpus`` (the affinity set, empty: unchanged) and ``notes``
    (one line per request that was not granted, with the reason)."""

    fifo: int
    locked: bool
    cpus: tuple[int, ...]
    notes: tuple[str, ...]

    def summary(self) -> str:
        """One line for the log."""
        parts = [f"SCHED_FIFO {self.fifo}" if self.fifo else "normal scheduler"]
        if self.locked:
            parts.append("memory locked")
        if self.cpus:
            parts.append(f"CPUs {','.join(map(str, self.cpus))}")
        return "real time: " + ", ".join(parts) + "".join(f"; {n}" for n in self.notes)


def may_use_fifo(priority: int) -> bool:
    """Whether this process may set SCHED_FIFO ``priority``: root or CAP_SYS_NICE, or an
    ``RLIMIT_RTPRIO`` (limits.conf ``rtprio``, ``ulimit -r``) at or above it."""
    if _has_cap_sys_nice():
        return True
    soft, _ = resource.getrlimit(resource.RLIMIT_RTPRIO)
    return soft == resource.RLIM_INFINITY or soft >= priority


def _has_cap_sys_nice() -> bool:
    """CAP_SYS_NICE (bit 23) in this process's effective capabilities."""
    try:
        for line in open("/proc/self/status", encoding="ascii"):
            if line.startswith("CapEff:"):
                return bool(int(line.split()[1], 16) >> 23 & 1)
    except OSError:
        pass
    return os.geteuid() == 0


def threads() -> list[int]:
    """Thread ids of this process."""
    try:
        return sorted(int(t) for t in os.listdir("/proc/self/task"))
    except OSError:
        return [0]


def make_realtime(priority: int, *, lock_memory: bool = False, cpu_affinity: Sequence[int] = ()) -> RealtimeStatus:
    """Apply the settings to every thread of this process (module docstring); never raises
    for a request the process may not make, the status says what was not granted."""
    if not 0 <= priority <= MAX_PRIORITY:
        raise ValueError(f"thread_priority={priority}: must be in [0, {MAX_PRIORITY}]")
    notes: list[str] = []
    cpus: tuple[int, ...] = ()
    if cpu_affinity:
        wanted = sorted({int(c) for c in cpu_affinity})
        available = os.sched_getaffinity(0)
        missing = [c for c in wanted if c not in available]
        if missing:
            notes.append(f"cpu_affinity: CPU {missing[0]} is not available (have {sorted(available)}); unchanged")
        else:
            for tid in threads():
                _quietly(os.sched_setaffinity, tid, wanted)
            cpus = tuple(wanted)
    locked = False
    if lock_memory:
        libc = ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)
        if libc.mlockall(_MCL_CURRENT | _MCL_FUTURE) == 0:
            locked = True
        else:
            err = ctypes.get_errno()
            notes.append(f"lock_memory: mlockall failed ({os.strerror(err)}; raise `ulimit -l` / limits.conf "
                         "memlock); memory not locked")
    fifo = 0
    if priority > 0:
        if not may_use_fifo(priority):
            soft, _ = resource.getrlimit(resource.RLIMIT_RTPRIO)
            notes.append(f"thread_priority={priority}: not permitted (no CAP_SYS_NICE, RLIMIT_RTPRIO {soft}; see "
                         "docs/realtime.md 'Real-time scheduling'); on the normal scheduler")
        else:
            param = os.sched_param(priority)
            try:
                for tid in threads():
                    _quietly(os.sched_setscheduler, tid, os.SCHED_FIFO, param)
                os.sched_setscheduler(0, os.SCHED_FIFO, param)  # the calling thread: must hold
                fifo = priority
            except OSError as exc:  # e.g. a container's cgroup without an RT budget
                notes.append(f"thread_priority={priority}: {exc.strerror}; on the normal scheduler")
                for tid in threads():
                    _quietly(os.sched_setscheduler, tid, os.SCHED_OTHER, os.sched_param(0))
    return RealtimeStatus(fifo, locked, cpus, tuple(notes))


def _quietly(call, tid: int, *args) -> None:
    """``call(tid, *args)``, ignoring a thread that ended meanwhile."""
    try:
        call(tid, *args)
    except ProcessLookupError:
        pass


def policy_of(pid: int, tid: int | None = None) -> tuple[str, int]:
    """(``FIFO``/``OTHER``/..., priority) of a thread (``tid``; default the process's main
    thread) of process ``pid``, from /proc (for tests and benchmarks)."""
    path = f"/proc/{pid}/task/{tid or pid}/stat"
    with open(path, encoding="ascii") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    rt_priority, policy = int(fields[37]), int(fields[38])
    names = {os.SCHED_OTHER: "OTHER", os.SCHED_FIFO: "FIFO", os.SCHED_RR: "RR", os.SCHED_BATCH: "BATCH",
             os.SCHED_IDLE: "IDLE"}
    return names.get(policy, str(policy)), rt_priority
