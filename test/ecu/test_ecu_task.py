"""The ECU task offline: with no code raised the loop with the ECU is the loop without it, bit
for bit; a lost set-point stream raises U0101-87 within the timeout + one step, the reaction
follows and the code passes once the stream is back."""

from __future__ import annotations

import numpy as np
import pytest

from epc_ros.control import ControllerParams, PositionController, clutch_ramps, run_closed_loop
from epc_ros.control.profiles import random_profile
from epc_ros.ecu import EcuParams, Status
from epc_ros.ecu.supervisor import EXHAUST
from epc_ros.models import make_model
from epc_ros.models.parameters import ParameterError

DT = 1e-3
FIELDS = ("duty", "x_pst", "p_ch", "v_pst", "x_set", "x_r", "v_hat", "F_d_hat", "sigma_v", "t_apply")


@pytest.fixture(scope="module")
def m1():
    return make_model("M1")


@pytest.mark.parametrize("flow", ["off", "on"])
@pytest.mark.parametrize("profile, timing", [
    (clutch_ramps(), {}),
    (random_profile(7, 1.5), {}),
    (random_profile(8, 1.5), {"delay": 0.002, "jitter": 0.0005, "seed": 3}),
])
def test_without_codes_the_ecu_loop_equals_the_plain_loop_bit_for_bit(m1, profile, timing, flow):
    t_end = min(profile.t_end, 1.5)
    plain = run_closed_loop(m1, PositionController(ControllerParams()), profile, t_end, **timing)
    ecu = run_closed_loop(m1, PositionController(ControllerParams()), profile, t_end,
                          ecu=EcuParams(flow_monitors=flow), **timing)
    assert not [c for c in ecu.codes if c.status & Status.TEST_FAILED]
    assert not ecu.reacting.any()
    for name in FIELDS:
        assert np.array_equal(getattr(plain, name), getattr(ecu, name)), name


def test_a_preview_controller_decides_alike_under_the_ecu(m1):
    params = ControllerParams(t_preview=0.05)
    profile = random_profile(9, 1.0)
    plain = run_closed_loop(m1, PositionController(params), profile, 1.0)
    ecu = run_closed_loop(m1, PositionController(params), profile, 1.0, ecu=EcuParams())
    assert np.array_equal(plain.duty, ecu.duty)


def raised(res, code):
    return [c.t for c in res.codes if c.code == code and c.status & Status.TEST_FAILED]


def last_setpoint_before(res, t_loss: float, period: float = 0.01) -> float:
    """The last set-point sent before the loss: a change, or the period's keep-alive."""
    sent, t_sent = np.nan, -np.inf
    for t, x in zip(res.t, res.x_set):
        if t >= t_loss:
            return t_sent
        if x != sent or t - t_sent >= period - 1e-9:
            sent, t_sent = x, t
    return t_sent


@pytest.mark.parametrize("t_loss", [0.3, 0.555])
def test_set_point_loss_raises_u0101_within_the_timeout_and_one_step(m1, t_loss):
    hold = run_closed_loop(m1, PositionController(ControllerParams()), clutch_ramps(), 1.0, ecu=EcuParams())
    res = run_closed_loop(m1, PositionController(ControllerParams()), clutch_ramps(), 1.0, ecu=EcuParams(),
                          setpoint_lost=[(t_loss, 0.8)])
    [t_raise] = raised(res, "U0101-87")
    last = last_setpoint_before(hold, t_loss)
    assert 0.03 < t_raise - last <= 0.03 + DT + 1e-9
    passed = [c.t for c in res.codes if c.code == "U0101-87" and c.t > t_raise and not c.status & Status.TEST_FAILED]
    assert passed and 0.8 <= passed[0] <= 0.8 + 4 * 0.01 + DT  # four fresh set-points (a held one: every 10 ms)
    k = int(round(t_raise / DT))
    held = res.x_set[k - 25:int(round(0.8 / DT))]  # hold: the law tracks the last set-point from before the loss
    assert np.all(held == held[0])


def test_the_exhaust_reaction_goes_out_on_the_detecting_sample_and_ends_with_the_code(m1):
    ecu = EcuParams(timeout_reaction="exhaust")
    res = run_closed_loop(m1, PositionController(ControllerParams()), clutch_ramps(), 1.2, ecu=ecu,
                          setpoint_lost=[(0.4, 0.7)])
    [t_raise] = raised(res, "U0101-87")
    k = int(round(t_raise / DT))
    assert not res.reacting[k - 1] and res.reacting[k]
    assert np.array_equal(res.duty[k], EXHAUST)
    k_pass = int(round(next(c.t for c in res.codes if c.t > t_raise) / DT))
    assert np.all(res.duty[k:k_pass] == EXHAUST) and not res.reacting[k_pass:].any()
    assert res.x_pst[k_pass] < res.x_pst[k] - 0.005  # exhausting towards x = 0 meanwhile (from 14 mm)


def test_the_safe_position_reaction_moves_the_set_point_at_the_safe_speed(m1):
    ecu = EcuParams(timeout_reaction="safe_position", safe_speed=0.02)
    res = run_closed_loop(m1, PositionController(ControllerParams()), clutch_ramps(), 1.5, ecu=ecu,
                          setpoint_lost=[(0.4, np.inf)])  # 14 mm at 20 mm/s: at 0 from about 1.13 s
    [t_raise] = raised(res, "U0101-87")
    k = int(round(t_raise / DT))
    assert res.reacting[k + 1:].all()
    slope = np.diff(res.x_set[k:k + 100]) / DT
    assert np.allclose(slope, -0.02, rtol=0.0, atol=1e-9)
    assert res.x_set[-1] == 0.0 and abs(res.x_pst[-1]) < 1e-3


def test_a_dropped_position_raises_p0805_and_closes_the_valves(m1):
    from epc_ros.faults import parse_scenario

    scenario = parse_scenario({"faults": [{"id": "drop", "kind": "dropout", "target": "x_pst",
                                           "trigger": {"at": 0.5}}]})
    res = run_closed_loop(m1, PositionController(ControllerParams()), clutch_ramps(), 1.0, ecu=EcuParams(),
                          faults=scenario)
    [t_raise] = raised(res, "P0805-31")
    assert 0.05 < t_raise - 0.499 <= 0.05 + DT + 1e-9  # the last sample at 0.499 s, the timeout 50 ms
    k = int(round(t_raise / DT))
    assert np.all(res.duty[k:] == 0.0)


def test_bad_set_point_stream_arguments_are_refused(m1):
    for kw in ({"setpoint_period": 0.0}, {"setpoint_lost": [(0.5, 0.2)]}, {"setpoint_lost": [(np.nan, 1.0)]}):
        with pytest.raises(ParameterError):
            run_closed_loop(m1, PositionController(ControllerParams()), clutch_ramps(), 0.01, ecu=EcuParams(), **kw)
