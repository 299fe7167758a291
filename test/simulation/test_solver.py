"""The hybrid stepper on problems with known answers (epc_ros.simulation.problems)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from epc_ros.models import make_model
from epc_ros.simulation import SolverError, Stepper, reference_clutch_cycle, simulate
from epc_ros.simulation.problems import BouncingBall, Linear, Relay

U0 = np.zeros(4)
# Stiff, non-normal: eigenvalues -1, -1e4, -1e6, coupled.
A_STIFF = np.array([[-1.0, 10.0, 0.0], [0.0, -1e4, 100.0], [0.0, 0.0, -1e6]])
X0 = np.array([1.0, 1.0, 1.0])


def _global_error(rtol: float) -> tuple[float, int]:
    st = Stepper(Linear(A_STIFF, np.zeros(3), X0, atol_value=1e-3 * rtol), rtol=rtol, h_max=0.1)
    err = 0.0
    for t in (1e-6, 1e-4, 1e-2, 0.1, 0.5, 1.0, 2.0):
        st.advance_to(t, U0)
        err = max(err, float(np.max(np.abs(st.x - expm(A_STIFF * t) @ X0))))
    return err, st.n_steps


def test_stiff_linear_system_against_matrix_exponential():
    """Global error against expm(A t) x0 shrinks with the tolerance, as a 2nd-order method's
    should (about rtol^(2/3)), at every tolerance; the stiff modes cost no stability limit."""
    results = {rtol: _global_error(rtol) for rtol in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7)}
    errors = [e for e, _ in results.values()]
    for rtol, (err, _) in results.items():
        assert err <= 0.2 * rtol ** (2.0 / 3.0), (rtol, err)
    assert all(b < a for a, b in zip(errors, errors[1:]))
    assert results[1e-3][1] < 200  # far fewer steps than the 1e6 1/s mode would need explicitly


def test_affine_forcing_is_integrated():
    """dx/dt = -x + 1 from 0: x = 1 - e^-t."""
    st = Stepper(Linear(np.array([[-1.0]]), np.array([1.0]), np.array([0.0]), atol_value=1e-10), rtol=1e-7)
    st.advance_to(2.0, U0)
    assert st.x[0] == pytest.approx(1.0 - np.exp(-2.0), abs=1e-6)


def test_guard_crossing_located_at_known_time_and_reset():
    """The ball's impacts are located at their analytic times (to the guard tolerance over
    the speed) and the reset puts it on the floor with v -> -e v."""
    ball = BouncingBall(h0=1.0, e=0.5)
    st = Stepper(ball, h_max=0.05)
    impacts = []
    while len(impacts) < 6:
        n = st.n_events
        v_before = st.x[1]
        st.step(5.0, U0)
        if st.n_events > n:
            impacts.append((st.t, st.x, v_before))
    expected = ball.impact_times(6)
    v_k = np.sqrt(2.0 * ball.g * ball.h0) * ball.e ** np.arange(6)
    bound = np.cumsum(ball.guard_tol[0] / v_k)  # each impact located within tol past the floor
    for (t, x, _), t_ref, b in zip(impacts, expected, bound):
        assert abs(t - t_ref) <= b
        assert x[0] == 0.0
    v_impact = np.sqrt(2.0 * ball.g * ball.h0)
    assert impacts[0][1][1] == pytest.approx(ball.e * v_impact, rel=1e-8)


def test_dense_output_between_impacts():
    """simulate()'s grid samples between impacts lie on the parabola (dense output)."""
    ball = BouncingBall(h0=1.0, e=0.5)
    st = Stepper(ball, h_max=0.05)
    grid = np.linspace(0.0, 0.45, 46)
    out = np.empty((grid.size, 2))
    out[0] = st.x
    st.run(0.45, U0, grid, 1, out)
    np.testing.assert_allclose(out[:, 0], 1.0 - 0.5 * ball.g * grid**2, atol=1e-9)
    np.testing.assert_allclose(out[:, 1], -ball.g * grid, atol=1e-9)


def test_chattering_guard_sticks_instead_of_chattering():
    """dx/dt = -sign(x) + a: both sides drive x onto 0. The crossing is located once, the
    stick mode holds x exactly at 0 (no chattering events), and a new input breaks it loose."""
    st = Stepper(Relay(x0=1.0), h_max=0.1)
    a = 0.5
    st.advance_to(1.0 / (1.0 - a) - 1e-3, [a, 0, 0, 0])
    assert st.x[0] == pytest.approx(1e-3 * (1.0 - a), abs=1e-9)
    st.advance_to(3.0, [a, 0, 0, 0])
    assert st.x[0] == 0.0 and st.n_events == 1
    for k in range(1, 101):  # ticking on with inputs that keep it stuck: nothing happens
        st.advance_to(3.0 + k * 1e-3, [(-1) ** k * 0.9, 0, 0, 0])
    assert st.x[0] == 0.0 and st.n_events == 1
    st.advance_to(3.6, [-1.5, 0, 0, 0])  # |a| > 1: breaks loose downward at 0.5 1/s
    assert st.x[0] == pytest.approx(-0.5 * 0.5, abs=1e-9)
    st.advance_to(5.0, [0.0, 0, 0, 0])  # and comes back to stick at 0
    assert st.x[0] == 0.0 and st.n_events == 2


def test_model_swap_and_state_assignment():
    """Assigning .model (same states, new constants) or .x takes effect on the next call."""
    st = Stepper(Linear(np.array([[-1.0]]), np.array([0.0]), np.array([1.0])), rtol=1e-8)
    st.advance_to(1.0, U0)
    st.model = Linear(np.array([[0.0]]), np.array([2.0]), np.array([0.0]))
    st.advance_to(2.0, U0)
    assert st.x[0] == pytest.approx(np.exp(-1.0) + 2.0, abs=1e-6)
    st.x = np.array([5.0])
    st.advance_to(2.5, U0)
    assert st.x[0] == pytest.approx(6.0, abs=1e-9)
    with pytest.raises(ValueError):
        st.model = make_model("M1")


def test_solver_error_on_non_finite_dynamics():
    """A state that blows up is a SolverError naming the model and time, not a hang."""
    st = Stepper(Linear(np.array([[0.0]]), np.array([np.nan]), np.array([0.0])))
    with pytest.raises(SolverError, match="linear: step size underflow"):
        st.advance_to(1.0, U0)


def test_step_budget_stops_at_the_last_accepted_step_and_hold_moves_on():
    """A spent max_steps is a SolverError that leaves x, t at the last accepted step (finite,
    short of the target); hold_to keeps that state to the target; stepping then resumes
    from it and agrees with an unbounded run started from the same state."""
    u = np.array([1.0, 1.0, 0.0, 0.0])  # both load valves open: the armatures' impacts need many steps
    st = Stepper(make_model("M0"))
    st.advance_to(0.01, np.zeros(4))
    n0, t0 = st.n_steps, st.t
    with pytest.raises(SolverError, match="step budget of 3 solver steps spent"):
        for k in range(1, 20):
            st.advance_to(t0 + k * 1e-3, u, max_steps=3)
    assert st.n_steps - n0 >= 3 and np.all(np.isfinite(st.x))
    t_fail, x_fail = st.t, st.x
    target = (np.floor(t_fail / 1e-3) + 1) * 1e-3
    assert t_fail < target
    st.hold_to(target)
    assert st.t == target
    np.testing.assert_array_equal(st.x, x_fail)
    fresh = Stepper(make_model("M0"), x_fail, target)
    fresh.advance_to(target + 0.05, u)
    st.advance_to(target + 0.05, u)  # no budget: integrates on from the held state
    np.testing.assert_allclose(st.x, fresh.x, rtol=1e-3, atol=1e-9)
    assert st.model.outputs(st.x)[0] > st.model.outputs(x_fail)[0] + 1e4  # the chamber fills


def test_a_budget_large_enough_changes_nothing():
    """max_steps above what a span needs gives bit for bit the unbounded result."""
    sched = reference_clutch_cycle()
    a, b = Stepper(make_model("M1")), Stepper(make_model("M1"))
    for k in range(1, 201):
        a.advance_to(k * 1e-3, sched.at((k - 1) * 1e-3))
        b.advance_to(k * 1e-3, sched.at((k - 1) * 1e-3), max_steps=100)
    np.testing.assert_array_equal(a.x, b.x)


def test_step_returns_interpolable_step():
    """Stepper.step gives a Step whose interpolant ends at the new state."""
    st = Stepper(make_model("M1"))
    step = st.step(0.01, np.array([1.0, 0.0, 0.0, 0.0]))
    end = step.interpolate(np.array([step.t0 + step.h]))[0]
    np.testing.assert_allclose(end, st.x, rtol=1e-12)
    assert step.t0 == 0.0 and st.t == pytest.approx(step.h)


def test_stepper_ticks_reproduce_the_same_stepper_run_in_one_call():
    """advance_to in 1 ms ticks with the inputs held == one advance over the same span only
    up to the tick boundaries' cuts; and the plant's repeatability: two steppers fed the same
    ticks agree bit for bit."""
    sched = reference_clutch_cycle()
    for name in ("M0", "M1"):
        a, b = Stepper(make_model(name)), Stepper(make_model(name))
        for k in range(1, 301):
            u = sched.at((k - 1) * 1e-3)
            a.advance_to(k * 1e-3, u)
            b.advance_to(k * 1e-3, u)
        np.testing.assert_array_equal(a.x, b.x)
        ref = simulate(make_model(name), sched, t_end=0.3)
        np.testing.assert_allclose(a.x[list(make_model(name).output_index)],
                                   [ref.p_ch[-1], ref.x_pst[-1]], rtol=1e-3, atol=1e-6)


def test_wrong_sizes_are_refused_before_compiled_code_runs():
    """The kernels index without bounds checks: the Stepper refuses wrong sizes itself."""
    with pytest.raises(ValueError, match="x0 has 2 values"):
        Stepper(make_model("M1"), np.zeros(2))
    st = Stepper(make_model("M1"))
    with pytest.raises(ValueError, match="u: expected 4 values"):
        st.advance_to(0.01, [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="out must have shape"):
        st.run(0.01, U0, np.linspace(0.0, 0.01, 11), 1, np.zeros((11, 2)))
    with pytest.raises(ValueError):
        st.x = np.zeros(5)
