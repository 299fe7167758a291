"""Fault injection, ROS-free: fault kinds, scenario files, the engine that decides what is in
effect at each plant step, the sensor stage, and a faulted plant for the offline tools."""

from __future__ import annotations

from .engine import FaultEngine, FaultEvent
from .kinds import KINDS, SENSOR_KINDS, VALVE_KINDS, Kind, Param
from .plant import FaultedPlant, with_faults
from .scenario import Fault, FaultError, Scenario, SensorModel, Trigger, load_scenario, parse_scenario

__all__ = [
    "KINDS", "SENSOR_KINDS", "VALVE_KINDS", "Fault", "FaultEngine", "FaultError", "FaultEvent", "FaultedPlant",
    "Kind", "Param", "Scenario", "SensorModel", "Trigger", "load_scenario", "parse_scenario", "with_faults",
]
