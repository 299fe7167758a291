"""The plant node: agreement with the offline simulation, bad inputs, refused parameters."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

from epc_ros import topics
from epc_ros.models import Model, make_model
from epc_ros.models.parameters import load_parameter_file, split_overrides
from epc_ros.nodes.plant import SIM_EPOCH_NS, PlantNode
from epc_ros.nodes.replay import ReplayNode
from epc_ros.simulation import Stepper, reference_clutch_cycle, simulate

TOL = {"M0": 1e-2, "M1": 1e-4}
"""Lockstep plant vs offline simulate(): max error / signal range. Both use the same
stepper (rtol 1e-4) but end steps at different times (the plant at every 1 ms step,
simulate at the schedule's rows); M0's stick/slip and valve events amplify that."""


CALIBRATED = Path(__file__).resolve().parents[2] / "bags" / "calibration" / "M1_calibrated.yaml"
"""The committed calibrated M1 (under the coil law: the reference cycle's se at 0.3 is just above pull-in)."""


def plant_model(model: str, params_file: str = "") -> Model:
    """The model a plant with ``model`` and ``model_params_file`` steps."""
    return make_model(model, *split_overrides(load_parameter_file(params_file))) if params_file else make_model(model)


def offline_per_step(model: Model, t_end: float, rate_hz: float = 1000.0) -> np.ndarray:
    """Outputs [p_ch, x_pst] of the plant's engine driven offline exactly as the plant is:
    one Stepper, advance_to(k / rate_hz) with the duty cycles in force at the step start."""
    schedule = reference_clutch_cycle()
    stepper = Stepper(model)
    out = [stepper.model.outputs(stepper.x)]
    for k in range(round(t_end * rate_hz)):
        stepper.advance_to((k + 1) * (1.0 / rate_hz), schedule.at(k / rate_hz))
        out.append(stepper.model.outputs(stepper.x))
    return np.array(out)


@pytest.mark.parametrize("model,t_end,params_file", [("M0", 0.7, ""), ("M1", 1.2, ""), ("M1", 1.2, str(CALIBRATED))],
                         ids=["M0", "M1", "M1 calibrated"])
def test_lockstep_outputs_match_offline_simulation(graph, duty_csv, model, t_end, params_file):
    """Lockstep outputs equal the offline per-step run bit for bit, and simulate() within TOL."""
    probe = graph.probe()
    graph.add(PlantNode, model=model, clock_mode="sim", lockstep=True, t_end=t_end, model_params_file=params_file,
              wait_for_subscribers=2, start_delay=0.2)  # probe and replay
    graph.add(ReplayNode, file=str(duty_csv), lockstep=True)
    n = round(t_end * 1000) + 1
    assert graph.wait_for(lambda: probe.count(topics.X_PST) >= n, timeout=60)
    t, p_ch, x_pst = probe.outputs(rate_hz=1000.0)
    ref = simulate(plant_model(model, params_file), reference_clutch_cycle(), t_end)
    assert t.size == ref.t.size == n
    assert np.ptp(ref.x_pst) > 5e-3  # the manoeuvre really moves the piston
    np.testing.assert_array_equal(np.column_stack([p_ch, x_pst]), offline_per_step(plant_model(model, params_file), t_end))
    assert np.max(np.abs(p_ch - ref.p_ch)) <= TOL[model] * np.ptp(ref.p_ch)
    assert np.max(np.abs(x_pst - ref.x_pst)) <= TOL[model] * np.ptp(ref.x_pst)
    state = probe.array(topics.STATE)
    assert state.shape == (n, len(ref.state_names))
    # the stamped outputs: the same values, stamped with the step's time on /clock's epoch
    stamps, x_stamped = probe.stamped(topics.JOINT_STATES)
    p_stamps, p_stamped = probe.stamped(topics.CHAMBER_PRESSURE)
    np.testing.assert_array_equal(stamps, SIM_EPOCH_NS + np.arange(n) * 1_000_000)
    np.testing.assert_array_equal(p_stamps, stamps)
    np.testing.assert_array_equal(x_stamped, x_pst)
    np.testing.assert_array_equal(p_stamped, p_ch)


@pytest.mark.realtime
def test_wall_clock_plant_keeps_simulated_time(graph):
    """On the wall clock the plant steps the grid k dt on absolute deadlines: no drift
    accumulates, a step is never staler than max_catch_up periods, whatever the load."""
    probe = graph.probe()
    plant = graph.add(PlantNode, model="M1")
    log: list[tuple[float, float]] = []
    publish = plant._publish
    plant._publish = lambda stamp_ns: (log.append((time.monotonic(), plant.stepper.t)), publish(stamp_ns))
    assert graph.wait_for(lambda: len(log) > 1500, timeout=20)
    wall, sim = np.array(log[:1500]).T
    k = np.round(sim / 1e-3)
    np.testing.assert_allclose(sim, k * 1e-3, rtol=0.0, atol=1e-12)  # on the grid
    assert np.all(np.diff(k) >= 1) and np.sum(np.diff(k) - 1) <= plant.timing().dropped
    assert np.all(wall - plant.loop.grid.wall0 >= sim)  # published after its deadline
    assert plant.timing().late_max < (plant.max_catch_up + 0.5) * 1e-3  # never staler than the catch-up bound
    # a subscriber sees them too (its executor may lag the publisher by a few messages under load)
    assert graph.wait_for(lambda: probe.count(topics.X_PST) >= 1500, timeout=10)
    # stamped with the step's deadline on the node clock: t_k after the start, exactly k dt apart
    assert graph.wait_for(lambda: probe.count(topics.JOINT_STATES) >= 1500, timeout=10)
    stamps, _ = probe.stamped(topics.JOINT_STATES)
    steps = (stamps - plant._epoch_ns) / 1e6
    np.testing.assert_array_equal(steps, np.round(steps))
    assert np.all(np.diff(steps) >= 1)
    received_ns = (np.asarray(probe.received_at[topics.JOINT_STATES][:stamps.size]) - plant.loop.grid.wall0) * 1e9
    assert np.all(received_ns + 2e6 >= stamps - plant._epoch_ns)  # received after its deadline (2 ms: clock drift)


@pytest.mark.realtime
def test_wall_clock_plant_runs_the_coil_law_of_the_calibrated_m1(graph):
    """The committed calibrated M1 (valve_coils = 1) on the wall clock: a held sl duty of 0.25,
    below the small valve's pull-in (0.30), passes no air; 0.5 opens the valve and fills."""
    probe = graph.probe()
    plant = graph.add(PlantNode, model="M1", model_params_file=str(CALIBRATED))
    assert plant.stepper.model.valve_coils is not None
    assert graph.wait_matched(list(probe.duty_pubs.values()))
    probe.publish_duty(0.25, 0.0, 0.0, 0.0)
    assert graph.wait_for(lambda: plant.u[0] == 0.25, timeout=5)
    n0 = probe.count(topics.P_CH)
    assert graph.wait_for(lambda: probe.count(topics.P_CH) > n0 + 300, timeout=20)
    assert np.max(probe.array(topics.P_CH)[n0:]) == pytest.approx(plant.stepper.model.d.p_amb, abs=1.0)
    probe.publish_duty(0.5, 0.0, 0.0, 0.0)
    assert graph.wait_for(lambda: plant.u[0] == 0.5, timeout=5)
    n1 = probe.count(topics.P_CH)
    assert graph.wait_for(lambda: probe.count(topics.P_CH) > n1 + 300, timeout=20)
    assert probe.array(topics.P_CH)[-1] > 1.1e5


def test_plant_survives_bad_duty_burst(graph):
    """NaN, inf, 2.0 and -1 duty cycles never reach the model; the plant keeps stepping.

    Real-time duty inputs keep only the latest value (a burst coalesces), so the test
    counts rejections as they are taken, not the messages sent."""
    probe = graph.probe()
    plant = graph.add(PlantNode, model="M1")
    assert graph.wait_for(lambda: probe.count(topics.X_PST) > 10, timeout=10)
    assert graph.wait_matched(list(probe.duty_pubs.values()))
    bad = [math.nan, math.inf, -math.inf, 2.0, -1.0]
    for _ in range(40):
        for v in bad:
            probe.publish_duty(v, v, v, v)
    assert graph.wait_for(lambda: plant.n_bad_duty >= 4, timeout=10)  # at least the last of each valve
    n = probe.count(topics.X_PST)
    assert graph.wait_for(lambda: probe.count(topics.X_PST) > n + 100, timeout=10)
    np.testing.assert_array_equal(plant.u, np.zeros(4))
    assert plant.latch.changes == 0
    p_ch = probe.array(topics.P_CH)
    assert np.all(np.isfinite(p_ch)) and abs(p_ch[-1] - 1e5) < 1.0  # still exhausted at p_amb
    probe.publish_duty(1.0, 0.0, 0.0, 0.0)
    assert graph.wait_for(lambda: plant.u[0] == 1.0, timeout=5)
    assert graph.wait_for(lambda: probe.array(topics.P_CH)[-1] > 1.05e5, timeout=5)


@pytest.mark.realtime
def test_an_error_in_the_stepping_thread_ends_the_plant_with_status_1(graph):
    """A wall-clock plant whose stepping thread fails (here its publish raises) is done with exit
    status 1 and says why, rather than staying on the graph with no thread stepping."""
    probe = graph.probe()
    plant = graph.add(PlantNode, model="M1")
    assert graph.wait_for(lambda: probe.count(topics.X_PST) > 10, timeout=10)
    assert not plant.done and plant.exit_status == 0

    def broken(stamp_ns: int) -> None:
        raise RuntimeError("publish broke")
    plant._publish = broken
    assert graph.wait_for(lambda: plant.done, timeout=5)
    assert plant.exit_status == 1
    assert isinstance(plant.loop.error, RuntimeError) and not plant.loop.running


def test_impossible_disturbance_is_refused_with_reason(graph):
    """p_sup=-1 is refused with a reason, the old value kept; a valid change reaches the model."""
    plant = graph.add(PlantNode, model="M1")
    graph.probe()
    (res,) = graph.set_parameters("epc_plant", p_sup=-1.0)
    assert not res.successful and "p_sup" in res.reason
    assert plant.get_parameter("p_sup").value == 9.5e5
    assert plant.stepper.model.d.p_sup == 9.5e5
    (res,) = graph.set_parameters("epc_plant", p_sup=8.0e5)
    assert res.successful and plant.conditions["p_sup"] == "800000.0"
    assert graph.wait_for(lambda: plant.stepper.model.d.p_sup == 8.0e5, timeout=5)  # at the next step


def test_plant_takes_parameter_overrides_from_yaml_file(graph, tmp_path):
    """model_params_file overrides parameters and sets disturbance defaults; both reach the model."""
    path = tmp_path / "calibrated.yaml"
    path.write_text("parameters:\n  A_eff_sl: 1.0e-6\n  k_pst: 2000.0\ndisturbances:\n  p_sup: 8.0e5\n")
    plant = graph.add(PlantNode, model="M1", model_params_file=str(path))
    assert plant.stepper.model.p.A_eff_sl == 1.0e-6 and plant.stepper.model.p.k_pst == 2000.0
    assert plant.get_parameter("p_sup").value == 8.0e5 and plant.stepper.model.d.p_sup == 8.0e5
    assert plant.conditions["k_pst"] == "2000.0"


def test_duty_received_before_the_start_holds_from_step_0(graph):
    """A duty cycle that arrives while the wall-clock plant waits to start is in force from step 0."""
    probe = graph.probe()
    plant = graph.add(PlantNode, model="M1", wait_for_subscribers=1, start_delay=2.0)
    assert graph.wait_matched(list(probe.duty_pubs.values()))
    assert plant.loop is None  # still waiting
    probe.publish_duty(1.0, 0.0, 0.0, 0.0)
    assert graph.wait_for(lambda: plant.u[0] == 1.0, timeout=5) and plant.loop is None
    assert graph.wait_for(lambda: probe.count(topics.P_CH) > 50, timeout=10)
    assert probe.array(topics.P_CH)[50] > 1.05e5 and plant.u[0] == 1.0  # loading from the start


@pytest.mark.parametrize("bad", [{"rate_hz": 1e7}, {"rate_hz": 0.0}, {"t_end": -1.0},
                                 {"real_time_factor": 0.0}, {"lockstep_timeout": -1.0},
                                 {"max_catch_up": 0}, {"clock_mode": "wall"}])
def test_absurd_start_parameters_are_refused_with_the_name(graph, bad):
    """A nonsensical start-up parameter is a ParameterError naming it, not a node that misbehaves."""
    from epc_ros.models.parameters import ParameterError

    with pytest.raises(ParameterError, match=next(iter(bad))):
        graph.add(PlantNode, model="M1", **bad)
