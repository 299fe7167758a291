"""The controller's units alone: the tracking law with its integrator, the override rules, the
pressure hold's state machine, M2Design and the compiled kernels of the hot path."""

from __future__ import annotations

import math

import numpy as np
import pytest

from epc_ros.control import ControllerParams
from epc_ros.control._kernels import g_top, side_flows, track
from epc_ros.control.hold import ENTERED, LEFT, PressureHold
from epc_ros.control.law import TrackingLaw, error_polynomial
from epc_ros.control.overrides import OverrideRules
from epc_ros.control.preview import PreviewPlanner
from epc_ros.models import M1, Disturbances, Parameters
from epc_ros.models.m2 import M2Design, lie_derivatives

P, D = Parameters(), Disturbances()
M2D = M2Design(P, D)
CP = ControllerParams()
X = 0.008
P_X = M2D.load_pressure(X)  # at rest at X


# ------------------------------------------------------------------ the law
def test_law_is_zero_at_rest_on_the_reference_and_places_the_error_poles() -> None:
    """At M2's rest on a resting reference the law demands no flow; an error e gives
    nu = -c[2] e, so sigma_v = (nu - L_f^3 h) / L_g L_f^2 h with the polynomial's c."""
    law = TrackingLaw(M2D, 100.0, "triple", 0.0, 0.01)
    assert law.sigma(P_X, 0.0, X, 0.0, 0.0, 0.0, (X, 0.0, 0.0, 0.0)) == pytest.approx(0.0, abs=1e-15)
    e = 1e-4
    _, Lf3, LgLf2 = lie_derivatives(P, D, P_X, 0.0, X + e)
    c = error_polynomial(100.0, "triple")[1:]
    a = M2D.piston_accel(P_X, 0.0, X + e)
    expected = (-(c[0] * a + c[2] * e) - Lf3) / LgLf2
    assert law.sigma(P_X, 0.0, X + e, 0.0, 0.0, 0.0, (X, 0.0, 0.0, 0.0)) == pytest.approx(expected, rel=1e-12)


def test_law_integrator_winds_only_where_it_may() -> None:
    """z integrates e, stops at int_limit, freezes while saturated the way e pushes; off without lambda_i."""
    law = TrackingLaw(M2D, 100.0, "triple", 20.0, 1e-5)
    law.integrate(1e-3, 1e-3, 0.0, -1.0, 1.0)
    assert law.z == pytest.approx(1e-6)
    for _ in range(100):
        law.integrate(1e-3, 1e-3, 0.0, -1.0, 1.0)
    assert law.z == 1e-5  # the bound
    law.integrate(-1e-3, 1e-3, 2.0, -1.0, 1.0)  # saturated high, e < 0 pushes the demand further up: frozen
    assert law.z == 1e-5
    law.integrate(-1e-3, 1e-3, -2.0, -1.0, 1.0)  # saturated low, e < 0 pulls it back: integrates
    assert law.z == pytest.approx(1e-5 - 1e-6)
    law.reset()
    assert law.z == 0.0
    plain = TrackingLaw(M2D, 100.0, "triple", 0.0, 1e-5)
    plain.integrate(1e-3, 1e-3, 0.0, -1.0, 1.0)
    assert plain.z == 0.0


def test_law_integrator_enters_the_demand_with_its_coefficient() -> None:
    law = TrackingLaw(M2D, 100.0, "triple", 20.0, 1.0)
    r = (X, 0.0, 0.0, 0.0)
    base = law.sigma(P_X, 0.0, X, 0.0, 0.0, 0.0, r)
    law.z = 1e-4
    c3 = error_polynomial(100.0, "triple", 20.0)[4]
    _, _, LgLf2 = lie_derivatives(P, D, P_X, 0.0, X)
    assert law.sigma(P_X, 0.0, X, 0.0, 0.0, 0.0, r) - base == pytest.approx(-c3 * 1e-4 / LgLf2, rel=1e-9)


# ------------------------------------------------------------------ override rules
def _rules() -> OverrideRules:
    return OverrideRules(CP, M2D, M1(P, D))


def test_breakaway_gives_full_flow_toward_a_set_point_running_off() -> None:
    rules = _rules()
    # set-point 20 mm/s upward, ahead of a slow piston: all load valves
    assert rules.apply(1e-5, -1e-3, 2e-3, 0, 0.02, X + 1e-3, X, 0.0, 0.0, 0.0) == 2e-3
    assert rules.apply(1e-5, -1e-3, 2e-3, 0, -0.02, X - 1e-3, X, 0.0, 0.0, 0.0) == -1e-3
    # the piston already as fast as the set-point, or the set-point behind it: the law's demand stays
    assert rules.apply(1e-5, -1e-3, 2e-3, 0, 0.02, X + 1e-3, X, 0.03, 0.0, 0.0) == 1e-5
    assert rules.apply(1e-5, -1e-3, 2e-3, 0, 0.02, X - 1e-3, X, 0.0, 0.0, 0.0) == 1e-5


def test_no_push_back_against_a_moving_reference_within_e_reverse() -> None:
    rules = _rules()
    v_r = 5e-3  # the reference moves up, slower than v_break
    assert rules.apply(-1e-4, -1e-3, 1e-3, 0, v_r, X, X, v_r, v_r, 0.2e-3) == 0.0  # ahead by less than e_reverse
    assert rules.apply(-1e-4, -1e-3, 1e-3, 0, v_r, X, X, v_r, v_r, 0.8e-3) == -1e-4  # far ahead: pushed back
    assert rules.apply(1e-4, -1e-3, 1e-3, 0, v_r, X, X, v_r, v_r, 0.2e-3) == 1e-4  # with the travel: kept
    assert rules.apply(-1e-4, -1e-3, 1e-3, 0, 1e-3, X, X, 1e-3, 1e-3, 0.2e-3) == -1e-4  # reference steady


def test_early_start_takes_precedence_and_starts_only_a_planned_move() -> None:
    rules = _rules()
    assert rules.apply(1e-5, -1e-3, 2e-3, 1, 0.0, X, X, 0.0, 0.0, 0.0) == 2e-3
    assert rules.apply(1e-5, -1e-3, 2e-3, -1, 0.02, X + 1e-3, X, 0.0, 0.0, 0.0) == -1e-3
    plan = PreviewPlanner(P, D, 0.1)
    flows = (1e-3, 3e-3, -1e-3, -3e-3)
    assert rules.early_start(plan, flows, P_X, X, 0.0) == 0  # nothing pushed yet
    started = moved = None
    for k in range(150):  # a set-point held at X, stepping up to 14 mm at 0.12 s, known 0.1 s ahead
        t = k * 1e-3
        plan.push(t, X if t < 0.12 else 0.014, X if t + 0.1 < 0.12 else 0.014)
        if started is None and rules.early_start(plan, flows, P_X, X, 0.0) == 1:
            started = k
        if moved is None and plan.target() > X + 1e-6:
            moved = k
    assert started is not None and moved is not None and started < moved, (started, moved)
    held = PreviewPlanner(P, D, 0.1)
    for k in range(150):
        held.push(k * 1e-3, X, X)
        assert rules.early_start(held, flows, P_X, X, 0.0) == 0


# ------------------------------------------------------------------ the pressure hold
def _hold(**kw) -> PressureHold:
    return PressureHold(ControllerParams(**kw), M2D, M1(P, D))


def test_hold_entry_is_bumpless_in_pressure_and_exit_follows_the_error() -> None:
    """Entry at a steady, arrived reference with |e| < e_hold sets p* = the load pressure plus what F_d
    holds beyond friction; it stays within e_hold_exit and leaves beyond it or when not arrived."""
    hold = _hold()
    hold.reset(0.0)
    F_d = -30.0  # the observer's lumped force: load error (the friction model allows at most its share)
    assert hold.switch(0.001, True, 0.0, 0.0, 2e-4, X, X, 0.0, F_d, P_X) == 0  # |e| > e_hold: not yet
    assert hold.switch(0.002, True, 0.0, 0.0, 1e-4, X, X, 0.0, F_d, P_X) == ENTERED
    assert hold.holding and not hold.valves_open
    F_fr = min(max(M1(P, D).F_fr(P_X, 0.0), 0.0), 30.0)
    assert hold.F_trim == pytest.approx(30.0 - F_fr)
    assert hold.p_star(X) == pytest.approx(P_X + hold.F_trim / P.A_pst)
    assert hold.switch(0.003, True, 0.0, 0.0, 5e-4, X, X, 0.0, F_d, P_X) == 0  # within e_hold_exit
    assert hold.switch(0.004, True, 0.0, 0.0, 7e-4, X, X, 0.0, F_d, P_X) == LEFT
    assert hold.switch(0.005, True, 0.0, 0.0, 1e-4, X, X, 0.0, F_d, P_X) == ENTERED
    assert hold.switch(0.006, False, 0.0, 0.0, 1e-4, X, X, 0.0, F_d, P_X) == LEFT  # the set-point moves


def test_hold_entry_needs_a_resting_tracker_or_a_stuck_piston() -> None:
    hold = _hold()
    hold.reset(0.0)
    assert hold.switch(0.001, True, 0.0, 5e-3, 1e-4, X, X, 0.0, 0.0, P_X) == 0  # the tracker still moves
    assert hold.switch(0.002, True, 5e-3, 0.0, 1e-4, X, X, 0.0, 0.0, P_X) == 0  # the reference moves
    # stuck: |v_hat| < v_stuck for t_stuck within e_hold_exit of the set-point, whatever e is
    assert hold.switch(0.020, True, 5e-3, 5e-3, 4e-4, X + 4e-4, X, 0.0, 0.0, P_X) == 0
    assert hold.switch(0.031, True, 5e-3, 5e-3, 4e-4, X + 4e-4, X, 0.0, 0.0, P_X) == ENTERED
    moving = _hold()
    moving.reset(0.0)
    assert moving.switch(0.031, True, 5e-3, 5e-3, 4e-4, X + 4e-4, X, 1e-3, 0.0, P_X) == 0  # it moves: no


def test_hold_valves_open_beyond_dp_hold_close_below_a_quarter_and_dwell() -> None:
    hold = _hold(t_break=0.0, e_trim=1.0)  # no trim motion: p* fixed
    hold.reset(0.0)
    assert hold.switch(0.001, True, 0.0, 0.0, 0.0, X, X, 0.0, 0.0, P_X) == ENTERED
    p_star = hold.p_star(X)
    lo, hi = -1.0, 1.0
    assert hold.sigma(0.002, X, p_star - 3000.0, 0.0, X, 1e-3, lo, hi) == 0.0  # within dp_hold: closed
    s = hold.sigma(0.003, X, p_star - 5000.0, 0.0, X, 1e-3, lo, hi)
    assert hold.valves_open and s == pytest.approx(M2D.flow_for_rate(p_star - 5000.0, 0.0, X, CP.omega_hold * 5000.0))
    assert hold.sigma(0.004, X, p_star - 1500.0, 0.0, X, 1e-3, lo, hi) > 0.0  # above dp_hold / 4: still open
    assert hold.sigma(0.005, X, p_star - 900.0, 0.0, X, 1e-3, lo, hi) == 0.0  # below: closed at t = 0.005
    assert hold.sigma(0.010, X, p_star - 5000.0, 0.0, X, 1e-3, lo, hi) == 0.0  # within t_dwell: stays closed
    assert hold.sigma(0.025, X, p_star - 5000.0, 0.0, X, 1e-3, lo, hi) > 0.0
    assert hold.sigma(0.026, X, p_star + 1e5, 0.0, X, 1e-3, -1e-3, hi) == -1e-3  # within the bounds


def test_hold_breakaway_runs_half_way_then_returns_to_its_trim() -> None:
    """Stuck with |e| > e_hold: the trim moves at the friction band per t_break until the piston has come
    half-way back, then returns to the trim it started from; the next one only from the same side."""
    hold = _hold()
    hold.reset(0.0)
    e = 0.4e-3  # above the set-point, within e_hold_exit
    assert hold.switch(0.031, True, 0.0, 0.0, e, X + e, X, 0.0, 0.0, P_X) == ENTERED
    F0 = hold.F_trim
    band = abs(M1(P, D).F_fr(P_X, 1.0))
    hold.sigma(0.032, X, P_X, e, X + e, 1e-3, -1.0, 1.0)
    assert hold.x_break == X + e
    assert F0 - hold.F_trim == pytest.approx(band / CP.t_break * 1e-3)
    hold.sigma(0.033, X, P_X, 0.6 * e, X + 0.6 * e, 1e-3, -1.0, 1.0)  # not yet half-way: on
    assert hold.x_break is not None
    hold.sigma(0.034, X, P_X, 0.4 * e, X + 0.4 * e, 1e-3, -1.0, 1.0)  # past half-way: back to the start
    assert hold.x_break is None and hold.F_trim == F0
    hold.sigma(0.035, X, P_X, -e, X - e, 1e-3, -1.0, 1.0)  # stuck below now: no breakaway from that side
    assert hold.x_break is None


# ------------------------------------------------------------------ M2Design and the kernels
@pytest.mark.parametrize("x", [0.0, 0.004, 0.012, 0.016])
def test_m2design_is_the_parameters_load_law(x: float) -> None:
    assert M2D.F_l1(x) == P.F_l1(x)
    assert M2D.dF_l1(x) == P.dF_l1(x)
    assert M2D.V(x) == P.V_d + x * P.A_pst
    up, down = M2D.reachable_speeds(3e5, x, 2e-3, -1e-3)
    assert (up, down) == (M2D.reachable_speed(3e5, x, 2e-3), M2D.reachable_speed(3e5, x, -1e-3))


def test_compiled_kernels_equal_their_python_reference() -> None:
    rng = np.random.default_rng(0)
    for _ in range(200):
        x, n = float(rng.uniform(0.0, 12.0)), int(rng.integers(2, 5))
        inv = 1.0 / math.factorial(n)
        assert g_top(x, n, inv) == g_top.py_func(x, n, inv)
        p_ch = float(rng.uniform(0.5e5, 12e5))
        args = (p_ch, D.p_sup, D.p_amb, D.T_amb, P.kappa, P.R)
        assert side_flows(*args) == side_flows.py_func(*args)
        targs = (*rng.normal(0, [1e-2, 0.1, 1.0]), 0.0, float(rng.uniform(0, 0.016)), float(rng.uniform(1e-4, 0.02)),
                 0.01, -0.2, 0.2, 40.0, 4.0, 3.2, 0.004, 5e-4)
        assert track(*targs) == track.py_func(*targs)


@pytest.mark.parametrize("force_order", [0, 1, 2])
def test_compiled_zoh_step_equals_the_python_form(force_order: int) -> None:
    """The observer's step, compiled from four states on, gives the floats of the straight-line Python."""
    from epc_ros.control.lti import COMPILE_MIN_STATES, _step_source
    from epc_ros.control.observer import PistonObserver

    lti = PistonObserver(P, D, 300.0, force_order)._lti
    text = _step_source(lti._N, lti._B, lti.m, lti._inv_fact, literal=True)[0]
    namespace: dict = {}
    exec(text, namespace)
    python = namespace["step"]
    assert ("c)" in lti._step.source) == (lti.n >= COMPILE_MIN_STATES)  # compiled: the entries are arguments
    rng = np.random.default_rng(force_order)
    for _ in range(300):
        q = list(rng.normal(0.0, [1e-2, 0.1, 10.0, 1e3][: lti.n]))
        w = (float(rng.uniform(0.0, 0.016)), float(rng.normal(0.0, 10.0)))
        dt = float(rng.uniform(0.0, 0.02))
        got = lti.step(q, w, dt)
        _, x, ex, g = lti._scalars
        assert got == python(q, w, dt, x, ex, g)
