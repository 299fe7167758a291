"""Shared fixtures: the repository root and its reference bags."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BAGS = ROOT / "bags"


@pytest.fixture(scope="session")
def bags_dir() -> Path:
    """The committed reference bags."""
    return BAGS
