"""timebase: strictly increasing times and the zero-order hold."""

from __future__ import annotations

import numpy as np

from epc_ros.timebase import first_not_increasing, held_index, hold


def test_first_not_increasing_names_the_first_sample_out_of_order():
    """None for strictly increasing times; else the first sample not after its predecessor."""
    assert first_not_increasing(np.array([0.0, 0.1, 0.2])) is None
    assert first_not_increasing(np.array([0.0])) is None
    assert first_not_increasing(np.array([0.0, 0.1, 0.1, 0.05])) == 2
    assert first_not_increasing(np.array([1.0, 0.5])) == 1


def test_hold_takes_the_last_knot_at_or_before_each_time():
    """A knot is in force from its own time on; before the first, ``before`` holds (for one
    time too, on read-only values, which stay as they are)."""
    knots, values = np.array([0.1, 0.2]), np.array([[1.0, 2.0], [3.0, 4.0]])
    values.setflags(write=False)
    assert hold(knots, values, np.asarray(0.05)).tolist() == [0, 0]
    assert hold(knots, values, np.asarray(0.15)).tolist() == [1, 2]
    assert hold(knots, values[:, 1], np.asarray(0.05)).tolist() == 0
    assert values.tolist() == [[1, 2], [3, 4]]
    t = np.array([0.0, 0.1, 0.15, 0.2, 9.0])
    assert held_index(knots, t).tolist() == [-1, 0, 0, 1, 1]
    assert hold(knots, values, t).tolist() == [[0, 0], [1, 2], [1, 2], [3, 4], [3, 4]]
    assert hold(knots, values[:, 0], t, before=-1.0).tolist() == [-1, 1, 1, 3, 3]
