"""Real-time stepping on absolute deadlines, driven by a scripted clock (no sleeping, no ROS)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from epc_ros.timing.deadlines import DeadlineGrid, DeadlineLoop, InputLatch, LatenessLog


class ScriptedClock:
    """A wall clock that advances only when slept on, or by a scripted stall per step."""

    def __init__(self, t: float = 100.0) -> None:
        self.t = t

    def now(self) -> float:
        return self.t

    def sleep(self, s: float) -> None:
        self.t += s


def run_loop(n: int, dt: float = 1e-3, stalls: dict[int, float] | None = None, cost: float = 0.0,
             max_catch_up: int = 200, rtf: float = 1.0):
    """Run a DeadlineLoop to step n; step k costs ``cost`` plus ``stalls[k]`` wall seconds."""
    clock = ScriptedClock()
    grid = DeadlineGrid(dt, clock.t, rtf=rtf, max_catch_up=max_catch_up)
    seen: list[tuple[int, float, float, float]] = []
    skipped: list[tuple[int, int]] = []

    def step(k: int, t_k: float, late: float) -> bool:
        seen.append((k, t_k, late, clock.t))
        clock.t += cost + (stalls or {}).get(k, 0.0)
        return k < n

    loop = DeadlineLoop(grid, step, skip=lambda a, b: skipped.append((a, b)), now=clock.now, sleep=clock.sleep)
    loop.run()
    return np.array(seen), skipped, loop.log.figures()


def test_every_step_on_its_deadline_when_nothing_is_late():
    """Steps 0..n come at wall0 + k dt with t_k = k * dt exactly, none late."""
    seen, skipped, fig = run_loop(50)
    k, t_k, late, wall = seen.T
    np.testing.assert_array_equal(k, np.arange(51))
    np.testing.assert_array_equal(t_k, np.arange(51) * 1e-3)
    np.testing.assert_allclose(wall - wall[0], t_k, atol=1e-12)
    assert np.all(np.abs(late) < 1e-9) and fig.overruns == 0 and fig.dropped == 0 and not skipped
    assert fig.steps == 50  # the step that asked to stop is not counted


def test_a_stall_is_caught_up_without_losing_a_step():
    """After a 7.5 ms stall the missed steps follow at once, every index once, then on time again."""
    seen, skipped, fig = run_loop(40, stalls={10: 7.5e-3})
    k, _, late, _ = seen.T
    np.testing.assert_array_equal(k, np.arange(41))
    assert late[11] == pytest.approx(6.5e-3) and late[17] == pytest.approx(0.5e-3)
    assert np.all(np.abs(late[19:]) < 1e-9)  # the grid is absolute: no drift after the stall
    assert fig.overruns == 6 and fig.dropped == 0 and not skipped  # steps 11..16 later than a period


def test_a_backlog_beyond_max_catch_up_is_skipped_and_counted():
    """A 50 ms stall with max_catch_up 5 drops the oldest steps; simulated time keeps pace."""
    seen, skipped, fig = run_loop(100, stalls={10: 50e-3}, max_catch_up=5)
    k = seen[:, 0].astype(int)
    assert skipped == [(11, 56)] and fig.dropped == 45  # due at 60 ms: 56..60 computed
    np.testing.assert_array_equal(k[11:17], np.arange(56, 62))  # the last 5 due, then on time
    assert np.all(np.diff(k) >= 1) and k[-1] == 100


def test_a_plant_slower_than_real_time_stays_bounded():
    """Each step costing 1.5 periods: drops keep the backlog within max_catch_up, never growing."""
    seen, _, fig = run_loop(2000, cost=1.5e-3, max_catch_up=10)
    _, t_k, late, wall = seen.T
    assert late.max() < 11 * 1.5e-3 + 1e-9  # bounded by the catch-up window
    assert abs((wall[-1] - wall[0]) - t_k[-1]) < 20e-3  # simulated time keeps pace with the wall
    assert fig.dropped > 0


def test_real_time_factor_scales_the_deadlines():
    """At rtf 2 the grid steps of 1 ms come every 0.5 ms of wall time."""
    seen, _, _ = run_loop(20, rtf=2.0)
    _, t_k, _, wall = seen.T
    np.testing.assert_allclose(wall - wall[0], t_k / 2.0, atol=1e-12)


def test_input_latch_applies_inputs_from_the_grid_point_after_receipt():
    """An input received before a deadline holds from that grid point; later ones wait."""
    latch = InputLatch(np.zeros(4))
    latch.put(1.0004, 0, 0.5)
    latch.put(1.0010, 1, 1.0)  # exactly at the deadline: in force from it
    latch.put(1.0012, 0, 0.25)
    np.testing.assert_array_equal(latch.take_until(1.000), [0, 0, 0, 0])
    np.testing.assert_array_equal(latch.take_until(1.001), [0.5, 1.0, 0, 0])
    np.testing.assert_array_equal(latch.take_until(1.002), [0.25, 1.0, 0, 0])
    latch.put(1.0025, 2, 0.0)  # no change: not counted
    latch.take_until(1.003)
    assert latch.changes == 3


def test_lateness_log_percentiles_and_overruns():
    """p50/p99/max over the window; overruns are steps later than one period."""
    log = LatenessLog(period=1e-3, window=1000)
    for late in np.linspace(0.0, 2e-3, 201):
        log.add(float(late))
    fig = log.figures()
    assert fig.steps == 201 and fig.late_max == pytest.approx(2e-3)
    assert fig.late_p50 == pytest.approx(1e-3) and fig.overruns == 100
    assert "p99" in fig.summary()


def test_lateness_log_figures_since_a_step_cover_only_the_later_steps():
    """figures(since=n): percentiles over the steps after the n-th (as a diagnostics window),
    also once the ring buffer has wrapped; counters stay totals."""
    log = LatenessLog(period=1e-3, window=100)
    for k in range(250):
        log.add(5e-3 if k < 230 else 1e-4 * (k - 229))
    fig = log.figures(since=230)
    assert fig.late_max == pytest.approx(2e-3) and fig.late_p50 == pytest.approx(1.05e-3)
    assert fig.steps == 250 and fig.overruns == 240
    assert math.isnan(log.figures(since=250).late_p50)
    assert log.figures(since=0).late_max == pytest.approx(5e-3)  # the last 100 only


def test_grid_refuses_nonsense():
    """dt, rtf must be positive and max_catch_up at least 1."""
    for args in ((0.0, 0.0), (1e-3, 0.0, 0.0), (1e-3, 0.0, 1.0, 0)):
        dt, wall0, *rest = args
        kw = dict(zip(("rtf", "max_catch_up"), rest))
        with pytest.raises(ValueError):
            DeadlineGrid(dt, wall0, **kw)


def test_a_stall_during_a_catch_up_is_planned_again():
    """A second stall in the middle of a catch-up drops what is too old: no step starts more
    than max_catch_up periods after its deadline."""
    seen, _, fig = run_loop(200, stalls={10: 8e-3, 12: 30e-3}, max_catch_up=10)
    _, _, late, _ = seen.T
    assert late.max() < 10.5e-3 and fig.dropped > 0
    assert fig.late_max == pytest.approx(late[:-1].max())


def test_an_error_in_a_step_ends_the_loop_and_reaches_its_owner():
    """The plant's stepping thread once died of a refused publish while the node stayed on the graph:
    the loop keeps the error and hands it to ``on_error`` (the node then exits); without one it raises."""
    clock = ScriptedClock()
    calls: list[int] = []

    def step(k: int, t_k: float, late: float) -> bool:
        calls.append(k)
        if k == 3:
            raise RuntimeError("cannot publish data")
        return True

    seen: list[Exception] = []
    loop = DeadlineLoop(DeadlineGrid(1e-3, clock.t), step, now=clock.now, sleep=clock.sleep, on_error=seen.append)
    loop.run()
    assert calls == [0, 1, 2, 3]
    assert loop.error is seen[0] and str(seen[0]) == "cannot publish data"
    assert loop.log.figures().steps == 3  # the failed step is not counted as done
    bare = DeadlineLoop(DeadlineGrid(1e-3, clock.t), step, now=clock.now, sleep=clock.sleep)
    calls.clear()
    with pytest.raises(RuntimeError, match="cannot publish"):
        bare.run()
    assert isinstance(bare.error, RuntimeError)
