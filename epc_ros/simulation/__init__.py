"""Simulation layer: duty schedules, the hybrid stepper, offline runs."""

from __future__ import annotations

from .schedule import MANOEUVRES, DutySchedule, ScheduleError, reference_clutch_cycle
from .simulate import Trace, conditions_of, simulate
from .solver import SolverError, Step, Stepper

__all__ = [
    "MANOEUVRES", "DutySchedule", "ScheduleError", "SolverError", "Step", "Stepper", "Trace",
    "conditions_of", "reference_clutch_cycle", "simulate",
]
