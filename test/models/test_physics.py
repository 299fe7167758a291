"""Physics of M0, M1, M2: equilibria, conservation, limits, valve and friction behaviour."""

from __future__ import annotations

import numpy as np
import pytest

from epc_ros.models import M0, M1, M2, make_model
from epc_ros.models.m0 import I_M_CH, I_P_CH, I_V_PST, I_X_PST, Q_FRICTION, STICK, area
from epc_ros.models.m1 import sigma_v
from epc_ros.models.parameters import Disturbances, Parameters, replace
from epc_ros.simulation import DutySchedule, Stepper, reference_clutch_cycle, simulate

MODELS = ("M0", "M1", "M2")


def hold(duty, t_end):
    """A schedule holding ``duty`` [sl, bl, se, be] from 0 to t_end."""
    return DutySchedule.from_rows([(0.0, *duty), (t_end, *duty)])


@pytest.mark.parametrize("name", MODELS)
def test_exhausted_actuator_rests_at_zero(name):
    """With all valves closed from the exhausted state nothing moves: x_pst = 0, p_ch = p_amb."""
    tr = simulate(make_model(name), hold((0, 0, 0, 0), 0.5))
    assert np.max(np.abs(tr.x_pst)) <= 1e-12
    assert np.max(np.abs(tr.p_ch - 1e5)) <= 1e-6


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("valve", [(1, 0, 0, 0), (0, 1, 0, 0)])
def test_load_valve_fills_monotonically_to_supply(name, valve):
    """A load valve held open raises p_ch monotonically toward p_sup and never past it."""
    tr = simulate(make_model(name), hold(valve, 2.5))
    assert np.all(np.diff(tr.p_ch) >= -1e-6)
    assert tr.p_ch.max() <= 9.5e5
    assert tr.p_ch[-1] > 0.55 * 9.5e5 and tr.p_ch[-1] > tr.p_ch[100]


@pytest.mark.parametrize("name", MODELS)
def test_exhaust_from_pressurised_state_falls_to_ambient(name):
    """Exhaust valves held open bring p_ch down to p_amb, never below, and the piston home.

    (Not monotone: the returning piston compresses the chamber while it exhausts; and
    a piston still creeping outward may expand it a fraction of a pascal below p_amb.)
    """
    model = make_model(name)
    fill = DutySchedule.from_rows([(0, 0, 1, 0, 0), (0.3, 0, 0, 0, 0), (0.35, 0, 0, 0, 0)])
    filled = simulate(model, fill).states[-1]
    tr = simulate(model, hold((0, 0, 1, 1), 1.5), x0=filled)
    assert tr.p_ch[0] > 4e5
    assert tr.p_ch.min() >= 1e5 - 0.01 and tr.p_ch[-1] < 1.05e5
    assert tr.x_pst[-1] < 0.2e-3


def _pressurised_m0_state(model: M0, p_ch: float, x_pst: float, v_pst: float) -> np.ndarray:
    x = model.initial_state()
    V = model.p.V_d + x_pst * model.p.A_pst
    x[I_P_CH], x[I_X_PST], x[I_V_PST] = p_ch, x_pst, v_pst
    x[I_M_CH] = p_ch * V / (model.p.R * 293.0)
    return x


def test_m0_closed_chamber_conserves_mass_and_is_adiabatic():
    """Valves closed, no heat transfer: m_ch is exactly constant and p V^kappa too."""
    p = replace(Parameters(), {"k_ht": 0.0, "mu_pst": 0.0})
    model = M0(p)
    x0 = _pressurised_m0_state(model, 4e5, 0.004, 0.0)  # not in equilibrium: the piston moves
    tr = simulate(model, hold((0, 0, 0, 0), 0.3), x0=x0)
    m_ch = tr.state("m_ch")
    assert np.all(m_ch == m_ch[0])
    V = p.V_d + tr.x_pst * p.A_pst
    invariant = tr.p_ch * V**p.kappa
    assert np.ptp(tr.x_pst) > 1e-3  # it did move
    assert np.max(np.abs(invariant / invariant[0] - 1.0)) < 1e-5


@pytest.mark.parametrize("n_pol", [1.0, 1.25, 1.4])
@pytest.mark.parametrize("cls", [M1, M2])
def test_m1_m2_closed_chamber_is_polytropic(cls, n_pol):
    """M1/M2 with valves closed: p V^n_pol stays constant (n_pol 1: the paper's isothermal
    chamber, p V constant; kappa: adiabatic, as M0's)."""
    p = replace(Parameters(), {"mu_pst": 0.0, "n_pol": n_pol})
    model = cls(p)
    tr = simulate(model, hold((0, 0, 0, 0), 0.3), x0=np.array([4e5, 0.0, 0.004]))
    V = p.V_d + tr.x_pst * p.A_pst
    assert np.ptp(tr.x_pst) > 1e-3
    invariant = tr.p_ch * V**n_pol
    assert np.max(np.abs(invariant / invariant[0] - 1.0)) < 1e-5


def test_m1_adiabatic_fill_rate_is_m0s():
    """Filling a chamber at rest with air at T_amb: M1 with n_pol = kappa raises the pressure
    at M0's rate (adiabatic, dp/dt = kappa R T_amb mdot / V), the paper's M1 at 1/kappa of it."""
    m0 = M0(replace(Parameters(), {"k_ht": 0.0}))
    u = np.array([1.0, 0, 0, 0])
    x = _pressurised_m0_state(m0, 2e5, 0.0, 0.0)
    x[2] = m0.p.x_lim2_small  # sl's armature at its stroke limit: open
    dp_m0 = m0.rhs(x, u, m0.mode(x, u))[I_P_CH]
    A_open = m0.p.alpha * area.py_func(x[2], m0.p.valve("sl", "d"), m0.p.x_lim1)
    for n_pol, ratio in ((1.4, 1.0), (1.0, 1 / 1.4)):
        m1 = M1(replace(Parameters(), {"A_eff_sl": A_open, "n_pol": n_pol}))
        dp_m1 = m1.rhs(np.array([2e5, 0.0, 0.0]), u)[0]
        assert dp_m1 == pytest.approx(ratio * dp_m0, rel=1e-6)


def test_m0_valve_opens_within_milliseconds_and_closes_after_current_decays():
    """sl on at 0: open within 5 ms; off at 50 ms: current decays to exactly 0, then it closes."""
    tr = simulate(M0(), DutySchedule.from_rows([(0, 1, 0, 0, 0), (0.05, 0, 0, 0, 0), (0.1, 0, 0, 0, 0)]), dt_out=1e-4)
    x, i = tr.state("x_sl"), tr.state("i_sl")
    t_open = tr.t[np.argmax(x >= 0.9 * 0.0009)]
    assert 0.0005 < t_open < 0.005
    after = tr.t > 0.05
    t_zero = tr.t[np.argmax(after & (i == 0.0))]
    t_closed = tr.t[np.argmax(after & (x <= 0.0))]
    assert np.all(i >= 0.0)
    assert 0.05 < t_zero < t_closed < 0.06
    assert np.all(x[tr.t > t_closed + 1e-3] <= 0.0)  # stays on the seat
    assert np.all(tr.state("x_bl") <= 0.0)  # the other valves never moved


def test_m0_valve_held_on_rests_in_its_stroke_limit():
    """A big valve held on for 3 s rests in its stroke limit, penetrating no deeper than the
    stop's static deflection under the full magnetic force (Rel(x) is clamped at the stop)."""
    model = M0()
    tr = simulate(model, hold((0, 1, 0, 0), 3.0))
    x = tr.state("x_bl")
    p, vd = model.p, model._valves[1]
    i_max = model.d.U_sup / (vd.R_coil + p.r_DS)
    Rel = p.Rel - vd.x_lim2 / vd.c
    F_mag = vd.N2 * i_max**2 / (2 * Rel**2 * vd.c)
    static = (F_mag - vd.s * (vd.x_lim2 + vd.x_0)) / p.c2
    assert tr.state("i_bl")[-1] == pytest.approx(i_max, rel=1e-3)
    assert vd.x_lim2 < x[-1] <= vd.x_lim2 + static
    assert np.all(np.diff(x[tr.t > 0.01]) >= -1e-12)  # creeps in, never bounces back


def test_m0_piston_sticks_inside_friction_band():
    """Reference cycle hold: p_ch falls by > 0.5 bar while x_pst stays exactly constant."""
    model = M0()
    tr = simulate(model, reference_clutch_cycle(), t_end=0.7)
    hold_ = (tr.t >= 0.40) & (tr.t <= 0.69)
    assert np.ptp(tr.p_ch[hold_]) > 0.5e5
    assert np.ptp(tr.x_pst[hold_]) == 0.0 and np.all(tr.state("v_pst")[hold_] == 0.0)
    u = np.zeros(4)
    for x in tr.states[hold_][::20]:
        F_other, F_max = model._piston_forces(x[I_M_CH], x[I_P_CH], 0.0, x[I_X_PST], 0)
        assert abs(F_other) <= F_max and model.mode(x, u)[Q_FRICTION] == STICK


def test_m0_reference_cycle_shape():
    """M0 on the reference clutch cycle lands on the shape EPC_MODEL.md describes."""
    tr = simulate(M0(), reference_clutch_cycle())
    at = lambda t: int(round(t / 1e-3))  # noqa: E731
    assert tr.p_ch[at(0.4)] == pytest.approx(5.2e5, rel=0.04)
    assert tr.x_pst[at(0.4)] == pytest.approx(17.5e-3, rel=0.04)
    assert tr.p_ch[at(0.70)] == pytest.approx(4.2e5, rel=0.05)  # friction holds while p falls
    assert tr.x_pst[at(0.70)] == tr.x_pst[at(0.4)]
    assert tr.x_pst[at(1.8)] == pytest.approx(0.5e-3, abs=0.5e-3)
    assert tr.p_ch[at(1.8)] == pytest.approx(1.3e5, rel=0.05)
    assert tr.x_pst[-1] <= 1e-5


@pytest.mark.parametrize("n_pol", [1.0, 1.4])
def test_m2_equals_m1_without_friction_same_flow(n_pol):
    """M2 (f + g sigma_v, sigma_v from the duties by eq. 44) equals M1 with mu_pst = 0,
    isothermal or polytropic."""
    p = replace(Parameters(), {"mu_pst": 0.0, "n_pol": n_pol})
    m1, m2 = M1(p), M2(p)
    rng = np.random.default_rng(1)
    for _ in range(50):
        x = np.array([rng.uniform(1e5, 9.5e5), rng.uniform(-0.2, 0.2), rng.uniform(0, 0.025)])
        u = rng.uniform(0, 1, 4)
        affine = m2.f(x) + m2.g(x) * sigma_v(p, m2.d, u, x[0])
        np.testing.assert_allclose(affine, m1.rhs(x, u), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(m2.rhs(x, u), m1.rhs(x, u), rtol=1e-12, atol=1e-12)
    a = simulate(m1, reference_clutch_cycle())
    b = simulate(M2(replace(Parameters(), {"n_pol": n_pol})), reference_clutch_cycle())  # mu_pst is irrelevant to M2
    np.testing.assert_allclose(a.p_ch, b.p_ch, atol=1.0)
    np.testing.assert_allclose(a.x_pst, b.x_pst, atol=1e-7)


def test_m0_reversed_pressure_reverses_load_flow():
    """Chamber above supply with a load valve open: mass flows back out to the supply."""
    model = M0(d=replace(Disturbances(), {"p_sup": 3e5}))
    x0 = _pressurised_m0_state(model, 5e5, 0.016, 0.0)
    tr = simulate(model, hold((0, 1, 0, 0), 1.0), x0=x0)
    m_ch = tr.state("m_ch")
    assert m_ch[-1] < 0.8 * m_ch[0]
    assert tr.p_ch.min() >= 3e5 - 1.0 and tr.p_ch[-1] < 3.1e5


def test_m1_reversed_exhaust_flow_below_ambient():
    """M1 below ambient with an exhaust valve open: air flows in, p_ch rises to p_amb."""
    tr = simulate(M1(), hold((0, 0, 0, 1), 1.0), x0=np.array([0.6e5, 0.0, 0.0]))
    assert np.all(np.diff(tr.p_ch) >= -1e-6) and tr.p_ch[-1] == pytest.approx(1e5, rel=1e-3)


@pytest.mark.parametrize("name", MODELS)
def test_position_monotone_in_supply_pressure(name):
    """A higher supply pressure disengages further and faster (monotone response)."""
    ends = []
    for p_sup in (6e5, 8e5, 10e5):
        model = make_model(name, d=replace(Disturbances(), {"p_sup": p_sup}))
        tr = simulate(model, reference_clutch_cycle(), t_end=0.3)
        ends.append((tr.x_pst[150], tr.x_pst[-1]))
    assert ends[0][0] < ends[1][0] < ends[2][0] and ends[0][1] < ends[1][1] < ends[2][1]


def test_stepper_in_ticks_matches_simulate():
    """Advancing in 1 ms ticks (the plant's way) gives the simulate() trace, no time lost."""
    for name in MODELS:
        model = make_model(name)
        sched = reference_clutch_cycle()
        ref = simulate(model, sched, t_end=1.0)
        st = Stepper(model)
        out = []
        for k in range(1, 1001):
            st.advance_to(k * 1e-3, sched.at((k - 1) * 1e-3))
            out.append(model.outputs(st.x))
        assert st.t == pytest.approx(1.0, abs=1e-12)
        out = np.array(out)
        np.testing.assert_allclose(out[:, 0], ref.p_ch[1:], atol=300.0)
        np.testing.assert_allclose(out[:, 1], ref.x_pst[1:], atol=2e-5)
