"""The committed calibration (bags/calibration) against an independent M0 on manoeuvres no
bag holds: other pressures, held fractional duties, pulse widths and PWM periods that the
training set does not have. Goals (issue 11): chi <= 5 % on step-like manoeuvres, <= 10 % on
pulse manoeuvres, for the calibrated M1 (measured with the committed polytropic fit: 0.9-4.0 %).

Supply and ambient air are at one temperature in every case (M1's A2 takes the air at
T_amb on both sides).
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from epc_ros.evaluation.indices import deviation_of
from epc_ros.simulation import DutySchedule
from epc_ros.simulation.manoeuvres import pulse_train
from epc_ros.simulation.simulate import simulate_named

CALIBRATION = Path(__file__).resolve().parents[2] / "bags" / "calibration"
OFF = (0.0, 0.0, 0.0, 0.0)

UNSEEN: dict[str, tuple[str, dict[str, float], list]] = {
    "steps, both load valves, 8 bar": ("step", {"p_sup": 8e5}, [
        (0, *OFF), (0.05, 1, 1, 0, 0), (0.2, *OFF), (0.5, 0, 0, 1, 0), (0.9, 0, 0, 1, 1), (1.3, *OFF), (1.5, *OFF)]),
    "held duties sl 0.6, se 0.45, be 0.3": ("step", {}, [
        (0, *OFF), (0.05, 0.6, 0, 0, 0), (0.6, *OFF), (0.8, 0, 0, 0.45, 0), (1.5, 0, 0, 0, 0.3), (2.0, *OFF)]),
    "held duties bl 0.25, be 0.2, 9 bar": ("step", {"p_sup": 9e5}, [
        (0, *OFF), (0.05, 0, 0.25, 0, 0), (0.3, *OFF), (0.5, 0, 0, 0, 0.2), (1.0, 0, 0, 1, 0), (1.4, *OFF)]),
    "12 ms big-valve pulses": ("pulse", {}, [
        (0, *OFF), *pulse_train(0.05, 0.5, 0.05, 0.012, 1), (0.6, *OFF), *pulse_train(0.8, 1.4, 0.05, 0.012, 3),
        (1.5, *OFF)]),
    "8 ms small-valve pulses, 7.5 bar": ("pulse", {"p_sup": 7.5e5}, [
        (0, *OFF), *pulse_train(0.05, 1.0, 0.025, 0.008, 0), (1.1, *OFF), *pulse_train(1.2, 2.0, 0.025, 0.008, 2),
        (2.1, *OFF)]),
    "mixed valves, 50 ms big pulses": ("pulse", {}, [
        (0, *OFF), (0.05, 0, 1, 0, 0), (0.1, *OFF), (0.15, 1, 0, 0, 0), (0.17, *OFF), (0.2, 0, 1, 0, 0),
        (0.25, *OFF), (0.4, 0, 0, 1, 0), (0.42, *OFF), (0.5, 0, 0, 0, 1), (0.55, *OFF), (0.6, 0, 0, 1, 0),
        (0.63, *OFF), (0.8, *OFF)]),
    "PWM 20 ms: bl 50 %, be 30 %": ("pulse", {}, [
        (0, *OFF), *pulse_train(0.05, 0.45, 0.02, 0.01, 1), (0.6, *OFF), *pulse_train(0.7, 1.3, 0.02, 0.006, 3),
        (1.4, *OFF)]),
    "reference cycle at 263 K": ("step", {"T_amb": 263.0, "T_sup": 263.0}, [
        (0, *OFF), (0.05, 1, 1, 0, 0), (0.3, *OFF), (0.55, 0, 0, 1, 1), (0.62, *OFF), (0.7, 0, 0, 0.3, 0),
        (1.15, 0, 0, 1, 1), (2.0, 0, 0, 1, 1)]),
    "held duties at 12 V: sl 0.8, se 0.7": ("step", {"U_sup": 12.0}, [
        (0, *OFF), (0.05, 0.8, 0, 0, 0), (0.6, *OFF), (0.8, 0, 0, 0.7, 0), (1.4, *OFF)]),
    "313 K, 7 bar: sl fill, 10 ms be pulses": ("pulse", {"T_amb": 313.0, "T_sup": 313.0, "p_sup": 7e5}, [
        (0, *OFF), (0.05, 1, 0, 0, 0), (0.5, *OFF), *pulse_train(0.7, 1.3, 0.04, 0.01, 3), (1.4, *OFF)]),
    "5 ms big-valve pulses every 10 ms": ("pulse", {}, [
        (0, *OFF), *pulse_train(0.05, 0.5, 0.01, 0.005, 1), (0.6, *OFF)]),
}
"""name -> (kind, conditions, duty rows)."""

GOAL = {"step": 0.05, "pulse": 0.10}


@pytest.mark.parametrize("name", list(UNSEEN))
def test_calibrated_m1_follows_an_independent_m0(name):
    kind, conditions, rows = UNSEEN[name]
    schedule = DutySchedule.from_rows(rows)
    overrides = yaml.safe_load((CALIBRATION / "M1_calibrated.yaml").read_text())["parameters"]
    ref = simulate_named("M0", schedule, conditions)
    chi = deviation_of(ref, simulate_named("M1", schedule, {**overrides, **conditions})).chi
    limit = GOAL[kind]
    assert chi <= limit, f"{name}: chi {chi:.2%} > {limit:.1%}"
