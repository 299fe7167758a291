"""The controller under loop delay and jitter: delay compensation (t_delay), hold entry, 0.3 mm criteria."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.signal import lsim

from epc_ros.control import ControllerParams, PositionController, figures, replace_params, run_closed_loop
from epc_ros.control.law import error_polynomial
from epc_ros.control.predictor import DelayPredictor
from epc_ros.control.profiles import clutch_engagement, clutch_ramps, from_knots
from epc_ros.models import M1, M2, Disturbances, Parameters

P, D = Parameters(), Disturbances()
DELAY, JITTER = 2e-3, 5e-4  # the real-time loop of issue 8


def _rest(x: float) -> np.ndarray:
    return np.array([D.p_amb + P.F_l1(x) / P.A_pst, 0.0, x])


def test_plant_input_is_the_command_history_shifted_by_the_delay() -> None:
    """The pressure observer gets the sigma_v that acted: commands stamped t act from t + T on."""
    pred = DelayPredictor(P, D, 1.5e-3)
    for k, sigma in enumerate((1.0, 2.0, 3.0)):
        pred.record(k * 1e-3, sigma)
    assert pred.plant_input(1.0e-3, 1.5e-3) == 0.0  # before the first command acted: valves closed
    assert pred.plant_input(2e-3, 3e-3) == pytest.approx(1.5)  # [0.5, 1.5] ms of the history
    assert pred.plant_input(3.5e-3, 4e-3) == pytest.approx(3.0)


def test_prediction_is_m2_over_the_in_flight_commands() -> None:
    """predict() integrates M2 (with F_d, dF_d, delta_p) over the commands of the last T: it agrees with
    a tight solve_ivp of M2's f + g sigma_v to well below what the loop resolves."""
    T = 3e-3
    pred = DelayPredictor(P, D, T)
    hist = [(-1e-3, 0.004), (0.0, -0.002), (1.3e-3, 0.006), (2.1e-3, 0.0)]
    for t, s in hist:
        pred.record(t, s)
    x0 = np.array([3.2e5, 0.02, 0.008])
    F_d, dF_d, delta_p = 40.0, 3e3, -2e4
    got = pred.predict(2.6e-3, *x0[[0, 1, 2]], F_d, dF_d, delta_p)
    m2 = M2(P, D)
    times = [t for t, _ in hist]

    def rhs(tau, x):
        sigma = hist[int(np.searchsorted(times, 2.6e-3 - T + tau, side="right")) - 1][1]  # stamped T earlier
        dx = m2.f(x) + m2.g(x) * sigma
        return dx + np.array([delta_p, (F_d + dF_d * tau) / P.m_pst, 0.0])

    ref = solve_ivp(rhs, (0.0, T), x0, method="RK45", rtol=1e-11, atol=[1e-6, 1e-12, 1e-14], max_step=1e-4).y[:, -1]
    assert got[0] == pytest.approx(ref[0], abs=20.0)  # Pa, of a ~10 kPa change
    assert got[1] == pytest.approx(ref[1], abs=2e-4)  # m/s
    assert got[2] == pytest.approx(ref[2], abs=1e-6)  # m, of a 34 um change
    assert got[3] == pytest.approx(F_d + dF_d * T)


def _m2_error_response(t_delay: float, delay: float, lam: float = 70.0) -> float:
    """Largest deviation of M2's error from the designed (s + lam)^3 response, delayed by ``delay``,
    relative to the 0.5 mm initial error."""
    cp = replace_params(ControllerParams(), {"lambda_c": lam, "e_hold": 0.0, "t_delay": t_delay})
    ctl = PositionController(cp)
    x_set, x0 = 0.008, _rest(0.0085)
    ctl.reset(0.0, x0[0], x0[2], x_ref=x_set)
    ctl.ref.reset(x_set)
    res = run_closed_loop(M2(P, D), ctl, lambda t: x_set, 0.25, x0=x0, reset_controller=False, delay=delay)
    A = np.diag(np.ones(2), 1)
    A[2] = -error_polynomial(lam, "triple")[:0:-1]
    _, e_lin, _ = lsim((A, np.zeros((3, 1)), np.array([[1.0, 0, 0]]), np.zeros((1, 1))),
                       np.zeros_like(res.t), res.t, X0=[0.5e-3, 0.0, 0.0])
    e_designed = np.interp(res.t - delay, res.t, e_lin, left=0.5e-3)
    return float(np.max(np.abs(res.x_pst - x_set - e_designed)) / 0.5e-3)


def test_delay_compensation_restores_the_designed_error_dynamics_on_m2() -> None:
    """With a 3 ms loop delay, t_delay = 3 ms gives M2 the designed error dynamics (shifted by the
    delay) as closely as the lockstep loop; uncompensated, the deviation is three times as large."""
    lockstep = _m2_error_response(0.0, 0.0)
    assert lockstep < 0.04
    assert _m2_error_response(3e-3, 3e-3) < 1.1 * lockstep
    assert _m2_error_response(0.0, 3e-3) > 3.0 * lockstep


def test_hold_is_not_entered_from_the_reference_while_the_set_point_moves() -> None:
    """The reference at rest on x_hat and w on the set-point: a held set-point enters the pressure hold,
    a slow ramp (7 mm/s) does not (the entry then used to flip the hold on and off every sample)."""
    for rate, expect in ((0.0, True), (-7e-3, False)):
        ctl = PositionController()
        x, p_ch = 0.006, _rest(0.006)[0]
        ctl.reset(0.0, p_ch, x)
        ctl.update(0.0, p_ch, x, x)
        held = []
        for k in range(1, 5):
            ctl.holding = False  # just left the hold: the reference restarted at x_hat, at rest
            ctl.ref.q = [x, 0.0, 0.0]
            ctl.update(k * 1e-3, p_ch, x, x + k * 1e-3 * rate)
            held.append(ctl.holding)
        assert held[1:] == [expect] * 3, (rate, held)


@pytest.mark.parametrize("profile", [clutch_engagement, clutch_ramps])
def test_m1_tracking_with_delay_and_jitter_within_0_3_mm_of_lockstep(profile) -> None:
    """M1, default parameters: 2 ms delay and 0.5 ms jitter change the RMS error against the filtered
    reference and against the set-point by less than 0.3 mm, without valve chatter (3 seeds)."""
    prof = profile()
    base = figures(run_closed_loop(M1(P, D), PositionController(), prof, prof.t_end))
    for seed in range(3):
        res = run_closed_loop(M1(P, D), PositionController(), prof, prof.t_end, delay=DELAY, jitter=JITTER, seed=seed)
        fig = figures(res)
        assert abs(fig.rms_error - base.rms_error) <= 0.3e-3
        assert abs(fig.rms_error_set - base.rms_error_set) <= 0.3e-3
        assert fig.switches <= 4 * max(base.switches, 20)


@pytest.mark.parametrize("x_from", [0.0, 0.003])
def test_m1_constant_set_point_with_delay_has_no_limit_cycle(x_from: float) -> None:
    """M1, 8 mm held 4 s with 2 ms delay and 0.5 ms jitter: over the last 2 s x_pst peak-to-peak
    <= 0.3 mm, |mean - 8 mm| <= 0.3 mm, and the valves mostly at rest (< 10 duty changes/s)."""
    prof = from_knots([(0.0, x_from), (0.05, x_from), (0.051, 0.008), (4.0, 0.008)])
    res = run_closed_loop(M1(P, D), PositionController(), prof, 4.0, delay=DELAY, jitter=JITTER, seed=1)
    late = res.t >= 2.0
    changes = np.count_nonzero(np.any(np.diff(res.duty[late], axis=0) != 0.0, axis=1)) / 2.0
    assert np.ptp(res.x_pst[late]) <= 0.3e-3
    assert abs(np.mean(res.x_pst[late]) - 0.008) <= 0.3e-3
    assert changes < 10


def test_m1_delay_compensation_meets_the_criteria_too() -> None:
    """t_delay = 2 ms on M1 (clutch_engagement): lockstep and delayed runs within 0.3 mm, and the
    delayed run no worse than without compensation."""
    prof = clutch_engagement()
    cp = replace_params(ControllerParams(), {"t_delay": DELAY})
    base = figures(run_closed_loop(M1(P, D), PositionController(cp), prof, prof.t_end))
    comp = figures(run_closed_loop(M1(P, D), PositionController(cp), prof, prof.t_end, delay=DELAY, jitter=JITTER))
    plain = figures(run_closed_loop(M1(P, D), PositionController(), prof, prof.t_end, delay=DELAY, jitter=JITTER))
    assert abs(comp.rms_error - base.rms_error) <= 0.3e-3 and abs(comp.rms_error_set - base.rms_error_set) <= 0.3e-3
    assert comp.rms_error <= plain.rms_error


def test_m0_hold_at_3_mm_with_3_ms_delay_has_no_pressure_limit_cycle() -> None:
    """M0, 3 mm held 4 s, 3 ms delay, 0.5 ms jitter: the hold's valves rest over the last 2 s (< 10 duty
    changes/s; without t_dwell they chased their own after-flow at ~100/s) and x_pst stays put."""
    from epc_ros.models import make_model

    prof = from_knots([(0.0, 0.0), (0.05, 0.0), (0.051, 0.003), (4.0, 0.003)])
    res = run_closed_loop(make_model("M0"), PositionController(), prof, 4.0, delay=3e-3, jitter=JITTER, seed=0)
    late = res.t >= 2.0
    changes = np.count_nonzero(np.any(np.diff(res.duty[late], axis=0) != 0.0, axis=1)) / 2.0
    assert changes < 10
    assert np.ptp(res.x_pst[late]) <= 0.3e-3 and abs(np.mean(res.x_pst[late]) - 0.003) <= 0.3e-3


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_m0_piston_stuck_short_of_its_hold_breaks_away_by_pressure(seed: int) -> None:
    """M0, 0 -> 8 mm held 4 s, sampled every 2 ms with 4 ms delay (a loaded machine's wall clock):
    the piston sticks 0.19-0.33 mm short on arrival, where the trim alone (t_break 0) leaves it
    (its rate, 76 N/s at 0.3 mm, takes 10 s to cross M0's +-680 N friction band). With the hold's
    breakaway it ends within 0.1 mm (measured 0.03-0.09 mm), at rest over 2-4 s."""
    from epc_ros.models import make_model

    prof = from_knots([(0.0, 0.0), (0.05, 0.0), (0.051, 0.008), (4.0, 0.008)])
    offsets = {}
    for t_break in (0.0, 0.5):
        res = run_closed_loop(make_model("M0"), PositionController(ControllerParams(t_break=t_break)), prof, 4.0,
                              2e-3, delay=4e-3, jitter=1.8e-3, seed=seed)
        late = res.t >= 2.0
        offsets[t_break] = float(np.mean(res.x_pst[late]) - 0.008)
        assert np.ptp(res.x_pst[late]) <= 0.05e-3
    assert offsets[0.0] < -0.15e-3, offsets  # stuck short: what the breakaway is for
    assert abs(offsets[0.5]) <= 0.1e-3, offsets
