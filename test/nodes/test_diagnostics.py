"""/diagnostics of plant and controller: the levels by the documented thresholds (pure
Python), and the reports on the real graph (1 Hz, keys, rejected duty cycles)."""

from __future__ import annotations

import math
import time

import pytest

from epc_ros import topics
from epc_ros.nodes.controller import ControllerNode
from epc_ros.nodes.diagnostics import (
    ERROR,
    OK,
    THRESHOLDS,
    WARN,
    ControllerSample,
    PlantSample,
    SolverHealth,
    controller_status,
    plant_status,
)
from epc_ros.nodes.plant import PlantNode
from epc_ros.timing.deadlines import Lateness

PLANT_KEYS = {
    "state", "rate achieved [Hz]", "rate expected [Hz]", "steps published", "lateness p50 [ms]",
    "lateness p99 [ms]", "lateness max [ms]", "overruns", "overruns total", "dropped steps",
    "dropped steps total", "rejected duty cycles", "rejected duty cycles total", "solver steps per step",
    "solver steps per step max", "solver step budget", "solver failures", "solver failures total",
    "holding state", "last solver failure",
}
CONTROLLER_KEYS = {
    "rate achieved [Hz]", "updates total", "update cost p50 [ms]", "update cost p99 [ms]",
    "update cost max [ms]", "measurement age [ms]", "rejected inputs", "rejected inputs total",
    "active trouble codes (DM1)",
}


def _timing(steps: int, overruns: int = 0, dropped: int = 0, p99: float = 2e-4) -> Lateness:
    return Lateness(steps, 1e-4, p99, 2 * p99, overruns, dropped)


def _plant(wall: float, published: int, **kw) -> PlantSample:
    fields = dict(solver_steps=published, max_solver_steps=1, rejected_duty=0, failures=0, holding=False,
                  reason="", timing=_timing(published), state="stepping")
    fields.update(kw)
    return PlantSample(wall, published, **fields)


def _status(prev: PlantSample, cur: PlantSample, budget: int = 1000):
    return plant_status(prev, cur, expected_rate=1000.0, budget=budget)


# ---------------------------------------------------------------------- pure Python
def test_plant_ok_at_full_rate_with_every_key():
    """1000 steps in 1 s at 1 kHz, nothing late, rejected or failed: OK, all keys, figures."""
    s = _status(_plant(10.0, 5000), _plant(11.0, 6000, solver_steps=6200, max_solver_steps=3))
    assert s.level == OK and s.message == "stepping"
    assert {k for k, _ in s.values} == PLANT_KEYS
    assert s.value("rate achieved [Hz]") == "1000.0" and s.value("solver steps per step") == "1.20"
    assert s.value("lateness p99 [ms]") == "0.200" and s.value("holding state") == "false"


@pytest.mark.parametrize("change,level,words", [
    ({"published": 5850}, WARN, "step rate 850 Hz"),
    ({"published": 5400}, ERROR, "step rate 400 Hz"),
    ({"rejected_duty": 2}, WARN, "2 duty cycles rejected"),
    ({"timing": _timing(6000, overruns=60)}, WARN, "60 of 1000 steps more than one period late"),
    ({"timing": _timing(6000, dropped=3)}, WARN, "3 steps dropped"),
    ({"max_solver_steps": 501}, WARN, "501 solver steps in one step period (budget 1000)"),
    ({"failures": 4, "reason": "M0: step budget spent"}, ERROR, "4 solver failures in the last 1.0 s (recovered)"),
    ({"failures": 4, "holding": True, "reason": "M0: underflow"}, ERROR, "holding the last valid state: M0: underflow"),
])
def test_plant_levels_follow_the_thresholds(change, level, words):
    """Each documented threshold crossed gives its level and names itself in the message."""
    cur = {"published": 6000, **change}
    s = _status(_plant(10.0, 5000), _plant(11.0, **cur))
    assert s.level == level and words in s.message


def test_plant_just_inside_the_thresholds_is_ok():
    """At the thresholds (not beyond) the report stays OK: 900 Hz, 5 % overruns, half the budget."""
    th = THRESHOLDS
    cur = _plant(11.0, 5900, timing=_timing(5900, overruns=int(th.overrun_warn * 900)),
                 max_solver_steps=int(th.solver_warn * 1000))
    assert _status(_plant(10.0, 5000), cur).level == OK


def test_plant_worst_level_wins_and_other_modes_skip_the_rate():
    """A failure and a rejection together: ERROR naming the failure; no rate check in
    lockstep (expected_rate None) or while waiting to start; no lateness keys without a loop."""
    s = _status(_plant(10.0, 5000), _plant(11.0, 6000, rejected_duty=1, failures=1, reason="x"))
    assert s.level == ERROR and "solver failures" in s.message and "rejected" not in s.message
    slow = plant_status(_plant(10.0, 5000, timing=None), _plant(11.0, 5010, timing=None),
                        expected_rate=None, budget=1000)
    assert slow.level == OK and "lateness p99 [ms]" not in dict(slow.values)
    waiting = _status(_plant(10.0, 0, state="waiting"), _plant(11.0, 0, state="waiting"))
    assert waiting.level == OK and waiting.message == "waiting to start"


def test_solver_health_counts_faults_and_recovery():
    """fail() starts a fault once, ok() ends it once; the max is per step period and resets."""
    h = SolverHealth()
    assert not h.ok(3, 1) and h.take_max() == 3 and h.take_max() == 0
    assert h.fail("a") and not h.fail("b") and h.holding and h.failures == 2 and h.reason == "b"
    assert h.ok(40, 20) and not h.holding and h.take_max() == 2


def test_controller_levels():
    """Fresh measurements and cheap updates: OK; stale, none yet, costly or non-finite: WARN."""
    cost = Lateness(1000, 5e-5, 1e-4, 3e-4, 0, 0)
    prev = ControllerSample(10.0, 0, cost, 0, 9.99)
    ok = controller_status(prev, ControllerSample(11.0, 1000, cost, 0, 10.999), period=1e-3)
    assert ok.level == OK and {k for k, _ in ok.values} == CONTROLLER_KEYS
    assert ok.value("measurement age [ms]") == "1.000" and ok.value("update cost p99 [ms]") == "0.100"
    stale = controller_status(prev, ControllerSample(11.0, 1000, cost, 0, 10.5), period=1e-3)
    assert stale.level == WARN and "0.500 s old" in stale.message
    none = controller_status(prev, ControllerSample(11.0, 0, cost, 0, None), period=1e-3)
    assert none.level == WARN and none.value("measurement age [ms]") == "n/a"
    costly = Lateness(2000, 3e-4, 6e-4, 9e-4, 0, 0)
    assert "update cost p99 0.600 ms" in controller_status(
        prev, ControllerSample(11.0, 1000, costly, 0, 10.999), period=1e-3).message
    assert "3 non-finite" in controller_status(prev, ControllerSample(11.0, 1000, cost, 3, 10.999),
                                               period=1e-3).message
    dtc = controller_status(prev, ControllerSample(11.0, 1000, cost, 0, 10.999, ("U0101-87",)), period=1e-3)
    assert dtc.level == ERROR and "active trouble codes: U0101-87" in dtc.message
    assert dtc.value("active trouble codes (DM1)") == "U0101-87" and ok.value("active trouble codes (DM1)") == "none"


# ---------------------------------------------------------------------- on the graph
def test_plant_and_controller_report_at_1_hz_with_the_documented_keys(graph, diagnostics):
    """Both nodes publish on /diagnostics about once a second, named by their full node
    name, with every documented key; the plant's rate is near 1 kHz, nothing rejected."""
    reports = diagnostics
    plant = graph.add(PlantNode, model="M1")
    graph.add(ControllerNode)
    assert graph.wait_for(lambda: len(reports.of("/epc_controller: controller")) >= 4, timeout=20)
    plant_reports = reports.of("/epc_plant: plant")
    assert len(plant_reports) >= 4
    for name, keys in (("/epc_plant: plant", PLANT_KEYS), ("/epc_controller: controller", CONTROLLER_KEYS)):
        got = reports.of(name)
        t = [r[0] for r in got]
        periods = [b - a for a, b in zip(t, t[1:])]
        assert 0.7 < sorted(periods)[len(periods) // 2] < 1.3  # median period about 1 s
        assert {kv.key for kv in got[-1][1].values} == keys
    last = plant_reports[-1][1]
    v = reports.values(last)
    assert last.hardware_id == "epc_ros/M1" and v["state"] == "stepping"
    assert 700.0 < float(v["rate achieved [Hz]"]) < 1300.0 and v["rate expected [Hz]"] == "1000"
    assert v["rejected duty cycles total"] == "0" and v["solver failures total"] == "0"
    assert int(v["steps published"]) <= plant.n_steps
    assert math.isfinite(float(v["lateness p99 [ms]"]))
    assert last.level in (bytes([OK]), bytes([WARN]))  # WARN only from load (late steps)
    ctrl = reports.values(reports.of("/epc_controller: controller")[-1][1])
    assert float(ctrl["updates total"]) > 1000 and float(ctrl["measurement age [ms]"]) < 100.0


def test_rejected_duty_cycles_make_the_plant_warn(graph, diagnostics):
    """NaN and 1.5 on a duty topic: counted, the plant WARNs naming them, keeps stepping,
    and goes back to no rejections in a later window."""
    reports = diagnostics
    probe = graph.probe()
    plant = graph.add(PlantNode, model="M1")
    name = "/epc_plant: plant"
    assert graph.wait_for(lambda: len(reports.of(name)) >= 2, timeout=20)
    assert graph.wait_matched(list(probe.duty_pubs.values()))
    sent_at = time.monotonic()
    probe.publish_duty(math.nan, 0.0, 0.0, 0.0)
    # real-time inputs keep the latest value: the second sample goes out once the first was taken
    assert graph.wait_for(lambda: plant.n_bad_duty >= 1, timeout=10)
    probe.publish_duty(0.0, 1.5, 0.0, 0.0)
    assert graph.wait_for(lambda: plant.n_bad_duty >= 2, timeout=10)

    def warned():
        return [s for t, s in reports.of(name) if t > sent_at and "duty cycles rejected" in s.message]
    assert graph.wait_for(lambda: bool(warned()), timeout=5)
    assert all(s.level in (bytes([WARN]), bytes([ERROR])) for s in warned())
    n = probe.count(topics.X_PST)
    assert graph.wait_for(lambda: any(
        t > sent_at + 1.5 and reports.values(s)["rejected duty cycles"] == "0" for t, s in reports.of(name)), timeout=5)
    after = [reports.values(s) for t, s in reports.of(name) if t > sent_at]
    assert sum(int(v["rejected duty cycles"]) for v in after) == 2  # each counted once, in its window
    assert after[-1]["rejected duty cycles total"] == "2"
    assert graph.wait_for(lambda: probe.count(topics.X_PST) > n + 500, timeout=10)  # still stepping
