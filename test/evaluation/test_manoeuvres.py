"""Named manoeuvres: switch times on the 1 kHz grid, so bags hold the schedule exactly."""

from __future__ import annotations

import numpy as np

from epc_ros.simulation import MANOEUVRES, DutySchedule


def test_schedules_are_recovered_from_1khz_samples():
    """from_samples of each manoeuvre sampled at 1 kHz gives back its switching rows."""
    for name, make in MANOEUVRES.items():
        s = make()
        t = np.arange(int(round(s.t_end * 1000)) + 1) * 1e-3
        back = DutySchedule.from_samples(t, s.sample(t))
        probe = np.linspace(0.0, s.t_end, 7919)
        assert np.array_equal(back.sample(probe), s.sample(probe)), name


def test_pwm_manoeuvres_toggle_fully():
    """PWM/pulse manoeuvres drive the valves with duty 0 or 1 only."""
    for name in ("pulses_small", "pulses_big", "slow_clutching_pwm"):
        duty = MANOEUVRES[name]().duty
        assert set(np.unique(duty)) <= {0.0, 1.0}, name
