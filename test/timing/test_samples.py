"""Stamped plant samples on the controller side: paired by stamp, every published step
answered or counted as superseded (timing/samples.py)."""

from __future__ import annotations

import random

import pytest

from epc_ros.timing.samples import StampPairing

DT = 1_000_000  # [ns]


def test_a_step_is_answered_once_both_halves_came_in_either_order():
    s = StampPairing(DT)
    assert s.pressure(0, 1e5) is None
    done = s.position(0, 1e-3)
    assert done is not None and (done.stamp_ns, done.p_ch, done.x_pst) == (0, 1e5, 1e-3)
    assert s.position(DT, 2e-3) is None  # its pressure is still to come
    done = s.pressure(DT, 2e5)
    assert done is not None and (done.stamp_ns, done.p_ch, done.x_pst) == (DT, 2e5, 2e-3)
    assert (s.answered, s.superseded, s.stale) == (2, 0, 0)


def test_steps_lost_in_between_are_counted_as_superseded():
    s = StampPairing(DT)
    s.pressure(0, 1.0)
    s.position(0, 1.0)
    s.position(3 * DT, 2.0)  # steps 1, 2 never came; step 3's pressure is late
    s.pressure(5 * DT, 3.0)  # newer than the waiting position: step 3 is superseded too
    assert s.position(5 * DT, 3.0) is not None
    assert (s.answered, s.superseded) == (2, 4)


def test_a_message_older_than_the_last_answer_is_ignored():
    s = StampPairing(DT)
    s.pressure(2 * DT, 1.0)
    s.position(2 * DT, 1.0)
    assert s.pressure(DT, 5.0) is None and s.position(DT, 5.0) is None
    assert s.stale == 2


@pytest.mark.parametrize("seed", range(20))
def test_every_published_step_is_answered_or_superseded(seed):
    """Random losses and reorderings within a step: answered + superseded = steps spanned."""
    rng = random.Random(seed)
    s = StampPairing(DT)
    for k in range(500):
        halves = [("p", k), ("x", k)]
        rng.shuffle(halves)
        for kind, j in halves:
            if rng.random() < 0.1:
                continue  # replaced in a depth-1 queue before it was taken
            (s.pressure if kind == "p" else s.position)(j * DT, float(j))
    assert s.first_ns is not None and s.last_ns is not None
    spanned = (s.last_ns - s.first_ns) // DT + 1
    assert s.answered + s.superseded == spanned
    assert s.stale == 0


def test_a_non_positive_period_is_refused():
    with pytest.raises(ValueError, match="dt_ns"):
        StampPairing(0)
