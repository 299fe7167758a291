"""Suite-wide set-up: loopback-only DDS for anything that opens a ROS 2 context, and
shared fixtures (the repository root and its reference bags)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
_low, _, _high = os.environ.get("EPC_ROS_TEST_DOMAINS", "100-199").partition("-")
os.environ.setdefault("ROS_DOMAIN_ID", str(int(_low) + os.getpid() % (int(_high) - int(_low) + 1)))
os.environ.setdefault("MPLBACKEND", "Agg")

ROOT = Path(__file__).resolve().parents[1]
BAGS = ROOT / "bags"


@pytest.fixture(scope="session")
def bags_dir() -> Path:
    """The committed reference bags."""
    return BAGS
