"""Evaluation: deviation indices (eq. 33-34), size index (eq. 35), calibration, report."""

from __future__ import annotations

from .indices import FULL_COVERAGE, Deviation, DeviationError, chi, deviation, deviation_of, residuals_of

__all__ = ["FULL_COVERAGE", "Deviation", "DeviationError", "chi", "deviation", "deviation_of", "residuals_of"]
