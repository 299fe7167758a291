"""Valve command dead-times of M1/M2: zero is the paper's model, a pulse is shifted by
td_on at its rising and td_off at its falling edge, the real-time call pattern agrees."""

from __future__ import annotations

import numpy as np
import pytest

from epc_ros.models import M1, M2, make_model
from epc_ros.models.deadtime import SYMBOLS, CommandDelay
from epc_ros.models.parameters import (
    ParameterError,
    Parameters,
    load_parameter_file,
    parse_assignments,
    save_parameter_file,
    split_overrides,
)
from epc_ros.simulation import DutySchedule, Stepper, reference_clutch_cycle, simulate
from epc_ros.simulation.manoeuvres import pulse_sequence

BL = 1
TD_ON, TD_OFF = 0.003, 0.010


def _pulse(t_on: float, t_off: float, t_end: float = 0.15) -> DutySchedule:
    return DutySchedule.from_rows([(0.0, 0, 0, 0, 0), (t_on, 0, 1, 0, 0), (t_off, 0, 0, 0, 0), (t_end, 0, 0, 0, 0)])


def test_zero_dead_times_are_the_papers_m1_bit_for_bit():
    """All td_* = 0 by default; the delay line forced on with zeros changes no bit of M1."""
    assert all(getattr(Parameters(), s) == 0.0 for s in SYMBOLS) and len(SYMBOLS) == 8
    assert M1().dead_times is None and M2().dead_times is None
    plain = simulate(M1(), reference_clutch_cycle(), dt_out=1e-4)

    class Forced(M1):  # the general path of the stepper, with zero delays
        @property
        def dead_times(self):
            return (0.0,) * 4, (0.0,) * 4

        @dead_times.setter
        def dead_times(self, value):
            pass

    forced = simulate(Forced(), reference_clutch_cycle(), dt_out=1e-4)
    assert np.array_equal(plain.states, forced.states)
    assert plain.solver_stats == forced.solver_stats


@pytest.mark.parametrize("name", ["M1", "M2"])
def test_single_pulse_is_shifted_by_its_edge_delays(name):
    """A bl pulse 50-65 ms with td_on 3 ms, td_off 10 ms is the undelayed pulse 53-75 ms:
    p_ch stays exactly at p_amb until 53 ms, rises right after it, and matches the
    shifted pulse throughout (so the flow also ends at 75 ms, not 65 ms); agreement to
    the solver's event location, far below what a 0.1 ms shift of an edge would move."""
    p, d = split_overrides({"td_on_bl": TD_ON, "td_off_bl": TD_OFF})
    delayed = simulate(make_model(name, p, d), _pulse(0.050, 0.065), dt_out=1e-4)
    shifted = simulate(make_model(name), _pulse(0.053, 0.075), dt_out=1e-4)
    plain = simulate(make_model(name), _pulse(0.050, 0.065), dt_out=1e-4)
    t = delayed.t
    assert np.all(delayed.p_ch[t <= 0.053 + 1e-9] == 1e5)
    assert delayed.p_ch[np.searchsorted(t, 0.0535)] > 1e5 + 100.0  # onset at 53 ms
    assert plain.p_ch[np.searchsorted(t, 0.0505)] > 1e5 + 100.0  # undelayed: rising at once
    rise = delayed.p_ch - 1e5
    end = np.argmax(rise)  # the pressure peaks where the load flow ends: at 75 ms
    assert t[end] == pytest.approx(0.075, abs=2e-4)
    assert np.max(np.abs(delayed.p_ch - shifted.p_ch)) < 1e-5 * rise.max()
    assert np.max(np.abs(delayed.x_pst - shifted.x_pst)) < 1e-4 * delayed.x_pst.max()
    dp_per_sample = np.max(np.abs(np.diff(shifted.p_ch)))  # [Pa] in 0.1 ms: a 0.1 ms shift
    assert np.max(np.abs(delayed.p_ch - shifted.p_ch)) < 1e-3 * dp_per_sample
    assert rise.max() > 1.3 * (plain.p_ch.max() - 1e5)  # open 22 ms instead of 15 ms


@pytest.mark.parametrize("overrides", [
    {"td_on_bl": TD_ON, "td_off_bl": TD_OFF, "td_on_se": 0.0015, "td_off_se": 0.008},
    {"valve_coils": 1.0, "td_on_bl": 0.0032, "td_off_bl": 0.0088, "td_on_se": 0.0012, "td_off_se": 0.0052},
], ids=["dead-times", "coil law"])
def test_real_time_ticks_match_the_offline_run(overrides):
    """Stepping by advance_to every 1 ms with the command latched (the plant's pattern)
    through pulses, a PWM train and a held duty gives the offline simulation's trace: the
    delay line (and the coil law's current) does not depend on call sizes."""
    p, d = split_overrides(overrides)
    rows = [(0.0, 0, 0, 0, 0)] + pulse_sequence(0.01, [(0.012, 1), (0.02, 2), (0.006, 1)], 0.03)
    rows += [(0.15, 0, 0, 0.5, 0), (0.2, 0, 0, 0, 0)]
    schedule = DutySchedule.from_rows(rows + [(0.3, 0, 0, 0, 0)])
    model = M1(p, d)
    offline = simulate(model, schedule, dt_out=1e-3)
    st = Stepper(model)
    ticks = np.empty_like(offline.states)
    ticks[0] = st.x
    for k in range(1, offline.t.size):
        ticks[k] = st.advance_to(offline.t[k], schedule.at(offline.t[k - 1]))
    np.testing.assert_allclose(ticks[:, 0], offline.p_ch, rtol=2e-4)
    np.testing.assert_allclose(ticks[:, 2], offline.x_pst, rtol=2e-3, atol=2e-7)


def test_command_delay_edges_and_supersession():
    """Rising edges wait td_on, falling td_off; a change that would take effect no later
    than a pending one replaces it (reopened before closing: stays open; a pulse shorter
    than td_on - td_off never reaches the valve)."""
    cd = CommandDelay([0.002] * 4, [0.010] * 4)
    cd.command(0.0, [1, 0, 0, 0])
    cd.advance(0.0019)
    assert cd.effective[0] == 0.0 and cd.next_change == pytest.approx(0.002)
    cd.advance(0.002)
    assert cd.effective[0] == 1.0 and cd.next_change == np.inf
    cd.command(0.005, [0, 0, 0, 0])  # closes at 15 ms ...
    cd.command(0.008, [1, 0, 0, 0])  # ... but reopened at 8 + 2 = 10 ms < 15 ms: never closes
    for t in np.arange(0.005, 0.03, 1e-4):
        cd.advance(t)
        assert cd.effective[0] == 1.0
    slow_open = CommandDelay([0.010] * 4, [0.001] * 4)
    slow_open.command(0.0, [0, 0, 0, 1])
    slow_open.command(0.004, [0, 0, 0, 0])  # off due at 5 ms, before the on at 10 ms
    for t in np.arange(0.0, 0.03, 1e-4):
        slow_open.advance(t)
        assert slow_open.effective[3] == 0.0


def test_dead_time_symbols_are_parameters_with_bounds(tmp_path):
    """td_* are accepted by --set and parameter files in [0, 50 ms] and refused outside,
    naming the symbol; they count as parameters of the model (size index)."""
    over = parse_assignments(["td_on_sl=0.002", "td_off_be=0.012"])
    p, _ = split_overrides(over)
    assert (p.td_on_sl, p.td_off_be) == (0.002, 0.012)
    path = tmp_path / "cal.yaml"
    save_parameter_file(path, {**over, "A_eff_sl": 1.2e-6})
    assert load_parameter_file(path)["td_off_be"] == 0.012
    for bad in (-1e-3, 0.051, float("nan")):
        with pytest.raises(ParameterError, match="td_off_sl"):
            split_overrides({"td_off_sl": bad})
    n = len(M1().structure.parameters)
    assert len(M1(p).structure.parameters) == n + 8
    assert len(M2(p).structure.parameters) == len(M2().structure.parameters) + 8
