"""The emulated actuator ECU's fault handling: trouble codes (:mod:`.dtc`) and the monitors
and reactions around the position controller (:mod:`.supervisor`). Pure Python, no ROS."""

from .dtc import CLEARED, CodeSpec, Debounce, EventMemory, Report, Status, TroubleCode
from .supervisor import CODES, REACTIONS, EcuParams, EcuSupervisor, dtc_text

__all__ = ["CLEARED", "CODES", "REACTIONS", "CodeSpec", "Debounce", "EcuParams", "EcuSupervisor", "EventMemory",
           "Report", "Status", "TroubleCode", "dtc_text"]
