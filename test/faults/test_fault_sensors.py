"""The sensor stage: nominal sensor (ideal by default) and the sensor fault kinds."""

from __future__ import annotations

import numpy as np
import pytest

from epc_ros.faults import FaultEngine
from epc_ros.faults.sensors import SensorChannel

N = 10_000


def _published(sc, values: np.ndarray, signal: str = "x_pst", dt: float = 1e-3) -> list[float | None]:
    """What the sensor stage publishes for the true ``values`` of ``signal``, one per step."""
    eng = FaultEngine(sc, dt)
    out = []
    for k, v in enumerate(values):
        eng.begin_step(k * dt, {"x_pst": 0.0, "p_ch": 1e5, "v_pst": 0.0})
        out.append(eng.publish(signal, float(v)))
    return out


def _ramp(n: int = N) -> np.ndarray:
    """A moving true signal: x_pst from 0 to 20 mm."""
    return np.linspace(0.0, 0.02, n)


def test_the_default_sensor_is_ideal_bit_for_bit(scenario):
    """No sensors section and no fault: every published value is the true one, exactly."""
    values = _ramp() * np.pi
    assert _published(scenario(), values) == values.tolist()


def test_stuck_sensor_is_constant_while_the_plant_moves(scenario, held):
    """x_pst stuck from 0.1 s on a filling M1: the published value stays at its onset value
    while the true stroke moves by millimetres."""
    run = held("M1", [1, 1, 0, 0], scenario({"id": "s", "kind": "stuck", "target": "x_pst",
                                             "trigger": {"at": 0.1}}), 0.3)
    pub, true = run.trace.x_pst, run.x_pst_true
    assert np.all(pub[100:] == true[100])
    assert true[-1] - true[100] > 2e-3
    assert np.array_equal(pub[:100], true[:100])


@pytest.mark.parametrize("signal,std", [("x_pst", 1e-4), ("p_ch", 2e3)])
def test_noise_std_within_5_percent_and_reproducible_by_seed(signal, std, scenario):
    """10 k samples of a noise fault: sample std within 5 % of ``std``, mean within 4 sigma /
    sqrt(N) of 0; the same seed gives the same samples, another seed others."""
    values = _ramp() if signal == "x_pst" else np.linspace(1e5, 6e5, N)
    sc = scenario({"id": "n", "kind": "noise", "target": signal, "std": std, "seed": 5})
    err = np.array(_published(sc, values, signal)) - values
    assert abs(err.std() / std - 1.0) < 0.05
    assert abs(err.mean()) < 4 * std / np.sqrt(N)
    assert np.array_equal(np.array(_published(sc, values, signal)) - values, err)
    other = scenario({"id": "n", "kind": "noise", "target": signal, "std": std, "seed": 6})
    assert not np.array_equal(np.array(_published(other, values, signal)) - values, err)


def test_noise_without_seed_follows_the_scenario_seed(scenario):
    """A noise fault without its own seed draws from the scenario seed and its id."""
    f = {"id": "n", "kind": "noise", "target": "x_pst", "std": 1e-4}
    a = _published(scenario(f, seed=1), _ramp(100))
    assert a == _published(scenario(f, seed=1), _ramp(100))
    assert a != _published(scenario(f, seed=2), _ramp(100))


def test_nominal_sensor_noise_and_resolution(scenario):
    """A nominal sensor of resolution r and noise s: values on the r grid, error std near
    sqrt(s^2 + r^2/12)."""
    r, s = 1e-5, 2e-5
    sc = scenario(sensors={"x_pst": {"resolution": r, "noise": s}}, seed=9)
    values = _ramp()
    pub = np.array(_published(sc, values))
    assert np.allclose(pub / r, np.round(pub / r), rtol=0, atol=1e-6)
    assert abs((pub - values).std() / np.sqrt(s**2 + r**2 / 12) - 1.0) < 0.05


@pytest.mark.parametrize("resolution", [1e-5, 3.7e-4, 2.5e-3])
def test_quantisation_never_exceeds_half_a_step(resolution, scenario):
    """Quantised x_pst: |published - true| <= r/2 (to rounding) and on the r grid."""
    values = _ramp() + np.random.default_rng(0).uniform(-1e-3, 1e-3, N)
    sc = scenario({"id": "q", "kind": "quantisation", "target": "x_pst", "resolution": resolution})
    pub = np.array(_published(sc, values))
    assert np.max(np.abs(pub - values)) <= resolution / 2 * (1 + 1e-9)
    assert np.max(np.abs(pub - values)) > 0.45 * resolution
    assert np.allclose(pub / resolution, np.round(pub / resolution), rtol=0, atol=1e-9)


def test_bias_and_gain_are_exact(scenario):
    """gain 1.5 then bias +200 Pa on p_ch: published = 1.5 y + 200."""
    values = np.linspace(1e5, 6e5, 50)
    sc = scenario({"id": "g", "kind": "gain", "target": "p_ch", "gain": 1.5},
                  {"id": "b", "kind": "bias", "target": "p_ch", "bias": 200.0})
    assert _published(sc, values, "p_ch") == [1.5 * v + 200.0 for v in values]


def test_spike_lasts_one_step_by_default_and_its_duration_otherwise(scenario):
    """A spike at 0.01 s: one step of +amplitude; with duration 3 ms, three steps."""
    values = np.zeros(30)
    one = _published(scenario({"id": "s", "kind": "spike", "target": "x_pst", "amplitude": 0.004,
                               "trigger": {"at": 0.01}}), values)
    assert [k for k, v in enumerate(one) if v != 0.0] == [10]
    assert one[10] == 0.004
    three = _published(scenario({"id": "s", "kind": "spike", "target": "x_pst", "amplitude": 0.004,
                                 "trigger": {"at": 0.01}, "duration": 0.003}), values)
    assert [k for k, v in enumerate(three) if v != 0.0] == [10, 11, 12]


def test_dropout_publishes_nothing_for_its_duration(scenario):
    """A dropout of p_ch for 5 ms from 0.01 s: no message at steps 10-14, the true value around."""
    values = np.linspace(1e5, 2e5, 30)
    pub = _published(scenario({"id": "d", "kind": "dropout", "target": "p_ch", "trigger": {"at": 0.01},
                               "duration": 0.005}), values, "p_ch")
    assert [k for k, v in enumerate(pub) if v is None] == [10, 11, 12, 13, 14]
    assert pub[15] == values[15] and pub[9] == values[9]


def test_extra_delay_publishes_the_value_of_n_steps_ago(scenario):
    """A 5 ms delay on a 1 ms grid from 0.02 s: published[k] = true[k - 5]."""
    values = _ramp(60)
    pub = _published(scenario({"id": "d", "kind": "delay", "target": "x_pst", "delay": 0.005,
                               "trigger": {"at": 0.02}}), values)
    assert pub[:20] == values[:20].tolist()
    assert pub[20:] == values[15:55].tolist()


def test_sensor_faults_on_one_signal_leave_the_other_alone(scenario):
    """A stuck x_pst does not touch p_ch."""
    sc = scenario({"id": "s", "kind": "stuck", "target": "x_pst"})
    values = np.linspace(1e5, 2e5, 10)
    assert _published(sc, values, "p_ch") == values.tolist()
    assert SensorChannel("p_ch", sc, 1e-3).faults == {}
