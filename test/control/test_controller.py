"""Tests of the M2-based position controller (law, observer, allocation, closed loop)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import lsim

from epc_ros.control import ControllerParams, PositionController, allocate, replace_params, run_closed_loop
from epc_ros.control.allocation import Pwm, full_flows
from epc_ros.control.law import error_polynomial
from epc_ros.control.observer import PistonObserver
from epc_ros.control.profiles import XRefProfile, clutch_engagement, from_knots
from epc_ros.models import M1, M2, Disturbances, ParameterError, Parameters
from epc_ros.simulation import Stepper

P, D = Parameters(), Disturbances()


def _rest(x: float) -> np.ndarray:
    return np.array([D.p_amb + P.F_l1(x) / P.A_pst, 0.0, x])


def test_linearising_law_gives_designed_error_dynamics_on_m2() -> None:
    """On M2 the error from an initial offset follows the analytic (s + lambda)^3 response."""
    lam = 40.0
    cp = replace_params(ControllerParams(), {"lambda_c": lam, "e_hold": 0.0})
    ctl = PositionController(cp)
    x_set = 0.008
    x0 = _rest(0.0085)  # 0.5 mm above the set-point, at rest
    ctl.reset(0.0, x0[0], x0[2], x_ref=x_set)
    ctl.ref.reset(x_set)  # reference at rest on the set-point: e(0) = 0.5 mm
    res = run_closed_loop(M2(P, D), ctl, lambda t: x_set, 0.25, x0=x0, reset_controller=False)
    poly = error_polynomial(lam, "triple")
    A = np.diag(np.ones(2), 1)
    A[2] = -poly[:0:-1]
    _, e_lin, _ = lsim((A, np.zeros((3, 1)), np.array([[1.0, 0, 0]]), np.zeros((1, 1))),
                       np.zeros_like(res.t), res.t, X0=[0.5e-3, 0.0, 0.0])
    e = res.x_pst - x_set
    assert np.max(np.abs(e - e_lin)) < 0.05 * 0.5e-3
    assert abs(e[-1]) < 5e-6


@pytest.mark.parametrize("p_sup", [6e5, 9.5e5, 10e5])
def test_allocation_never_loads_and_exhausts_together(p_sup: float) -> None:
    """Sweeping sigma_v and p_ch: duty in [0, 1], never load and exhaust open at once."""
    d = Disturbances(p_sup=p_sup)
    for p_ch in np.linspace(0.8e5, 11e5, 41):
        for s in np.linspace(-0.03, 0.03, 121):
            u = allocate(P, d, float(s), float(p_ch))
            assert np.all((u >= 0.0) & (u <= 1.0))
            assert not (u[:2].any() and u[2:].any())
            if s > 0:
                assert not u[2:].any()
            if s < 0:
                assert not u[:2].any()


def test_allocation_realises_feasible_demand_small_valve_first() -> None:
    """A feasible sigma_v is met exactly by M1's valve model; small flows use the small valve only."""
    model = M1(P, D)
    for p_ch in (1.5e5, 3e5, 6e5):
        q = full_flows(P, D, p_ch)
        for s in np.linspace(-0.99 * (-(q[2] + q[3])), 0.99 * (q[0] + q[1]), 37):
            u = allocate(P, D, float(s), p_ch)
            assert model.sigma(u, p_ch) == pytest.approx(s, rel=1e-9, abs=1e-12)
        small = allocate(P, D, 0.5 * q[0], p_ch)
        assert small[1] == 0.0 and 0.0 < small[0] < 1.0


def test_pwm_is_on_off_with_the_demanded_mean() -> None:
    """PWM gives only 0/1 and its mean over whole periods equals the duty cycle."""
    pwm = Pwm(0.01)
    duty = np.array([0.37, 0.0, 0.0, 0.0])
    out = np.array([pwm(k * 1e-4, duty) for k in range(1000)])
    assert set(np.unique(out)) <= {0.0, 1.0}
    assert out[:, 0].mean() == pytest.approx(0.37, abs=0.011)


def test_observer_converges_with_noisy_measurements() -> None:
    """The piston observer tracks v_pst on M1 (friction) from noisy p_ch and x_pst."""
    rng = np.random.default_rng(1)
    model = M1(P, D)
    obs = PistonObserver(P, D, 300.0, 2)
    st = Stepper(model)
    obs.reset(0.01, 0.05)  # wrong start: 10 mm, 50 mm/s off
    u = np.array([0.6, 0.3, 0.0, 0.0])
    err = []
    prev = None
    for k in range(1, 300):
        st.advance_to(k * 1e-3, u)
        y = (st.x[0] + 500.0 * rng.standard_normal(), st.x[2] + 5e-6 * rng.standard_normal())
        if prev is not None:
            obs.advance(0.5 * (prev[0] + y[0]), 0.5 * (prev[1] + y[1]), 1e-3)
        prev = y
        err.append(obs.v_pst - st.x[1])
    err = np.array(err)
    assert abs(err[0]) > 0.02
    assert np.sqrt(np.mean(err[100:] ** 2)) < 3e-3  # < 3 mm/s RMS after 0.1 s


def test_m1_closed_loop_reaches_set_point() -> None:
    """On M1 from rest at 0 the loop brings x_pst to 8 mm within +-0.5 mm by 0.6 s and holds it."""
    prof = from_knots([(0.0, 0.008), (1.0, 0.008)])
    res = run_closed_loop(M1(P, D), PositionController(), prof, 1.0)
    late = res.t >= 0.6
    assert np.max(np.abs(res.x_pst[late] - 0.008)) < 0.5e-3
    assert np.all((res.duty >= 0) & (res.duty <= 1))


def test_m1_profile_tracking_within_target() -> None:
    """Over the clutch profile on M1 the RMS error to the filtered reference is <= 0.5 mm."""
    from epc_ros.control import figures

    prof = clutch_engagement()
    res = run_closed_loop(M1(P, D), PositionController(), prof, prof.t_end)
    assert figures(res).rms_error <= 0.5e-3


def test_controller_handles_jitter_and_repeated_times() -> None:
    """Jittered sample times work; a repeated time stamp returns the previous duty unchanged."""
    prof = from_knots([(0.0, 0.005), (0.6, 0.005)])
    res = run_closed_loop(M2(P, D), PositionController(), prof, 0.6, jitter=3e-4, seed=3)
    assert abs(res.x_pst[-1] - 0.005) < 0.3e-3
    ctl = PositionController()
    ctl.reset(0.0, D.p_amb, 0.0)
    u1 = ctl.update(0.001, D.p_amb, 0.0, 0.01)
    u2 = ctl.update(0.001, 5e5, 0.02, 0.0)
    assert np.array_equal(u1, u2)


@pytest.mark.parametrize(
    ("field", "value"),
    [("lambda_c", -1.0), ("omega_ref", 0.0), ("pole_shape", "square"), ("force_order", 3),
     ("pwm_period", -0.01), ("dt_max", float("nan")), ("e_hold", "wide"), ("e_hold_exit", 1e-4),
     ("tau_trim", 0.0), ("t_delay", -1e-3), ("t_delay", float("inf")), ("t_delay", 1.0), ("t_dwell", -0.01)],
)
def test_bad_controller_params_name_the_field(field: str, value: object) -> None:
    """A bad ControllerParams value is refused with a message naming the field."""
    with pytest.raises(ParameterError, match=field):
        replace_params(ControllerParams(), {field: value})


def test_unknown_controller_param_is_refused() -> None:
    """An unknown name is refused, naming it."""
    with pytest.raises(ParameterError, match="gain_x"):
        replace_params(ControllerParams(), {"gain_x": 1.0})


def test_profile_csv_round_trip(tmp_path) -> None:
    """A profile written as t,x_ref CSV reads back equal."""
    prof = clutch_engagement()
    path = tmp_path / "p.csv"
    prof.to_csv(path)
    back = XRefProfile.from_csv(path)
    assert np.array_equal(back.t, prof.t) and np.array_equal(back.x_ref, prof.x_ref)
    assert prof(0.3) == pytest.approx(0.015) and prof(2.1) == 0.0


@pytest.mark.parametrize("model", [M1, M2])
def test_constant_set_point_has_no_sustained_oscillation(model) -> None:
    """Step 0 -> 8 mm held to 3 s: over 2-3 s x_pst p-p < 0.1 mm, < 10 duty changes/s, |e| < 0.2 mm."""
    prof = from_knots([(0.0, 0.0), (0.05, 0.0), (0.051, 0.008), (3.0, 0.008)])
    res = run_closed_loop(model(P, D), PositionController(), prof, 3.0)
    late = res.t >= 2.0
    changes = np.count_nonzero(np.any(np.diff(res.duty[late], axis=0) != 0.0, axis=1))
    assert np.ptp(res.x_pst[late]) < 0.1e-3
    assert changes < 10
    assert np.max(np.abs(res.x_pst[late] - 0.008)) < 0.2e-3


def test_m0_constant_set_point_holds_still() -> None:
    """M0 (Coulomb stick) step 0 -> 8 mm held to 3 s: over 2-3 s x_pst p-p < 0.05 mm,
    |e| < 0.2 mm and the valves at rest (< 10 duty changes/s: no pressure chatter)."""
    from epc_ros.models import make_model

    prof = from_knots([(0.0, 0.0), (0.05, 0.0), (0.051, 0.008), (3.0, 0.008)])
    res = run_closed_loop(make_model("M0"), PositionController(), prof, 3.0)
    late = res.t >= 2.0
    changes = np.count_nonzero(np.any(np.diff(res.duty[late], axis=0) != 0.0, axis=1))
    assert np.ptp(res.x_pst[late]) < 0.05e-3
    assert np.max(np.abs(res.x_pst[late] - 0.008)) < 0.2e-3
    assert changes < 10


def test_m0_step_from_settled_position_does_not_hunt() -> None:
    """M0 settled at 3 mm, 5 mm step at 0.4 s: within 0.5 mm of 8 mm by 0.8 s, then no stick-slip
    hunting over 1.5-2.5 s (p-p < 0.05 mm, < 10 duty changes/s)."""
    from epc_ros.control.profiles import step_5mm
    from epc_ros.models import make_model

    res = run_closed_loop(make_model("M0"), PositionController(), step_5mm(t_end=2.5), 2.5)
    late = res.t >= 1.5
    changes = np.count_nonzero(np.any(np.diff(res.duty[late], axis=0) != 0.0, axis=1))
    assert np.max(np.abs(res.x_pst[res.t >= 0.8] - 0.008)) < 0.5e-3
    assert np.ptp(res.x_pst[late]) < 0.05e-3
    assert changes < 10


def test_committed_profile_csv_is_the_named_profile() -> None:
    """launch_scripts/manoeuvres/clutch_engagement.csv (the main job's set-points) equals the named profile."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    committed = XRefProfile.from_csv(root / "launch_scripts/manoeuvres/clutch_engagement.csv")
    named = clutch_engagement()
    assert np.array_equal(committed.t, named.t) and np.array_equal(committed.x_ref, named.x_ref)
