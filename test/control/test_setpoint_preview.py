"""Set-point preview (t_preview) and the causal bound: off is bit for bit today's loop; on, M1 meets 1.0 mm."""

from __future__ import annotations

import math

import numpy as np
import pytest

from epc_ros.control import ControllerParams, PositionController, replace_params, run_closed_loop
from epc_ros.control.closed_loop import bound_rms, causal_bound, causal_bound_rms, figures, profile_segments
from epc_ros.control.preview import PreviewPlanner
from epc_ros.control.profiles import clutch_ramps, from_knots
from epc_ros.models import Disturbances, ParameterError, Parameters, make_model
from epc_ros.simulation import Stepper

SLOW = (1.3, 1.85, -5e-3 / 0.8)  # clutch_ramps' slow clutching ramp: window [s], slope [m/s]


def _preview(t_preview: float) -> ControllerParams:
    return replace_params(ControllerParams(), {"t_preview": t_preview})


def _ramps(model: str, t_preview: float, p_sup: float = 9.5e5):
    prof = clutch_ramps()
    plant = make_model(model, Parameters(), Disturbances(p_sup=p_sup))
    return run_closed_loop(plant, PositionController(_preview(t_preview)), prof, prof.t_end)


def test_preview_off_ignores_a_preview_bit_for_bit() -> None:
    """t_preview = 0 (default): the same duty cycles, bit for bit, whatever preview is passed."""
    prof = clutch_ramps()
    plant = make_model("M1")
    st = Stepper(plant)
    plain, given = PositionController(), PositionController()
    rng = np.random.default_rng(1)
    u = np.zeros(4)
    for k in range(900):  # 0.9 s: up ramp, hold, start of the down ramp
        t = k * 1e-3
        if k:
            st.advance_to(t, u)
        p_ch, x_pst = plant.outputs(st.x)
        x_ref = float(prof(t))
        u = plain.update(t, p_ch, x_pst, x_ref)
        np.testing.assert_array_equal(given.update(t, p_ch, x_pst, x_ref, float(rng.uniform(-0.01, 0.03))), u)
        np.testing.assert_array_equal(plain.last.x_r, given.last.x_r)


def test_preview_changes_nothing_where_the_future_holds_nothing_new() -> None:
    """A set-point constant from the start (the shaper's approach from rest, then the hold): preview on is
    bit for bit preview off (the plan is the set-point itself and no move starts early)."""
    prof = from_knots([(0.0, 0.008), (1.5, 0.008)])
    for model in ("M1", "M2"):
        off = run_closed_loop(make_model(model), PositionController(), prof, prof.t_end)
        on = run_closed_loop(make_model(model), PositionController(_preview(0.1)), prof, prof.t_end)
        np.testing.assert_array_equal(on.x_pst, off.x_pst)
        np.testing.assert_array_equal(on.duty, off.duty)


@pytest.mark.parametrize("t_preview", [0.08, 0.1])
def test_m1_meets_the_1mm_target_on_clutch_ramps_with_preview(t_preview: float) -> None:
    """M1 at defaults: RMS |x_pst - x_ref| <= 1.0 mm with preview (1.18 mm without, at the causal bound),
    slow ramp without lag (<= 10 ms)."""
    res = _ramps("M1", t_preview)
    assert figures(res).rms_error_set <= 1.0e-3
    a, b, slope = SLOW
    m = (res.t > a) & (res.t < b)
    assert abs(np.mean(res.x_pst[m] - res.x_set[m]) / slope) <= 10e-3


@pytest.mark.parametrize(("p_sup", "limit"), [(9.5e5, 1.2e-3), (6e5, 1.5e-3)])
def test_m0_targets_still_met_with_preview(p_sup: float, limit: float) -> None:
    """M0 with t_preview = 0.1 s: within its targets (better than without: 0.35 against 0.79 mm at defaults)."""
    res = _ramps("M0", 0.1, p_sup)
    assert figures(res).rms_error_set <= limit
    a, b, slope = SLOW
    m = (res.t > a) & (res.t < b)
    assert abs(np.mean(res.x_pst[m] - res.x_set[m]) / slope) <= 10e-3


def test_preview_range_is_checked() -> None:
    """t_preview outside [0, 0.2] s is refused naming the field."""
    with pytest.raises(ParameterError, match=r"t_preview=0\.3 \[s\] is refused: must be in \[0, 0\.2\]"):
        _preview(0.3)
    with pytest.raises(ParameterError, match="t_preview"):
        _preview(-0.01)


def _planned(planner: PreviewPlanner, prof, t_end: float, dt: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(round(t_end / dt) + 1) * dt
    g = np.empty_like(t)
    for k, tk in enumerate(t):
        planner.push(float(tk), float(prof(tk)), float(prof(tk + planner.T)))
        g[k] = planner.target()
    return t, g


def test_plan_follows_a_feasible_ramp_without_lead_and_centres_a_fast_one() -> None:
    """The planned target equals a ramp the actuator can follow (no time shift); toward a ramp faster than
    the actuator it leaves early, halfway between the set-point and the backward-limited one, and meets
    the set-point at the ramp's end (the shaper, at the reachable speed, then arrives after it)."""
    p, d = Parameters(), Disturbances()
    planner = PreviewPlanner(p, d, 0.15)
    slow = from_knots([(0.0, 0.008), (0.2, 0.008), (1.0, 0.003), (1.5, 0.003)])
    t, g = _planned(planner, slow, 1.5)
    np.testing.assert_allclose(g, slow(t), atol=1e-12)
    planner.reset()
    fast = from_knots([(0.0, 0.014), (0.3, 0.014), (0.4, 0.008), (0.8, 0.008)])
    t, g = _planned(planner, fast, 0.8)
    r = fast(t)
    early = np.nonzero(g < 0.014 - 1e-9)[0][0]
    assert 0.2 < t[early] < 0.3  # leaves the plateau before the set-point does
    assert np.all(g <= r + 1e-12) and np.all(r - g <= 0.5 * 6e-3 + 1e-12)  # ahead of a move down, by half at most
    np.testing.assert_array_equal(g[t >= 0.4 - 1e-9], r[t >= 0.4 - 1e-9])


def test_incremental_backward_limiter_equals_a_full_recomputation() -> None:
    """The early-stopping update of the backward rate limiter gives the values a full pass gives."""
    p, d = Parameters(), Disturbances()
    planner = PreviewPlanner(p, d, 0.05)
    rng = np.random.default_rng(3)
    knots = np.cumsum(rng.uniform(0.005, 0.05, 40))
    prof = from_knots(list(zip(knots, rng.uniform(0.0, 0.015, 40))))
    for k in range(1500):
        t = knots[0] + k * 1e-3
        planner.push(t, float(prof(t)), float(prof(t + planner.T)))
        s, r, y = list(planner._s), list(planner._r), list(planner._y)
        full = r[:]
        for i in range(len(s) - 2, -1, -1):
            full[i] = planner._limit(r[i], full[i + 1], s[i + 1] - s[i])
        assert y == full


def test_causal_bound_lies_between_the_rate_limited_bound_and_the_causal_controller() -> None:
    """On M1 clutch_ramps: rate-limited bound < causal bound (friction crossing, fill dynamics) <= the
    causal controller (t_preview = 0); a preview beats the causal bound."""
    plant = make_model("M1")
    prof = clutch_ramps()
    causal = causal_bound_rms(plant, prof)
    assert bound_rms(plant, prof) < causal <= figures(_ramps("M1", 0.0)).rms_error_set
    assert figures(_ramps("M1", 0.1)).rms_error_set < causal
    t, y = causal_bound(plant, prof)
    r = prof(t)
    assert np.all(y[t <= 0.1] == r[t <= 0.1])  # nothing moves before the first ramp starts
    assert np.all(y[(t > 0.1) & (t <= 0.3)] <= r[(t > 0.1) & (t <= 0.3)])  # never ahead going up


def test_profile_segments_are_the_moves() -> None:
    """clutch_ramps has four moves: up, down, down (slow), down, each until the next starts."""
    prof = clutch_ramps()
    t = np.arange(3001) * 1e-3
    segs = profile_segments(prof(t))
    assert [d for _, _, d in segs] == [1, -1, -1, -1]
    assert [round(t[k0], 3) for k0, _, _ in segs] == [0.1, 0.7, 1.1, 2.2]
    assert segs[-1][1] == 3000 and math.isclose(t[segs[0][1]], 0.7)
