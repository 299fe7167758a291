"""Evaluation: deviation indices (eq. 33-34), size index (eq. 35), calibration, report."""

from __future__ import annotations

from .indices import Deviation, DeviationError, chi, deviation, deviation_of

__all__ = ["Deviation", "DeviationError", "chi", "deviation", "deviation_of"]
