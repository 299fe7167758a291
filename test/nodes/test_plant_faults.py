"""A running plant survives solver failures: it holds its last valid state, keeps
publishing, says so on its log and /diagnostics, and integrates on once it can.

The failure is provoked with physically admissible inputs and a real parameter: M0 with a
solver step budget of 8 steps per 1 ms step period (``max_solver_steps:=8``; it starts and
rests within it, 1-6 steps per period) and both load valves opened: the armatures' flight
and their impacts on the stroke limit need more than 8 steps in some periods (offline, on
every opening instant tried: 4 failed periods within the first 6 ms, then within budget
again). That is the same path as any other SolverError (step size underflow).
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np

from epc_ros import topics
from epc_ros.nodes.diagnostics import ERROR
from epc_ros.nodes.plant import PlantNode
from epc_ros.testing import ros_args

PLANT = "/epc_plant: plant"


def test_solver_failure_is_held_reported_and_recovered(graph, diagnostics):
    """Budget spent on a valve opening: /diagnostics ERROR with the reason, the plant never
    stops publishing, the held state stays finite, and after the transient the solver
    integrates again (no failure in later windows, the chamber fills, the piston moves)."""
    probe = graph.probe()
    plant = graph.add(PlantNode, model="M0", max_solver_steps=8)
    assert graph.wait_for(lambda: len(diagnostics.of(PLANT)) >= 1, timeout=20)
    assert graph.wait_matched(list(probe.duty_pubs.values()))
    assert plant.health.failures == 0  # at rest within the budget
    probe.publish_duty(1.0, 1.0, 0.0, 0.0)
    assert graph.wait_for(lambda: plant.health.failures > 0, timeout=10)
    n = probe.count(topics.X_PST)

    def errors():
        return [s for _, s in diagnostics.of(PLANT) if s.level == bytes([ERROR]) and "solver" in s.message]
    assert graph.wait_for(lambda: bool(errors()), timeout=5)
    err = errors()[0]
    v = diagnostics.values(err)
    assert "step budget of 8 solver steps spent" in err.message and "M0" in err.message
    assert int(v["solver failures"]) >= 1 and v["solver step budget"] == "8"
    assert "step budget of 8" in v["last solver failure"]
    t_err = next(t for t, s in diagnostics.of(PLANT) if s is err)
    assert graph.wait_for(lambda: any(t > t_err and diagnostics.values(s)["solver failures"] == "0"
                                      for t, s in diagnostics.of(PLANT)), timeout=5)
    later = [s for t, s in diagnostics.of(PLANT) if t > t_err][-1]
    assert later.level != bytes([ERROR]) and diagnostics.values(later)["holding state"] == "false"
    assert not plant.health.holding
    assert probe.count(topics.X_PST) > n + 500  # stepped on throughout
    p_ch, x_pst = probe.array(topics.P_CH), probe.array(topics.X_PST)
    assert np.all(np.isfinite(p_ch)) and np.all(np.isfinite(x_pst))
    assert p_ch[-1] > 4e5 and x_pst[-1] > 5e-3  # the physics went on after the fault


def test_plant_process_logs_a_fault_once_and_exits_cleanly(graph):
    """As a process: one error line per fault (rate-limited), one recovery line, and a clean
    exit on SIGINT (status 0), with the failures in the shutdown summary."""
    proc = graph.spawn("plant", {"model": "M0", "max_solver_steps": 8})
    probe = graph.probe()
    assert graph.wait_for(lambda: probe.count(topics.X_PST) > 200, timeout=30)
    assert graph.wait_matched(list(probe.duty_pubs.values()))
    probe.publish_duty(1.0, 1.0, 0.0, 0.0)
    n = probe.count(topics.X_PST)
    assert graph.wait_for(lambda: probe.count(topics.X_PST) > n + 1000, timeout=20)
    assert graph.stop(proc) == 0
    out = proc.stdout.read()
    assert out.count("solver failure: M0: step budget of 8 solver steps spent") == 1, out
    assert out.count("solver recovered") == 1, out
    assert "Traceback" not in out and "failed solver steps" in out


def test_zero_solver_budget_is_refused_at_start(graph):
    """max_solver_steps:=0 ends in one line on stderr naming it and exit 2."""
    proc = subprocess.run([sys.executable, "-m", "epc_ros.nodes.plant", *ros_args({"max_solver_steps": 0})],
                          capture_output=True, text=True, timeout=60, env=graph.env)
    assert proc.returncode == 2
    assert "max_solver_steps" in proc.stderr and "Traceback" not in proc.stderr
