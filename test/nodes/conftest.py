"""Fixtures of the node integration tests: an isolated graph per test (epc_ros.testing)."""

from __future__ import annotations

import os
import threading
import time

import pytest
from diagnostic_msgs.msg import DiagnosticArray

from epc_ros.nodes.diagnostics import QOS as DIAGNOSTICS_QOS
from epc_ros.nodes.diagnostics import TOPIC as DIAGNOSTICS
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


class Reports:
    """/diagnostics as received: (receipt time [s, monotonic], status name, DiagnosticStatus)."""

    def __init__(self, graph) -> None:
        self._lock = threading.Lock()
        self.items: list[tuple[float, str, object]] = []
        node = graph.probe(name="diagnostics_probe", record=())
        node.create_subscription(DiagnosticArray, DIAGNOSTICS, self._on, DIAGNOSTICS_QOS)

    def _on(self, msg: DiagnosticArray) -> None:
        with self._lock:
            self.items.extend((time.monotonic(), s.name, s) for s in msg.status)

    def of(self, name: str) -> list[tuple[float, object]]:
        """(receipt time, status) of the reports named ``name`` ("/epc_plant: plant" ...)."""
        with self._lock:
            return [(t, s) for t, n, s in self.items if n == name]

    @staticmethod
    def values(status) -> dict[str, str]:
        """A DiagnosticStatus's key/values."""
        return {kv.key: kv.value for kv in status.values}


@pytest.fixture
def diagnostics(graph):
    """/diagnostics of the test's graph (:class:`Reports`)."""
    return Reports(graph)
