"""The coil law of M1/M2 (``valve_coils = 1``): its constants are M0's, it opens and shuts
the valves when M0's armatures do, a held duty below pull-in passes nothing and one above
passes the full area (that the stepper's call pattern does not matter: test_deadtime)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from epc_ros.models import M0, M1, make_model
from epc_ros.models.parameters import Disturbances, ParameterError, Parameters, split_overrides
from epc_ros.models.valve_coil import ValveCoils, coils
from epc_ros.simulation import DutySchedule, simulate

TRAVEL = {"td_on_sl": 1.2e-3, "td_on_bl": 3.2e-3, "td_on_se": 1.2e-3, "td_on_be": 3.2e-3,
          "td_off_sl": 5.2e-3, "td_off_bl": 8.8e-3, "td_off_se": 5.2e-3, "td_off_be": 8.8e-3}
"""Travel times read off M0's valves (docs/model_notes.md)."""


def _one_valve(j: int, rows: list[tuple[float, float]], t_end: float) -> DutySchedule:
    """Schedule driving valve j only: (time, duty) rows, then closed until t_end."""
    out = []
    for t, duty in rows:
        u = [0.0] * 4
        u[j] = duty
        out.append((t, *u))
    return DutySchedule.from_rows(out + [(t_end, 0, 0, 0, 0)])


def _m0_flow_edges(j: int, rows: list[tuple[float, float]], t_end: float) -> list[tuple[float, float]]:
    """(time, open) where M0's armature j passes an eighth of its full flow area (x = d/32)."""
    res = simulate(M0(), _one_valve(j, rows, t_end), dt_out=1e-4)
    d = Parameters().valve(("sl", "bl", "se", "be")[j], "d")
    is_open = res.states[:, 3 * j + 2] > d / 32.0
    k = np.nonzero(np.diff(is_open.astype(int)))[0] + 1
    return [(float(res.t[i]), float(is_open[i])) for i in k]


def test_coil_constants_are_m0s():
    """Pull-in and release currents from M0's force balance at the seat and at the stroke
    limit (eq. 6 at rest), inductances N^2/Rel(x), full current U_sup/(R_coil + r_DS)."""
    p, d = Parameters(), Disturbances()
    sl, bl = coils(p, d)[:2]
    mu_A = p.mu0 * math.pi * p.d_arm_small ** 2 / 4
    force = (p.N_small * sl.i_pull) ** 2 / (2 * p.Rel ** 2 * mu_A)
    assert force == pytest.approx(p.s_small * p.x_0_small, rel=1e-12)
    rel2 = p.Rel - p.x_lim2_small / mu_A
    force2 = (p.N_small * sl.i_rel) ** 2 / (2 * rel2 ** 2 * mu_A)
    assert force2 == pytest.approx(p.s_small * (p.x_0_small + p.x_lim2_small), rel=1e-12)
    assert sl.L_shut == pytest.approx(p.N_small ** 2 / p.Rel) and sl.L_open > 3 * sl.L_shut
    assert bl.i_full == pytest.approx(d.U_sup / (p.R_coil_big + p.r_DS))
    assert sl.i_pull / sl.i_full == pytest.approx(0.296, abs=2e-3)  # small valves open above duty 0.30
    assert bl.i_pull / bl.i_full == pytest.approx(0.165, abs=2e-3)  # big ones above 0.17


@pytest.mark.parametrize(("j", "shut", "opens"), [(0, 0.28, 0.32), (1, 0.155, 0.18), (2, 0.28, 0.32)])
def test_pull_in_threshold_agrees_with_m0(j, shut, opens):
    """A duty held just below the coil law's pull-in duty never opens M0's valve nor M1's;
    one just above opens both (M1: the chamber's air mass stays or changes)."""
    t_end = 0.12
    assert not _m0_flow_edges(j, [(0.0, shut)], t_end)
    assert _m0_flow_edges(j, [(0.0, opens)], t_end)[0][1] == 1.0
    p, d = split_overrides({"valve_coils": 1.0})
    m1 = M1(p, d)
    x0 = m1.initial_state()
    if j >= 2:  # an exhaust valve needs air in the chamber
        x0[0] = 4e5
    pv = [p.V_d * x0[0]]  # p V is the chamber's air mass times R T_amb (isothermal M1)
    for duty in (shut, opens):
        res = simulate(m1, _one_valve(j, [(0.0, duty)], t_end), x0=x0, dt_out=1e-3)
        pv.append(res.p_ch[-1] * (p.V_d + p.A_pst * res.x_pst[-1]))
    assert abs(pv[1] - pv[0]) < 1e-3 * pv[0] < 0.05 * abs(pv[2] - pv[0])  # (solver tolerance 1e-4)


def test_opening_and_closing_instants_agree_with_m0():
    """Under the coil law with the travel times read off M0, every valve's flow opens and
    closes within 1.5 ms (opening near pull-in: within 15 %) of M0's armature passing an
    eighth of its flow area, for held duties 0.2-1 and pulses 5-50 ms, both valve sizes."""
    cases = [(j, [(0.0, duty), (0.06, 0.0)]) for j in (0, 1) for duty in (1.0, 0.6, 0.4)]
    cases += [(1, [(0.0, 0.2), (0.06, 0.0)])]
    cases += [(j, [(0.0, 1.0), (w, 0.0)]) for j in (0, 1) for w in (0.005, 0.015, 0.05)]
    for j, rows in cases:
        t_end = rows[-1][0] + 0.04
        m0 = _m0_flow_edges(j, rows, t_end)
        m1 = _flow_edges_of(j, rows, t_end)
        assert [v for _, v in m0] == [v for _, v in m1] == [1.0, 0.0], (j, rows)
        for (t0, _), (t1, _) in zip(m0, m1):
            assert abs(t1 - t0) < max(1.5e-3, 0.15 * (t0 - rows[0][0])), (j, rows, m0, m1)


def _flow_edges_of(j: int, rows: list[tuple[float, float]], t_end: float) -> list[tuple[float, float]]:
    """(time, open) changes of valve j's flow under the coil law with TRAVEL."""
    vc = ValveCoils(coils(Parameters(), Disturbances()), [TRAVEL[f"td_on_{v}"] for v in ("sl", "bl", "se", "be")],
                    [TRAVEL[f"td_off_{v}"] for v in ("sl", "bl", "se", "be")])
    edges: list[tuple[float, float]] = []
    bounds = [t for t, _ in rows[1:]] + [t_end]
    for (t0, duty), t1 in zip(rows, bounds):
        u = [0.0] * 4
        u[j] = duty
        vc.command(t0, u)
        vc.advance(t0)
        while (t_next := vc.next_change) < t1:
            before = vc.effective[j]
            vc.advance(t_next)
            if vc.effective[j] != before:
                edges.append((t_next, float(vc.effective[j])))
    return edges


def test_closing_delay_grows_with_on_time():
    """The longer a valve was on, the higher its current and the later it closes
    (M0: 6.3 ms after a 3 ms pulse of a small valve, 9.6 ms after a 50 ms one)."""
    delays = []
    for w in (0.003, 0.005, 0.01, 0.02, 0.05):
        edges = _flow_edges_of(0, [(0.0, 1.0), (w, 0.0)], w + 0.05)
        delays.append(edges[-1][0] - w)
    assert np.all(np.diff(delays) > 0) and delays[-1] - delays[0] > 2e-3


def test_held_duty_above_pull_in_passes_the_full_area():
    """Duty 0.5 on bl under the coil law is, for the chamber, the ideal valve at duty 1
    from the instant its flow opens: the same trace to the solver's tolerance."""
    p, d = split_overrides({"valve_coils": 1.0, **TRAVEL})
    half = simulate(M1(p, d), _one_valve(1, [(0.0, 0.0), (0.01, 0.5)], 0.2), dt_out=1e-4)
    t_open = next(t for t, v in _flow_edges_of(1, [(0.0, 0.0), (0.01, 0.5)], 0.2) if v == 1.0)
    ideal = simulate(M1(), DutySchedule.from_rows([(0.0, 0, 0, 0, 0), (t_open, 0, 1, 0, 0), (0.2, 0, 1, 0, 0)]),
                     dt_out=1e-4)
    np.testing.assert_allclose(half.p_ch, ideal.p_ch, rtol=2e-4)
    np.testing.assert_allclose(half.x_pst, ideal.x_pst, rtol=2e-3, atol=2e-7)


def test_supply_voltage_moves_the_threshold_as_in_m0():
    """At U_sup = 12 V the small valve's pull-in duty doubles: duty 0.5 opens neither M0's
    valve nor M1's under the coil law, while at 24 V it opens both."""
    low = Disturbances(U_sup=12.0)
    res0 = simulate(M0(Parameters(), low), _one_valve(0, [(0.0, 0.5)], 0.1), dt_out=1e-4)
    assert res0.states[:, 2].max() < 1e-6
    p = Parameters(valve_coils=1.0)
    m1_low = simulate(M1(p, low), _one_valve(0, [(0.0, 0.5)], 0.1), dt_out=1e-3)
    m1_nom = simulate(M1(p, Disturbances()), _one_valve(0, [(0.0, 0.5)], 0.1), dt_out=1e-3)
    assert m1_low.p_ch.max() == pytest.approx(low.p_amb) and m1_nom.p_ch.max() > 1.2 * low.p_amb


def test_valve_coils_is_a_switch():
    """0 (the paper's ideal valves, the default: no coil state at all) or 1; anything else
    is refused naming the symbol; M2 takes the same law."""
    assert Parameters().valve_coils == 0.0 and M1().valve_coils is None
    assert make_model("M2", Parameters(valve_coils=1.0)).valve_coils is not None
    for bad in (0.5, 2.0, -1.0):
        with pytest.raises(ParameterError, match="valve_coils"):
            Parameters(valve_coils=bad)
