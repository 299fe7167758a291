"""Fixtures of the node integration tests: an isolated graph per test (epc_ros.testing)."""

from __future__ import annotations

import os

import pytest

from epc_ros.simulation import reference_clutch_cycle
from epc_ros.testing import epc_graph as _epc_graph

os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"

graph = pytest.fixture(_epc_graph)


@pytest.fixture
def duty_csv(tmp_path):
    """The reference clutch cycle as a t,sl,bl,se,be CSV file."""
    path = tmp_path / "reference_clutch_cycle.csv"
    reference_clutch_cycle().to_csv(path)
    return path
