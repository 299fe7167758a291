"""pytest plugin, registered by the package (entry point ``pytest11``): a user's own suite gets
the ``epc_graph`` fixture without imports. A test can, for example, start the plant with a fault
scenario beside its own controller, arm a fault and assert on what follows:

    def test_my_controller_survives_a_stuck_supply_valve(epc_graph):
        epc_graph.spawn("plant", {"model": "M1", "faults_file": "faults.yaml"})
        ...                                         # the user's controller, set-points
        events = epc_graph.fault_events()
        epc_graph.set_fault("sl_stuck", True)       # in effect at the plant's next step
        assert events.wait_for(lambda e: any(x["state"] == "active" for x in e))

rclpy is imported only when a test asks for the fixture.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import TYPE_CHECKING

import pytest

if TYPE_CHECKING:
    from .testing import EpcGraph


@pytest.fixture
def epc_graph() -> Iterator[EpcGraph]:
    """An isolated ROS 2 graph (own context, own loopback domain), torn down after the test
    (:class:`epc_ros.testing.EpcGraph`)."""
    from .testing import EpcGraph

    with EpcGraph() as graph:
        yield graph
