"""Node configs as ROS parameters: the ROS descriptor of a schema field (:mod:`epc_ros.schema`)
and the configs every node shares (step-rate bound, real-time scheduling)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from ..schema import ParameterError, bounds, setting, validate_settings
from ..timing.realtime import MAX_PRIORITY

MAX_RATE_HZ = 10_000.0
"""Highest step rate [Hz]: beyond it the per-step overhead of a Python node exceeds the period."""


def descriptor(f: dataclasses.Field, default: Any) -> ParameterDescriptor:
    """The ROS descriptor of a schema field (:mod:`epc_ros.schema`): description with unit,
    range, choices, read-only."""
    meta = f.metadata
    unit = "" if meta["unit"] in ("", "-") else f" [{meta['unit']}]"
    d = ParameterDescriptor(description=f"{meta['doc']}{unit}", read_only=meta["read_only"])
    rng = bounds(f)
    if rng is not None and isinstance(default, float):
        d.floating_point_range = [FloatingPointRange(from_value=float(rng[0]), to_value=float(rng[1]), step=0.0)]
    elif rng is not None and isinstance(default, int) and not isinstance(default, bool):
        d.integer_range = [IntegerRange(from_value=int(rng[0]), to_value=int(rng[1]), step=1)]
    if meta["choices"]:
        d.additional_constraints = f"one of: {', '.join(meta['choices'])}"
    return d


@dataclass(frozen=True)
class RealtimeConfig:
    """Real-time scheduling of a wall-clock node's process, as ros2_control's controller_manager
    (:mod:`epc_ros.timing.realtime`; read-only)."""

    thread_priority: int = setting(50, "SCHED_FIFO priority of the process's threads on the wall clock, where the "
                                   "process may (root, CAP_SYS_NICE or an rtprio limit); 0: the normal scheduler",
                                   lo=0, hi=MAX_PRIORITY)
    lock_memory: bool = setting(True, "on the wall clock: lock the process's memory (mlockall), where permitted")
    cpu_affinity: tuple[int, ...] = setting((-1,), "on the wall clock: CPUs the process runs on ([-1]: all)")

    def __post_init__(self) -> None:
        validate_settings(self)
        if any(c < -1 for c in self.cpu_affinity) or (-1 in self.cpu_affinity and len(self.cpu_affinity) > 1):
            raise ParameterError(f"cpu_affinity={list(self.cpu_affinity)}: CPU numbers >= 0, or [-1] for all")

    @property
    def cpus(self) -> tuple[int, ...]:
        """The CPUs asked for (empty: all)."""
        return () if self.cpu_affinity == (-1,) else self.cpu_affinity
