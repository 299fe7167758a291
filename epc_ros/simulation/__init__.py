"""Simulation layer: duty schedules, the hybrid stepper, offline runs."""

from __future__ import annotations

from ..trace import Trace
from .manoeuvres import MANOEUVRES, REFERENCE_CASES, ReferenceCase, reference_case, reference_clutch_cycle
from .schedule import DutySchedule, ScheduleError
from .simulate import conditions_of, simulate
from .solver import SolverError, Step, Stepper

__all__ = [
    "MANOEUVRES", "REFERENCE_CASES", "DutySchedule", "ReferenceCase", "ScheduleError", "SolverError", "Step", "Stepper",
    "Trace",
    "conditions_of", "reference_case", "reference_clutch_cycle", "simulate",
]
