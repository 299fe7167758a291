"""The plausibility and flow monitors in the closed loop (M1 plant, controller and ECU at 1 kHz): each fault
detected within its target from its manifestation, the degraded modes, and no code in nominal runs over the
operating range."""

from __future__ import annotations

import numpy as np
import pytest
from ecu_loop import manifested, operating_point, random_profile, run_loop

from epc_ros.control.closed_loop import speed_curves
from epc_ros.control.profiles import from_knots
from epc_ros.ecu import EcuParams, EcuSupervisor
from epc_ros.ecu._kernels import NONE, PREFAILED, PREPASSED, frozen_check, rate_check
from epc_ros.ecu.dtc import Report
from epc_ros.ecu.monitors import rate_bounds
from epc_ros.ecu.supervisor import (
    CLOSED,
    EXHAUST_FLOW_LOW,
    LEAK,
    LOAD_FLOW_LOW,
    POSITION_FROZEN,
    POSITION_RATE,
    PRESSURE_FROZEN,
    SUPPLY_LOST,
    reallocate,
    valve_code,
)
from epc_ros.faults import parse_scenario
from epc_ros.models import Disturbances, Parameters, make_model

T_FAULT = 0.5
PROFILE = from_knots([(0.0, 0.0), (0.1, 0.0), (0.101, 0.010), (0.45, 0.010), (0.75, 0.004), (0.95, 0.004),
                      (0.951, 0.012), (1.15, 0.012), (1.35, 0.002), (1.6, 0.002)], name="moves")
"""Steps, holds and 20-50 mm/s ramps both ways: every valve is used alone and with its partner."""


def fault_run(fault: dict, t_end: float = 1.6, at: float = T_FAULT):
    """The faulted and the nominal run of PROFILE; (run, first manifestation [s] or None)."""
    sc = parse_scenario({"faults": [{"id": "f", "trigger": {"at": at}, **fault}]})
    faulted = run_loop(PROFILE, t_end, faults=sc)
    nominal = run_loop(PROFILE, t_end)
    assert not nominal.first, nominal.first
    return faulted, manifested(faulted, nominal)


def test_the_rate_bounds_hold_the_open_loop_stroke_at_full_supply():
    """M1 at p_sup_max with all valves of a side open stays within the position rate bound; the bound is
    not vacuous (below three times the fastest stroke)."""
    p = Parameters()
    params = EcuParams()
    bounds = rate_bounds(p, Disturbances(), params.p_sup_max, params.rate_margin)
    _, v_up, _, v_down = speed_curves(make_model("M1", d=Disturbances(p_sup=params.p_sup_max)))
    fastest = max(np.abs(v_up).max(), np.abs(v_down).max())
    assert fastest < bounds.v_max < 3.0 * fastest
    higher = rate_bounds(p, Disturbances(), 2.0 * params.p_sup_max, params.rate_margin)
    assert higher.v_max > bounds.v_max and higher.dp_max > bounds.dp_max


def test_rate_and_frozen_monitors_report_per_sample():
    """A step beyond the bound is PREFAILED, within it PREPASSED (over at least dt_min: a burst of samples);
    a frozen value is PREFAILED only while it must move and PREPASSED once it moves."""
    state = np.full(2, np.nan)
    checks = [(0.0, 0.0, NONE), (1e-3, 0.5e-4, PREPASSED), (2e-3, 0.5e-4 + 2e-4, PREFAILED),
              (2.1e-3, 0.5e-4 + 2e-4 + 0.9e-4, PREPASSED)]  # the last: a burst, one step's change
    for t, y, expected in checks:
        assert rate_check(state, 0, 0.1, 1e-3, t, y) == expected
    state = np.full(1, np.nan)
    for y, must_move, expected in [(1.0, False, (PREPASSED, False)), (1.0, False, (NONE, True)),
                                   (1.0, True, (PREFAILED, True)), (1.0 + 1e-12, True, (PREPASSED, False))]:
        assert frozen_check(state, 0, 0.0, must_move, y) == expected


def test_three_implausible_rates_close_the_valves_and_the_law_restarts_after():
    """A single jump (a bias's onset) raises nothing; rate_samples jumps in a row raise P0806-27 and close
    the valves; good samples pass it and the law restarts."""
    ecu = EcuSupervisor()
    x, t = 0.005, 0.0
    for _ in range(5):
        ecu.sample(t, 3e5, x)
        t += 1e-3
    ecu.sample(t, 3e5, x + 0.002)
    assert not ecu.memory.active(POSITION_RATE)
    for k in range(3):
        t += 1e-3
        ecu.sample(t, 3e5, x + (0.004 if k % 2 == 0 else 0.0))
    assert ecu.memory.active(POSITION_RATE) and ecu.command((0.3, 0.0, 0.0, 0.0)) == CLOSED
    for _ in range(4):
        t += 1e-3
        ecu.sample(t, 3e5, x)
    assert not ecu.memory.active(POSITION_RATE) and ecu.take_reset()


@pytest.mark.parametrize("target, code, target_s", [
    ("x_pst", POSITION_FROZEN, 0.030),
    ("p_ch", PRESSURE_FROZEN, 0.030),
])
def test_a_frozen_sensor_is_detected_within_30_ms_of_its_manifestation(target, code, target_s):
    """A stuck sensor during a move: its code, and no flow code (the flow monitors skip a sample that did not
    move), within 30 ms of the first 0.5 mm / 0.3 bar deviation."""
    run, t_m = fault_run({"kind": "stuck", "target": target}, t_end=1.0, at=0.72)
    assert set(run.first) == {code}, run.first
    assert t_m is not None and run.first[code] - t_m <= target_s


def test_a_frozen_position_closes_the_valves():
    """Frozen x_pst: the safe state, all valves closed, from the detection on."""
    run, _ = fault_run({"kind": "stuck", "target": "x_pst"}, t_end=0.9, at=0.72)
    k = int(round(run.first[POSITION_FROZEN] / 1e-3))
    assert all(u == CLOSED for u in run.duty[k:])


@pytest.mark.parametrize("fault, code, side", [
    ({"kind": "stuck_closed", "target": "sl"}, valve_code("sl", "stuck_closed"), LOAD_FLOW_LOW),
    ({"kind": "stuck_closed", "target": "bl"}, valve_code("bl", "stuck_closed"), LOAD_FLOW_LOW),
    ({"kind": "stuck_closed", "target": "se"}, valve_code("se", "stuck_closed"), EXHAUST_FLOW_LOW),
    ({"kind": "stuck_closed", "target": "be"}, valve_code("be", "stuck_closed"), EXHAUST_FLOW_LOW),
    ({"kind": "area_factor", "target": "bl", "factor": 0.4}, valve_code("bl", "clogged"), LOAD_FLOW_LOW),
    ({"kind": "area_factor", "target": "be", "factor": 0.4}, valve_code("be", "clogged"), EXHAUST_FLOW_LOW),
    ({"kind": "stuck_open", "target": "sl"}, valve_code("sl", "stuck_open"), EXHAUST_FLOW_LOW),
    ({"kind": "stuck_open", "target": "bl"}, None, EXHAUST_FLOW_LOW),
    ({"kind": "supply_lost", "target": "supply"}, SUPPLY_LOST, LOAD_FLOW_LOW),
    ({"kind": "leak", "target": "chamber", "area": 5e-7}, LEAK, LOAD_FLOW_LOW),
])
def test_valve_and_supply_faults_are_detected_within_100_ms_of_their_manifestation(fault, code, side):
    """A code within 100 ms of the fault's manifestation (or before it): the side's flow code while the
    valves of that side open together (the split is not determined then), the isolated one by the end (None:
    PROFILE never tells it apart, docs/ecu.md)."""
    run, t_m = fault_run(fault)
    assert run.first and set(run.first) <= {code, side}, run.first
    assert code is None or code in run.first
    first = min(run.first.values())
    assert first >= T_FAULT
    if t_m is not None:
        assert first - t_m <= 0.1


def test_a_supply_loss_closes_the_load_valves_and_exhaust_still_works():
    """Supply lost: from the detection on the load valves stay closed (they would vent the chamber into the
    supply line) and the piston still follows the set-point down to 2 mm."""
    run, _ = fault_run({"kind": "supply_lost", "target": "supply"})
    k = int(round(run.first[SUPPLY_LOST] / 1e-3)) + 1  # raised in update(), after that step's command
    assert all(u[0] == u[1] == 0.0 for u in run.duty[k:])
    assert abs(run.x_pst[-1] - 0.002) < 0.5e-3


def test_a_stuck_closed_supply_valve_fills_through_the_other():
    """sl stuck closed: the law's small-valve flow goes to bl (same flow area), the piston follows."""
    run, _ = fault_run({"kind": "stuck_closed", "target": "sl"})
    k = int(round(run.first[valve_code("sl", "stuck_closed")] / 1e-3)) + 1
    assert all(u[0] == 0.0 for u in run.duty[k:]) and any(u[1] > 0.0 for u in run.duty[k:])
    assert abs(run.x_pst[int(1.14 / 1e-3)] - 0.012) < 0.5e-3


@pytest.mark.parametrize("code, law, expected", [
    (valve_code("sl", "stuck_closed"), (0.5, 0.0, 0.0, 0.0), "bl carries sl's area"),
    (valve_code("se", "stuck_closed"), (0.0, 0.0, 1.0, 0.5), "be carries se's area"),
    (SUPPLY_LOST, (1.0, 0.5, 0.0, 0.0), "load valves closed"),
    (POSITION_FROZEN, (0.0, 0.0, 1.0, 0.0), "all closed"),
])
def test_degraded_modes_reallocate_or_close(code, law, expected):
    """command(): each code's documented reaction on the law's duty cycles."""
    ecu = EcuSupervisor()
    ecu.memory.report(code, 0.0, Report.FAILED)
    u = ecu.command(law)
    p = Parameters()
    A = [p.A_eff(v) for v in ("sl", "bl", "se", "be")]
    if expected == "bl carries sl's area":
        assert u[0] == 0.0 and u[1] * A[1] == pytest.approx(law[0] * A[0])
    elif expected == "be carries se's area":
        assert u[2] == 0.0 and u[3] == pytest.approx(min(1.0, (law[2] * A[2] + law[3] * A[3]) / A[3]))
    elif expected == "load valves closed":
        assert u == (0.0, 0.0, 0.0, 0.0)
    else:
        assert u == CLOSED


def test_reallocation_keeps_the_flow_area_of_a_clogged_valve_side():
    """A clogged small valve (factor 0.5) opens twice as far; the rest goes to the big one."""
    small, big = reallocate(0.3, 0.0, 1.0, 5.0, 0.5, 1.0)
    assert (small, big) == pytest.approx((0.6, 0.0))
    small, big = reallocate(1.0, 0.2, 1.0, 5.0, 0.5, 1.0)
    assert small == 1.0 and big == pytest.approx((1.0 + 1.0 - 0.5) / 5.0)


@pytest.mark.parametrize("seed", range(4))
def test_no_code_in_nominal_runs_over_the_operating_range(seed):
    """Seeded random profiles (holds, ramps 2-100 mm/s, steps) at p_sup 6-10 bar, T_amb 263-313 K, U_sup 12/24 V
    on M1: no code raised (6 runs per seed)."""
    for i in range(6):
        rng = np.random.default_rng([seed, i])
        d = operating_point(rng)
        run = run_loop(random_profile(rng, 1.5), 1.5, d=d)
        assert not run.first, (i, d, run.first)


def test_no_code_in_nominal_m0_runs_with_the_signal_monitors():
    """M0 (the flow monitors off: its valves are not M1's): rate and frozen monitors raise nothing."""
    params = EcuParams(flow_monitors="off")
    for i in range(3):
        rng = np.random.default_rng([99, i])
        d = operating_point(rng)
        run = run_loop(random_profile(rng, 1.5), 1.5, model="M0", d=d, params=params)
        assert not run.first, (i, d, run.first)
