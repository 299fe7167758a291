"""The ECU on the graph in lockstep decides as offline (issue 23): a fault scenario on the
plant of a composed lockstep loop (``epc-loop``) raises the same trouble codes, each first
failing at the same step, as ``run_closed_loop(..., faults=, ecu=)`` of the same file."""

from __future__ import annotations

from pathlib import Path

import pytest

from epc_ros import topics
from epc_ros.control import PositionController, run_closed_loop
from epc_ros.control.profiles import XRefProfile
from epc_ros.ecu import EcuParams
from epc_ros.faults import load_scenario
from epc_ros.models import make_model

MANOEUVRE = Path(__file__).resolve().parents[2] / "launch_scripts" / "manoeuvres" / "clutch_engagement.csv"
T_END = 1.2
DT = 1e-3
SCENARIOS = {
    # the position sensor reads 20 mm high from 0.6 s: out of the plausible range while at 15 mm
    "position_bias": "faults:\n  - {id: x_bias, kind: bias, target: x_pst, bias: 0.02, trigger: {at: 0.6}}\n",
}


def offline_first_failures(scenario: Path) -> dict[str, float]:
    """Each code's first testFailed time [s] in the offline ECU loop."""
    res = run_closed_loop(make_model("M1"), PositionController(), XRefProfile.from_csv(MANOEUVRE), T_END, DT,
                          faults=load_scenario(scenario), ecu=EcuParams())
    first: dict[str, float] = {}
    for change in res.codes:
        if change.status & 0x01:
            first.setdefault(change.code, change.t)
    return first


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_lockstep_codes_and_detection_steps_equal_offline(graph, tmp_path, name):
    scenario = tmp_path / "faults.yaml"
    scenario.write_text(SCENARIOS[name])
    expected = offline_first_failures(scenario)
    assert expected, "the scenario raises no code offline: it tests nothing"
    probe = graph.probe(record=[topics.X_PST])
    codes = graph.trouble_codes()
    graph.spawn("loop", {"model": "M1", "clock_mode": "sim", "lockstep": True, "t_end": T_END,
                         "file": str(MANOEUVRE), "faults_file": str(scenario),
                         "wait_for_subscribers": 2, "start_delay": 2.0})  # probe; the recorder of /epc/dtc
    n = round(T_END / DT) + 1
    assert graph.wait_for(lambda: probe.count(topics.X_PST) == n, timeout=90), probe.count(topics.X_PST)
    assert codes.wait_for(lambda c: c and all(c[-1].get(code, {}).get("values", {}).get("first_failed")
                                              for code in expected), timeout=5), codes.last
    last = codes.last
    got = {code: float(v["values"]["first_failed"]) for code, v in last.items() if v["values"]["first_failed"]}
    print(f"{name}: offline {expected}, lockstep {got}")
    assert set(got) == set(expected), (got, expected)
    for code, t in expected.items():
        assert abs(got[code] - t) <= DT + 1e-9, (code, got[code], t)
