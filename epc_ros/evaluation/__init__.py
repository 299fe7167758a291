"""Evaluation: deviation indices (eq. 33-34), set-point tracking, size index (eq. 35),
calibration, report."""

from __future__ import annotations

from .indices import (
    FULL_COVERAGE,
    Deviation,
    DeviationError,
    Tracking,
    chi,
    deviation,
    deviation_of,
    differences_of,
    residuals_of,
    tracking,
)

__all__ = [
    "FULL_COVERAGE", "Deviation", "DeviationError", "Tracking", "chi", "deviation", "deviation_of",
    "differences_of", "residuals_of", "tracking",
]
