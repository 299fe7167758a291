"""The emulated actuator ECU's fault handling: trouble codes (:mod:`.dtc`), the signal monitors
(:mod:`.monitors`), the mass-balance flow monitors (:mod:`.residuals`), the supervisor that runs
them around the position controller with its reactions (:mod:`.supervisor`), and the task that
runs the supervisor with the law per sample (:mod:`.task`); their per-sample numerics compiled
(:mod:`._kernels`). No ROS."""

from .dtc import CLEARED, CodeSpec, Debounce, EventMemory, Report, Status, TroubleCode
from .supervisor import CODES, REACTIONS, EcuParams, EcuSupervisor, dtc_text
from .task import EcuTask

__all__ = ["CLEARED", "CODES", "REACTIONS", "CodeSpec", "Debounce", "EcuParams", "EcuSupervisor", "EcuTask",
           "EventMemory", "Report", "Status", "TroubleCode", "dtc_text"]
