"""Position control to the actuator's limit (issue 12): clutch_ramps tracking, slow-ramp lag, friction."""

from __future__ import annotations

import numpy as np
import pytest

from epc_ros.control import PositionController, run_closed_loop
from epc_ros.control.allocation import allocate_flows
from epc_ros.control.closed_loop import bound_rms, figures, rate_limited_bound, settling_time, speed_curves
from epc_ros.control.profiles import clutch_ramps, from_knots, step_5mm
from epc_ros.models import Disturbances, Parameters, make_model

SLOW = (1.3, 1.85, -5e-3 / 0.8)  # clutch_ramps' slow clutching ramp: window [s], slope [m/s]


def _ramps(model: str, p_sup: float = 9.5e5):
    prof = clutch_ramps()
    plant = make_model(model, Parameters(), Disturbances(p_sup=p_sup))
    return run_closed_loop(plant, PositionController(), prof, prof.t_end)


@pytest.mark.parametrize(("p_sup", "limit"), [(9.5e5, 1.2e-3), (6e5, 1.5e-3), (10e5, 1.5e-3)])
def test_m0_follows_clutch_ramps_near_its_limit(p_sup: float, limit: float) -> None:
    """M0 (controller on its nominal model): RMS |x_pst - x_ref| against the raw set-point within the target."""
    assert figures(_ramps("M0", p_sup)).rms_error_set <= limit


@pytest.mark.parametrize("model", ["M0", "M1"])
def test_slow_ramp_is_followed_without_lag(model: str) -> None:
    """On the 6.25 mm/s slow clutching ramp the piston is within 10 ms (0.06 mm) of the set-point on average."""
    res = _ramps(model)
    a, b, slope = SLOW
    m = (res.t > a) & (res.t < b)
    lag = np.mean(res.x_pst[m] - res.x_set[m]) / slope
    assert abs(lag) <= 10e-3, lag


def test_m1_ramps_error_is_mostly_the_actuator_speed() -> None:
    """M1: well below the 2.14 mm of the rate-limited filter before issue 12 (its physical bound: 0.84 mm)."""
    assert figures(_ramps("M1")).rms_error_set <= 1.25e-3


def test_m0_step_settles_within_a_quarter_millimetre_and_stays() -> None:
    """5 mm step 3 -> 8 mm on M0: inside +-0.25 mm within 0.4 s, then valves quiet (no hunting)."""
    step = step_5mm(0.4, 2.0)
    res = run_closed_loop(make_model("M0"), PositionController(), step, step.t_end)
    assert settling_time(res, 0.4, 0.25e-3) <= 0.4
    late = res.t >= 1.0
    changes = np.count_nonzero(np.any(np.diff(res.duty[late], axis=0) != 0.0, axis=1))
    assert changes <= 4 and np.ptp(res.x_pst[late]) <= 0.1e-3


def test_big_valve_slivers_are_left_out_on_request() -> None:
    """With big_min a big-valve share below it is 0 (small valve alone, full); at or above it unchanged."""
    flows = (1e-3, 5e-3, -1e-3, -5e-3)
    assert allocate_flows(flows, 1.5e-3, 0.0, 0.2) == [1.0, 0.0, 0.0, 0.0]
    assert allocate_flows(flows, 1.5e-3) == pytest.approx([1.0, 0.1, 0.0, 0.0])
    assert allocate_flows(flows, -3e-3, 0.0, 0.2) == pytest.approx([0.0, 0.0, 1.0, 0.4])


def test_rate_limited_bound_follows_feasible_ramps_and_caps_steps_at_full_valve_speed() -> None:
    """The physical bound equals a slow ramp; on a 10 mm step it rises no faster than M1's full-load run."""
    plant = make_model("M1")
    x_up, v_up, _, _ = speed_curves(plant)
    slow = from_knots([(0.0, 0.0), (0.1, 0.0), (1.1, 0.005), (1.5, 0.005)])
    assert bound_rms(plant, slow) < 1e-6
    step = from_knots([(0.0, 0.0), (0.1, 0.0), (0.101, 0.010), (0.6, 0.010)])
    t, y = rate_limited_bound(plant, step)
    allowed = np.interp(y[:-1], x_up, v_up) * 1e-3  # each 1 ms step at the full-load speed where it starts
    assert np.all(np.diff(y) <= np.maximum(allowed, 1e-7) + 1e-12)
    assert y[-1] == pytest.approx(0.010) and 0.1 < bound_rms(plant, step) / 0.010 < 0.5
