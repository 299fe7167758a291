"""A user's own test, as the README shows it: the ``epc_graph`` fixture comes from the installed
package's pytest plugin (no conftest here, no import of it), a fault is armed by command and the
emulated ECU's reaction is asserted: a position sensor that drops out raises P0805-31 and closes
the valves; cleared, the samples return and the code passes."""

from __future__ import annotations

import importlib.metadata
import time

import pytest

from epc_ros import topics

SCENARIO = """
faults:
  - {id: x_drop, kind: dropout, target: x_pst, trigger: {on: command}}
"""


def test_the_plugin_is_registered():
    plugins = {e.name: e.value for e in importlib.metadata.entry_points(group="pytest11")}
    assert plugins.get("epc_ros") == "epc_ros.pytest_plugin"


@pytest.mark.realtime
def test_a_dropped_position_sensor_is_detected_and_the_valves_close(epc_graph, tmp_path):
    faults = tmp_path / "faults.yaml"
    faults.write_text(SCENARIO)
    probe = epc_graph.probe(record=[topics.X_PST, *topics.DUTY.values()])
    epc_graph.spawn("plant", {"model": "M1", "faults_file": str(faults), "wait_for_subscribers": 2,
                              "start_delay": 0.5})
    epc_graph.spawn("controller", {"measurement_timeout": 0.05})
    events, codes = epc_graph.fault_events(), epc_graph.trouble_codes()
    assert epc_graph.wait_for(lambda: probe.count(topics.X_PST) > 200, timeout=60)
    # the probe's duty readers match the controller's writers on their own (discovery: 0-3 s)
    assert epc_graph.wait_for(lambda: all(probe.count(topics.DUTY[v]) for v in ("sl", "bl", "se", "be")), timeout=30)
    for _ in range(50):  # a set-point stream (100 Hz) to a held 6 mm
        probe.publish_x_ref(0.006)
        time.sleep(0.01)
    assert codes.wait_for(lambda c: c and c[-1]["P0805-31"]["level"] == 0)
    epc_graph.set_fault("x_drop", True)
    assert events.wait_for(lambda e: any(x["id"] == "x_drop" and x["state"] == "active" for x in e))
    assert codes.wait_for(lambda c: c and c[-1]["P0805-31"]["level"] == 2, timeout=5)
    n = probe.count(topics.X_PST)
    time.sleep(0.2)
    assert probe.count(topics.X_PST) == n  # the plant publishes no position
    assert [probe.array(topics.DUTY[v])[-1] for v in ("sl", "bl", "se", "be")] == [0.0] * 4  # valves closed
    epc_graph.set_fault("x_drop", False)
    assert codes.wait_for(lambda c: c and c[-1]["P0805-31"]["level"] == 1, timeout=5)  # passed, stored
    assert codes.last["P0805-31"]["status"] & 0x08  # confirmedDTC until cleared
