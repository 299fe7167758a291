"""Duty schedules: zero-order hold, CSV reading and its error paths, named manoeuvres."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from epc_ros.simulation import MANOEUVRES, DutySchedule, ScheduleError, reference_clutch_cycle

ROOT = Path(__file__).resolve().parents[2]


def test_zero_order_hold():
    """Each row holds from its t until the next; before t[0] all off; the last row holds."""
    s = DutySchedule.from_rows([(0.1, 1, 0, 0, 0), (0.2, 0, 0, 0.5, 0)])
    assert list(s.at(0.05)) == [0, 0, 0, 0]
    assert list(s.at(0.1)) == [1, 0, 0, 0] and list(s.at(0.1999)) == [1, 0, 0, 0]
    assert list(s.at(0.2)) == [0, 0, 0.5, 0] and list(s.at(9.0)) == [0, 0, 0.5, 0]
    np.testing.assert_array_equal(s.sample(np.array([0.0, 0.15, 0.3]))[:, 0], [0, 1, 0])


def test_csv_round_trip(tmp_path):
    """to_csv -> from_csv reproduces the schedule exactly."""
    s = reference_clutch_cycle()
    s.to_csv(tmp_path / "s.csv")
    r = DutySchedule.from_csv(tmp_path / "s.csv")
    np.testing.assert_array_equal(r.t, s.t)
    np.testing.assert_array_equal(r.duty, s.duty)


def test_committed_reference_csv_is_the_named_manoeuvre():
    """launch_scripts/manoeuvres/reference_clutch_cycle.csv equals the named manoeuvre."""
    r = DutySchedule.from_csv(ROOT / "launch_scripts/manoeuvres/reference_clutch_cycle.csv")
    s = MANOEUVRES["reference_clutch_cycle"]()
    np.testing.assert_array_equal(r.duty, s.duty)
    assert s.t_end == 2.0


@pytest.mark.parametrize(
    "text, message",
    [
        ("t,sl,bl,se\n0,0,0,0\n", "missing column"),
        ("t,sl,bl,se,be\n0,0,0,0,0\n0.5,1,0,0,0\n0.2,0,0,0,0\n", "increase"),
        ("t,sl,bl,se,be\n0,0,0,1.5,0\n", "se"),
        ("t,sl,bl,se,be\n0,0,-0.1,0,0\n", "bl"),
        ("t,sl,bl,se,be\n0,nan,0,0,0\n", "column sl: nan is not a finite number"),
        ("t,sl,bl,se,be\n0,abc,0,0,0\n", "not a number"),
        ("t,sl,bl,se,be\n", "0 data row"),
    ],
)
def test_bad_csv_refused_with_reason(tmp_path, text, message):
    """Malformed schedules raise ScheduleError naming the problem."""
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ScheduleError, match=message):
        DutySchedule.from_csv(path)
