"""The ECU supervisor: timeouts detected on time, reactions, recovery, plausibility."""

from __future__ import annotations

import pytest

from epc_ros.ecu import EcuParams, EcuSupervisor
from epc_ros.ecu.supervisor import (
    CLOSED,
    EXHAUST,
    MEASUREMENT_TIMEOUT,
    POSITION_RANGE,
    PRESSURE_RANGE,
    SETPOINT_TIMEOUT,
)
from epc_ros.models.parameters import ParameterError

P, X = 3e5, 0.008


def run_setpoints(ecu: EcuSupervisor, t0: float, t1: float, x_ref: float = X, period: float = 0.01,
                  dt: float = 1e-3) -> float:
    """Samples every ``dt`` and set-points every ``period`` from t0 to t1 [s]; the end time."""
    t, next_sp = t0, t0
    while t < t1 - 1e-12:
        if t >= next_sp - 1e-12:
            ecu.setpoint(t, x_ref)
            next_sp += period
        ecu.sample(t, P, X)
        t += dt
    return t


def checks(ecu: EcuSupervisor, t0: float, t1: float, period: float = 0.005) -> float:
    """The node's timer alone (no samples, no set-points) from t0 to t1 [s], every ``period``."""
    t = t0
    while t < t1 + 1e-12:
        ecu.check(t)
        t += period
    return t


def samples_only(ecu: EcuSupervisor, t0: float, t1: float, dt: float = 1e-3) -> float | None:
    """Samples without set-points; the first time the set-point timeout is active."""
    t, first = t0, None
    while t < t1 - 1e-12:
        ecu.sample(t, P, X)
        if first is None and ecu.memory.active(SETPOINT_TIMEOUT):
            first = t
        t += dt
    return first


@pytest.mark.parametrize("timeout", [0.01, 0.03, 0.1])
def test_set_point_timeout_is_raised_on_the_first_sample_past_it(timeout):
    ecu = EcuSupervisor(EcuParams(setpoint_timeout=timeout))
    t = run_setpoints(ecu, 0.0, 1.0, period=0.005)
    last = ecu.last_setpoint
    assert not ecu.memory.active(SETPOINT_TIMEOUT)
    first = samples_only(ecu, t, t + 1.0)
    assert first is not None and timeout < first - last <= timeout + 1e-3 + 1e-9


def test_a_steady_100_hz_stream_never_times_out():
    ecu = EcuSupervisor()
    run_setpoints(ecu, 0.0, 10.0)
    assert ecu.memory.stored_codes() == []


def test_hold_keeps_the_last_set_point_and_recovers_after_four_fresh_ones():
    ecu = EcuSupervisor(EcuParams(timeout_reaction="hold"))
    t = run_setpoints(ecu, 0.0, 0.5, x_ref=0.01)
    samples_only(ecu, t, t + 0.2)
    assert ecu.memory.active(SETPOINT_TIMEOUT) and ecu.override() is None and ecu.x_ref(t + 0.2, X) == 0.01
    for k in range(3):
        ecu.setpoint(t + 0.2 + k * 0.01, 0.012)
        assert ecu.memory.active(SETPOINT_TIMEOUT)
    ecu.setpoint(t + 0.23, 0.012)
    assert not ecu.memory.active(SETPOINT_TIMEOUT) and ecu.x_ref(t + 0.23, X) == 0.012
    assert not ecu.take_reset()  # hold: the law ran all along


def test_safe_position_ramps_at_safe_speed_then_holds():
    ecu = EcuSupervisor(EcuParams(timeout_reaction="safe_position", safe_position=0.002, safe_speed=0.02))
    t = run_setpoints(ecu, 0.0, 0.5, x_ref=0.012)
    samples_only(ecu, t, t + 0.1)
    t_fail = ecu.memory.codes[SETPOINT_TIMEOUT].last_failed
    assert ecu.x_ref(t_fail, X) == pytest.approx(0.012)
    assert ecu.x_ref(t_fail + 0.25, X) == pytest.approx(0.012 - 0.02 * 0.25)
    assert ecu.x_ref(t_fail + 10.0, X) == pytest.approx(0.002)


def test_exhaust_overrides_the_duty_cycles_and_asks_for_a_reset_on_recovery():
    ecu = EcuSupervisor(EcuParams(timeout_reaction="exhaust"))
    t = run_setpoints(ecu, 0.0, 0.5)
    assert ecu.override() is None
    checks(ecu, t, t + 0.031)  # the timer alone detects it (no samples)
    assert ecu.override() == EXHAUST
    run_setpoints(ecu, t + 0.1, t + 0.2)
    assert ecu.override() is None and ecu.take_reset() and not ecu.take_reset()


def test_measurement_timeout_closes_the_valves_until_samples_return():
    ecu = EcuSupervisor(EcuParams(measurement_timeout=0.05))
    t = run_setpoints(ecu, 0.0, 0.5)
    checks(ecu, t, t + 0.04)
    assert not ecu.memory.active(MEASUREMENT_TIMEOUT)
    checks(ecu, t + 0.045, t + 0.06)
    assert ecu.memory.active(MEASUREMENT_TIMEOUT) and ecu.override() == CLOSED
    run_setpoints(ecu, t + 0.1, t + 0.2)
    assert ecu.override() is None and ecu.take_reset()


def test_the_ecus_own_stall_is_no_silence_of_its_inputs():
    """The ECU not running for 80 ms (its process not scheduled) while both streams went on: what
    was sent meanwhile comes in after it, and no timeout is raised; a stream that really stops
    is still detected on time once the ECU runs."""
    ecu = EcuSupervisor(EcuParams(setpoint_timeout=0.03, measurement_timeout=0.05))
    t = run_setpoints(ecu, 0.0, 0.5)
    checks(ecu, t + 0.08, t + 0.08)  # the timer first, then the queued samples and set-points
    t = run_setpoints(ecu, t + 0.08, t + 0.2)
    assert ecu.memory.stored_codes() == [] and ecu.stalls == 1
    last = ecu.last_setpoint
    first = samples_only(ecu, t, t + 0.1)
    assert first is not None and 0.03 < first - last <= 0.03 + 1e-3 + 1e-9


def test_timeouts_are_off_in_lockstep_and_with_zero():
    for ecu in (EcuSupervisor(timeouts=False), EcuSupervisor(EcuParams(setpoint_timeout=0.0, measurement_timeout=0.0))):
        run_setpoints(ecu, 0.0, 0.1)
        samples_only(ecu, 0.1, 5.0)
        ecu.check(100.0)
        assert ecu.memory.stored_codes() == []


@pytest.mark.parametrize("x, p, code", [(0.05, P, POSITION_RANGE), (-0.01, P, POSITION_RANGE), (X, 5e3, PRESSURE_RANGE),
                                        (X, 3e6, PRESSURE_RANGE)])
def test_implausible_samples_qualify_after_four(x, p, code):
    ecu = EcuSupervisor()
    for k in range(3):
        ecu.setpoint(k * 1e-3, X)
        ecu.sample(k * 1e-3, p, x)
    assert not ecu.memory.active(code)
    ecu.sample(3e-3, p, x)
    assert ecu.memory.active(code)
    assert ecu.override() == (CLOSED if code == POSITION_RANGE else None)


@pytest.mark.parametrize("bad, match", [({"timeout_reaction": "panic"}, "timeout_reaction"),
                                        ({"setpoint_timeout": -1.0}, "setpoint_timeout"),
                                        ({"safe_speed": 0.0}, "safe_speed"),
                                        ({"recovery_setpoints": 0}, "recovery_setpoints"),
                                        ({"safe_position": 0.1}, "safe_position"),
                                        ({"x_plausible_min": 0.04}, "x_plausible_min"),
                                        ({"measurement_timeout": float("nan")}, "measurement_timeout")])
def test_bad_parameters_are_refused_with_the_name(bad, match):
    with pytest.raises(ParameterError, match=match):
        EcuParams(**bad)
