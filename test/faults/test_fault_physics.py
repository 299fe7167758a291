"""Physical faults per kind on M0, M1 and M2: valves, leak, supply (docs/faults.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from epc_ros.control.closed_loop import hold_state
from epc_ros.models import VALVES, make_model
from epc_ros.models.clutch import chamber_volume
from epc_ros.models.faults import ModelFaults
from epc_ros.models.orifice import signed_flow

NOMINAL_RUN_P_RISE = 5e4
"""A load valve open for 0.2 s raises p_ch by more than this [Pa] (nominal, every model; sl alone: ~0.9 bar on M0)."""


def _mass(run, name: str) -> np.ndarray:
    """Chamber air mass [kg] along a run: M0's state, M1/M2's p V / (R T_amb) (isothermal)."""
    tr, m = run.trace, make_model(name)
    if "m_ch" in tr.state_names:
        return tr.state("m_ch")
    V = chamber_volume(tr.state("x_pst"), m.p.V_d, m.p.A_pst)
    return tr.state("p_ch") * V / (m.p.R * m.d.T_amb)


def _temperature(run, name: str) -> np.ndarray:
    """Chamber gas temperature [K]: M0's ideal-gas T_ch, T_amb for M1/M2."""
    tr, m = run.trace, make_model(name)
    if "m_ch" not in tr.state_names:
        return np.full(tr.t.size, m.d.T_amb)
    V = chamber_volume(tr.state("x_pst"), m.p.V_d, m.p.A_pst)
    return tr.state("p_ch") * V / (tr.state("m_ch") * m.p.R)


@pytest.mark.parametrize("valve", ["sl", "bl"])
def test_stuck_closed_supply_valve_passes_nothing(model_name, valve, scenario, held):
    """A load valve stuck closed and commanded fully open moves no air: the chamber mass stays
    exactly where it was and the piston at rest; the nominal valve fills the chamber."""
    duty = [1.0 if v == valve else 0.0 for v in VALVES]
    run = held(model_name, duty, scenario({"id": "s", "kind": "stuck_closed", "target": valve}), 0.2)
    m = _mass(run, model_name)
    assert np.all(m == m[0])
    assert np.all(run.x_pst_true == 0.0)
    nominal = held(model_name, duty, scenario(), 0.2)
    assert nominal.p_ch_true[-1] - nominal.p_ch_true[0] > NOMINAL_RUN_P_RISE


@pytest.mark.parametrize("valve", ["se", "be"])
def test_stuck_closed_exhaust_valve_holds_the_pressure(model_name, valve, scenario, held):
    """An exhaust valve stuck closed and commanded open lets no air out of a charged chamber."""
    duty = [1.0 if v == valve else 0.0 for v in VALVES]
    x0 = hold_state(make_model(model_name), 0.010)
    run = held(model_name, duty, scenario({"id": "s", "kind": "stuck_closed", "target": valve}), 0.1, x0=x0)
    m = _mass(run, model_name)
    assert np.all(m == m[0])
    nominal = held(model_name, duty, scenario(), 0.1, x0=x0)
    assert _mass(nominal, model_name)[-1] < 0.99 * m[0]


@pytest.mark.parametrize("valve", VALVES)
def test_stuck_open_valve_flows_at_its_full_area_uncommanded(model_name, valve):
    """A valve stuck open passes, with every command 0, the orifice flow of its full area at
    the first instant: M0 alpha pi d^2/4 (eq. 25), M1/M2 A_eff (A6)."""
    j = VALVES.index(valve)
    stuck = ModelFaults(stuck_open=tuple(k == j for k in range(4)))
    nominal = make_model(model_name)
    x0 = hold_state(nominal, 0.010)
    m = make_model(model_name, faults=stuck)
    p, d = m.p, m.d
    A = p.alpha * math.pi * p.valve(valve, "d") ** 2 / 4.0 if model_name == "M0" else p.A_eff(valve)
    p_ch = float(x0[list(m.state_names).index("p_ch")])
    T_up = d.T_sup if model_name == "M0" else d.T_amb
    if j < 2:  # load: supply -> chamber
        expected = signed_flow(A, d.p_sup, T_up, p_ch, d.T_amb, p.kappa, p.R)
    else:  # exhaust: chamber -> ambient (the chamber at T_amb in the hold state)
        expected = -signed_flow(A, p_ch, d.T_amb, d.p_amb, d.T_amb, p.kappa, p.R)
    u = np.zeros(4)
    mode = m.mode(x0, u)
    if model_name == "M0":
        flow = m.rhs(x0, u, mode)[12]
        assert nominal.rhs(x0, u, mode)[12] == 0.0
    else:
        flow = m.sigma(u, p_ch)
        assert nominal.sigma(u, p_ch) == 0.0
    assert flow == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("factor", [0.0, 0.25, 0.5])
def test_area_factor_scales_a_choked_flow(model_name, factor, scenario, held):
    """A clogged valve (area factor f) passes f times the nominal flow while the flow is
    choked (linear in the area): the first step's mass gain of a full bl opening."""
    duty = [0.0, 1.0, 0.0, 0.0]
    clog = held(model_name, duty, scenario({"id": "c", "kind": "area_factor", "target": "bl", "factor": factor}),
                0.02, dt=1e-4)
    nominal = held(model_name, duty, scenario(), 0.02, dt=1e-4)
    if model_name == "M0":  # the armature takes ~2 ms to lift; compare the flow rates at one instant
        m0, mf = make_model("M0"), make_model("M0", faults=ModelFaults(area_factor=(1.0, factor, 1.0, 1.0)))
        x = nominal.trace.states[-1]
        u = np.array(duty)
        assert mf.rhs(x, u, mf.mode(x, u))[12] == pytest.approx(factor * m0.rhs(x, u, m0.mode(x, u))[12], rel=1e-12)
    else:
        g_nom = _mass(nominal, model_name)[1] - _mass(nominal, model_name)[0]
        g_clog = _mass(clog, model_name)[1] - _mass(clog, model_name)[0]
        assert g_clog == pytest.approx(factor * g_nom, rel=2e-3, abs=1e-15)


def test_leak_empties_the_chamber_at_the_orifice_rate(model_name, scenario, held):
    """With all valves closed, a leak of effective area A takes exactly the orifice's mass
    flow out of the chamber: m(0) - m(T) = int mdot_leak dt to 1e-6 (trapezoid on 0.1 ms),
    the first rate is the choked flow A p sqrt(kappa/(R T)) (2/(kappa+1))^((kappa+1)/(2(kappa-1))),
    and the pressure falls."""
    A = 1e-6
    m = make_model(model_name)
    p, d = m.p, m.d
    x0 = hold_state(m, 0.010)
    run = held(model_name, [0, 0, 0, 0], scenario({"id": "k", "kind": "leak", "target": "chamber", "area": A}),
               0.5, x0=x0, dt=1e-4)
    mass, T = _mass(run, model_name), _temperature(run, model_name)
    flow = np.array([signed_flow(A, pc, tc, d.p_amb, d.T_amb, p.kappa, p.R) for pc, tc in zip(run.p_ch_true, T)])
    lost = mass[0] - mass[-1]
    assert abs(lost - np.trapezoid(flow, dx=1e-4)) <= 1e-6 * lost
    k = p.kappa
    choked = A * run.p_ch_true[0] * math.sqrt(k / (p.R * T[0])) * (2 / (k + 1)) ** ((k + 1) / (2 * (k - 1)))
    assert flow[0] == pytest.approx(choked, rel=1e-9)
    assert run.p_ch_true[-1] < run.p_ch_true[0] - 2e4
    nominal = held(model_name, [0, 0, 0, 0], scenario(), 0.5, x0=x0, dt=1e-4)
    assert np.all(_mass(nominal, model_name) == _mass(nominal, model_name)[0])


def test_supply_lost_stops_the_fill(model_name, scenario, held):
    """Both load valves open: the supply lost at 0.1 s stops the fill at once (p_ch never
    rises again, the chamber vents back through the open load valves toward p_amb)."""
    sc = scenario({"id": "lost", "kind": "supply_lost", "target": "supply", "trigger": {"at": 0.1}})
    run = held(model_name, [1, 1, 0, 0], sc, 0.6)
    p = run.p_ch_true
    k = 100
    assert p[k] > 2e5
    assert np.all(np.diff(p[k:]) <= 1e-6 * p[k])
    assert p[-1] < 1.3e5
    nominal = held(model_name, [1, 1, 0, 0], scenario(), 0.6)
    assert nominal.p_ch_true[-1] > p[k]


def test_supply_step_sets_the_pressure_the_chamber_reaches(model_name, scenario, held):
    """A supply step to 6 bar: with the load valves held open the chamber ends at 6 bar (not 9.5)."""
    sc = scenario({"id": "p6", "kind": "supply_pressure", "target": "supply", "p_sup": 6e5})
    run = held(model_name, [1, 1, 0, 0], sc, 2.0)
    assert run.p_ch_true[-1] == pytest.approx(6e5, rel=5e-3)


def test_supply_ramp_is_a_staircase_on_the_step_grid(scenario):
    """A ramp from 9.5 to 5.5 bar over 0.4 s from 0.1 s: at each step the model's supply is
    the ramp's value at that step, then holds the target."""
    from epc_ros.faults import FaultedPlant
    sc = scenario({"id": "r", "kind": "supply_pressure", "target": "supply", "p_sup": 5.5e5, "ramp": 0.4,
                   "trigger": {"at": 0.1}})
    plant = FaultedPlant(make_model("M1"), sc, 1e-3)
    seen = {}
    for k in range(0, 700):
        t = k * 1e-3
        if k:
            plant.advance_to(t, [0, 0, 0, 0])
        plant.begin_step(t)
        seen[k] = plant.model_faults.p_sup
    assert seen[99] is None and seen[100] == pytest.approx(9.5e5)
    assert seen[300] == pytest.approx(7.5e5, rel=1e-12)
    assert seen[500] == seen[699] == pytest.approx(5.5e5)


def test_coil_open_m0_has_no_current_and_the_valve_closes(scenario, held):
    """M0: an open coil of sl (from 0.1 s, commanded 1 throughout) carries no current and its
    armature falls back on the seat; the chamber then fills no more."""
    sc = scenario({"id": "c", "kind": "coil_open", "target": "sl", "trigger": {"at": 0.1}})
    run = held("M0", [1, 0, 0, 0], sc, 0.2)
    tr = run.trace
    assert tr.state("i_sl")[99] > 0.5
    assert np.all(tr.state("i_sl")[100:] == 0.0)
    assert tr.state("x_sl")[99] > 0.8e-3 and tr.state("x_sl")[-1] <= 0.0
    m = tr.state("m_ch")
    assert m[-1] == pytest.approx(m[130], rel=1e-4)


@pytest.mark.parametrize("name", ["M1", "M2"])
def test_coil_open_m1_m2_closes_the_valve(name, scenario, held):
    """M1/M2: an open coil's valve is commanded shut: no flow from its step on."""
    sc = scenario({"id": "c", "kind": "coil_open", "target": "sl", "trigger": {"at": 0.1}})
    run = held(name, [1, 0, 0, 0], sc, 0.2)
    m = _mass(run, name)
    assert m[100] > m[50] > m[0]
    assert np.all(np.abs(m[101:] - m[101]) <= 1e-8 * m[100])  # p V constant: only the piston moves


def test_slow_armature_delays_the_opening(model_name, scenario, held):
    """An extra opening delay of 5 ms shifts the first pressure rise by 5 ms (to a step)."""
    sc = scenario({"id": "s", "kind": "slow_armature", "target": "bl", "extra_on": 0.005})
    slow = held(model_name, [0, 1, 0, 0], sc, 0.05, t_on=0.01, dt=1e-4)
    nominal = held(model_name, [0, 1, 0, 0], scenario(), 0.05, t_on=0.01, dt=1e-4)

    def first_rise(run) -> float:
        return float(run.trace.t[np.argmax(run.p_ch_true > run.p_ch_true[0] + 1e3)])
    assert first_rise(slow) - first_rise(nominal) == pytest.approx(0.005, abs=1.5e-4)


def test_slow_armature_delays_the_closing_m1(scenario):
    """M1: an extra closing delay of 10 ms keeps bl flowing 10 ms past its command's end."""
    sc = scenario({"id": "s", "kind": "slow_armature", "target": "bl", "extra_off": 0.010})
    from epc_ros.faults.run import simulate_faulted
    from epc_ros.simulation import DutySchedule
    sched = DutySchedule.from_rows([(0.0, 0, 1, 0, 0), (0.02, 0, 0, 0, 0), (0.1, 0, 0, 0, 0)])
    run = simulate_faulted(make_model("M1"), sched, sc, 0.1)
    m = _mass(run, "M1")
    assert m[30] > m[25] > m[20]  # still filling after the command fell at 20 ms
    assert abs(m[45] - m[32]) < 1e-3 * (m[30] - m[20])


def test_a_time_triggered_fault_takes_effect_at_exactly_its_step(model_name, scenario, held):
    """Up to its step (0.1 s) the faulted run equals the run without faults bit for bit;
    the integration from that step on is the faulted one."""
    sc = scenario({"id": "s", "kind": "stuck_closed", "target": "sl", "trigger": {"at": 0.1}})
    run = held(model_name, [1, 0, 0, 0], sc, 0.2)
    nominal = held(model_name, [1, 0, 0, 0], scenario(), 0.2)
    assert np.array_equal(run.trace.states[:101], nominal.trace.states[:101])
    assert not np.array_equal(run.trace.states[101], nominal.trace.states[101])
    active = [e for e in run.events if e.state == "active"]
    assert [(e.id, e.t_step) for e in active] == [("s", 0.1)]
    again = held(model_name, [1, 0, 0, 0], sc, 0.2)
    assert np.array_equal(again.trace.states, run.trace.states)


def test_a_level_trigger_fires_at_the_first_step_past_the_level(scenario, held):
    """``x_pst > 8 mm`` fires at the first step whose true x_pst exceeds 8 mm."""
    sc = scenario({"id": "k", "kind": "leak", "target": "chamber", "area": 1e-6,
                   "trigger": {"when": "x_pst > 8 mm"}})
    run = held("M1", [1, 1, 0, 0], sc, 0.3)
    k = int(np.argmax(run.x_pst_true > 0.008))
    (event,) = [e for e in run.events if e.state == "active"]
    assert event.t_step == pytest.approx(run.trace.t[k], abs=1e-12)
    assert run.x_pst_true[k - 1] <= 0.008 < run.x_pst_true[k]


def test_duration_clears_the_fault_and_the_model_is_nominal_again(scenario, held):
    """A stuck-closed sl for 50 ms from 0.05 s: cleared at 0.1 s, the valve then fills again."""
    sc = scenario({"id": "s", "kind": "stuck_closed", "target": "sl", "trigger": {"at": 0.05}, "duration": 0.05})
    run = held("M1", [1, 0, 0, 0], sc, 0.2)
    states = [(e.state, e.t_step) for e in run.events]
    assert states == [("armed", 0.0), ("active", 0.05), ("cleared", pytest.approx(0.1))]
    m = _mass(run, "M1")
    assert m[100] == pytest.approx(m[51], rel=1e-8) and m[150] > 1.1 * m[100]


def test_a_slow_armature_switched_in_mid_run_keeps_an_open_valve_open(model_name, scenario, held):
    """bl held open; its slow-armature fault arrives at 50 ms: the valve stays open (no edge
    is invented), the chamber fills on without a pause."""
    sc = scenario({"id": "s", "kind": "slow_armature", "target": "bl", "extra_on": 0.005, "extra_off": 0.005,
                   "trigger": {"at": 0.05}})
    run = held(model_name, [0, 1, 0, 0], sc, 0.1)
    nominal = held(model_name, [0, 1, 0, 0], scenario(), 0.1)
    np.testing.assert_allclose(run.p_ch_true, nominal.p_ch_true, rtol=1e-6)
    if model_name == "M0":  # its coil current too: an invented off-edge would demagnetise it
        np.testing.assert_allclose(run.trace.state("i_bl"), nominal.trace.state("i_bl"), rtol=1e-6)
