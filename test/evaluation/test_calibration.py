"""Calibration of M1's effective areas against an M0 reference."""

from __future__ import annotations

import pytest

from epc_ros.evaluation.calibration import area_overrides, calibrate
from epc_ros.models import Parameters
from epc_ros.models.parameters import load_parameter_file, save_parameter_file
from epc_ros.simulation import DutySchedule
from epc_ros.simulation.simulate import simulate_named

SHORT = DutySchedule.from_rows(
    [(0.0, 0, 0, 0, 0), (0.02, 1, 1, 0, 0), (0.25, 0, 0, 0, 0), (0.35, 0, 0, 1, 1), (0.6, 0, 0, 1, 1)]
)


def test_area_overrides_scale_the_default_areas():
    """Factors scale alpha pi d^2/4 of each valve in their group."""
    p = Parameters()
    over = area_overrides({"load": 2.0, "exhaust": 0.5})
    assert over["A_eff_bl"] == pytest.approx(2.0 * p.A_eff("bl"))
    assert over["A_eff_se"] == pytest.approx(0.5 * p.A_eff("se"))


def test_calibration_improves_chi_on_a_short_case(tmp_path):
    """Fitting load and exhaust factors lowers M1's chi against M0 on a 0.6 s manoeuvre."""
    ref = simulate_named("M0", SHORT)
    result = calibrate("M1", {"short": ref}, max_nfev=15)
    before, after = result.before["short"].chi, result.after["short"].chi
    assert after < 0.6 * before
    assert all(f > 1.0 for f in result.factors.values())  # M0's valves pass more than alpha A
    path = tmp_path / "M1.yaml"
    save_parameter_file(path, result.overrides, meta=result.meta())
    assert load_parameter_file(path) == pytest.approx(result.overrides)


def test_calibration_recovers_known_factors():
    """An M1 reference made with factors (1.3, 0.8) is fitted back to those factors."""
    truth = {"load": 1.3, "exhaust": 0.8}
    ref = simulate_named("M1", SHORT, area_overrides(truth))
    result = calibrate("M1", {"ref": ref}, max_nfev=20)
    assert result.factors == pytest.approx(truth, rel=2e-2)
    assert result.after["ref"].chi < 5e-3
