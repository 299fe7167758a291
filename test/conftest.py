"""Suite-wide set-up: loopback-only DDS for anything that opens a ROS 2 context, and
shared fixtures (the repository root and its reference bags)."""

from __future__ import annotations

import os
import struct
from pathlib import Path

import pytest

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
_low, _, _high = os.environ.get("EPC_ROS_TEST_DOMAINS", "100-199").partition("-")
os.environ.setdefault("ROS_DOMAIN_ID", str(int(_low) + os.getpid() % (int(_high) - int(_low) + 1)))
os.environ.setdefault("MPLBACKEND", "Agg")

ROOT = Path(__file__).resolve().parents[1]
BAGS = ROOT / "bags"
GRAPH_TESTS = (ROOT / "test" / "nodes", ROOT / "test" / "plugin")
"""Where every test starts ROS 2 processes: marked ``slow``."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Mark the graph tests ``slow`` (and every ``realtime`` test too)."""
    for item in items:
        if item.get_closest_marker("realtime") or any(d in item.path.parents for d in GRAPH_TESTS):
            item.add_marker(pytest.mark.slow)


@pytest.fixture(scope="session")
def bags_dir() -> Path:
    """The committed reference bags."""
    return BAGS


@pytest.fixture(scope="session")
def png_size():
    """A function: (width, height) [px] of a complete PNG file, read from its IHDR chunk
    (an assertion fails on anything that is not one)."""
    def size(path: Path) -> tuple[int, int]:
        data = Path(path).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", f"{path}: not a PNG"
        assert data[-12:] == b"\x00\x00\x00\x00IEND\xaeB`\x82", f"{path}: truncated PNG"
        width, height = struct.unpack(">II", data[16:24])
        return width, height
    return size
