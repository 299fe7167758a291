"""Calibration of M1/M2: areas and valve dead-times fitted jointly over a training set,
leave-one-bag-out cross-validation, the parameter file and the CLI."""

from __future__ import annotations

import math

import numpy as np
import pytest

from epc_ros.cli.calibrate import run as calibrate_cli
from epc_ros.cli.report import run as report_cli
from epc_ros.evaluation.calibration import (
    CV_FILE,
    MODES,
    area_overrides,
    cross_validate,
    deviations,
    fit,
    load_cross_validation,
)
from epc_ros.io.trace_bag import trace_from_bag, write_trace_bag
from epc_ros.models import Parameters, make_model
from epc_ros.models.parameters import VALVE_SIZE, load_parameter_file, save_parameter_file, split_overrides
from epc_ros.simulation import DutySchedule
from epc_ros.simulation.simulate import simulate_named

SHORT = DutySchedule.from_rows(
    [(0.0, 0, 0, 0, 0), (0.02, 1, 1, 0, 0), (0.25, 0, 0, 0, 0), (0.35, 0, 0, 1, 1), (0.6, 0, 0, 1, 1)]
)
PULSES = DutySchedule.from_rows([  # rising and falling edges of every valve, 0.45 s
    (0.0, 0, 0, 0, 0), (0.02, 1, 0, 0, 0), (0.04, 0, 0, 0, 0), (0.07, 0, 1, 0, 0), (0.085, 0, 0, 0, 0),
    (0.12, 1, 1, 0, 0), (0.17, 0, 0, 0, 0), (0.22, 0, 0, 1, 0), (0.24, 0, 0, 0, 0), (0.27, 0, 0, 0, 1),
    (0.282, 0, 0, 0, 0), (0.31, 0, 0, 1, 0), (0.33, 0, 0, 0, 0), (0.36, 0, 0, 1, 1), (0.45, 0, 0, 1, 1),
])
TRUTH_TD = {"td_on_sl": 1.0e-3, "td_off_sl": 6.0e-3, "td_on_bl": 2.5e-3, "td_off_bl": 12.0e-3,
            "td_on_se": 1.5e-3, "td_off_se": 8.0e-3, "td_on_be": 3.0e-3, "td_off_be": 10.0e-3}
TRUTH_AREAS = {"sl": 1.2, "bl": 1.1, "se": 1.3, "be": 0.9}
TRUTH_TRAVEL = {"td_on_small": 0.8e-3, "td_off_small": 4.0e-3, "td_on_big": 2.0e-3, "td_off_big": 6.5e-3}
TRUTH_TRAVEL_TD = {s: TRUTH_TRAVEL[f"td_{s.split('_')[1]}_{VALVE_SIZE[s.split('_')[2]]}"] for s in TRUTH_TD}
"""Travel times under the coil law (one pair per valve size), as the eight td_* symbols."""


def test_area_overrides_scale_the_default_areas():
    """Factors scale alpha pi d^2/4 of each valve in their group."""
    p = Parameters()
    over = area_overrides({"load": 2.0, "exhaust": 0.5})
    assert over["A_eff_bl"] == pytest.approx(2.0 * p.A_eff("bl"))
    assert over["A_eff_se"] == pytest.approx(0.5 * p.A_eff("se"))


def test_calibration_recovers_known_dead_times_from_a_bag(tmp_path):
    """An M1 bag made with known areas and dead-times (a 0.45 s pulse sequence) is fitted
    back to them from the paper's start (areas x1, dead-times 2/10 ms): every dead-time
    within 0.05 ms, every area within 0.5 %; the bag's own record of them is not used."""
    truth = {**area_overrides(TRUTH_AREAS, "areas"), **TRUTH_TD}
    made = simulate_named("M1", PULSES, truth)
    ref = trace_from_bag(write_trace_bag(tmp_path / "made_with_dead_times", made))
    result = fit("M1", {"bag": ref}, "dead-times", max_nfev=30)
    for s, v in TRUTH_TD.items():
        assert result.overrides[s] == pytest.approx(v, abs=5e-5), s
    assert result.factors == pytest.approx(TRUTH_AREAS, rel=5e-3)
    after = deviations("M1", {"bag": ref}, result.overrides)["bag"].chi
    before = deviations("M1", {"bag": ref}, MODES["dead-times"].defaults())["bag"].chi
    assert after < 1e-3 < 0.05 < before


def test_calibration_recovers_known_travel_times_under_the_coil_law(tmp_path):
    """The same with the coil law (mode ``coils``): an M1 bag made with valve_coils = 1,
    known areas, friction steepness and travel times (one pair per valve size) is fitted
    back to them from M0's travel times and u_fr 1000 s/m: every travel time within 0.1 ms,
    every area and u_fr within 0.5 %."""
    truth_td = TRUTH_TRAVEL_TD
    truth = {**area_overrides(TRUTH_AREAS, "areas"), **truth_td, "u_fr": 3000.0, "valve_coils": 1.0}
    made = simulate_named("M1", PULSES, truth)
    ref = trace_from_bag(write_trace_bag(tmp_path / "made_with_coils", made))
    result = fit("M1", {"bag": ref}, "coils", max_nfev=30)
    assert result.overrides["valve_coils"] == 1.0
    for s, v in truth_td.items():
        assert result.overrides[s] == pytest.approx(v, abs=1e-4), s
    assert result.factors == pytest.approx(TRUTH_AREAS, rel=5e-3)
    assert result.overrides["u_fr"] == pytest.approx(3000.0, rel=5e-3)
    assert MODES["coils"].defaults()["valve_coils"] == 0.0  # "before" is the paper's M1


def test_calibration_recovers_a_known_polytropic_exponent(tmp_path):
    """Mode ``polytropic``: an M1 bag made under the coil law with a chamber exponent n_pol
    1.25 (between isothermal and adiabatic) and known areas is fitted back from n_pol 1.1:
    n_pol within 0.2 %, every area within 0.5 %; "before" is the isothermal paper M1."""
    truth_td = TRUTH_TRAVEL_TD
    truth = {**area_overrides(TRUTH_AREAS, "areas"), **truth_td, "valve_coils": 1.0, "n_pol": 1.25}
    made = simulate_named("M1", PULSES, truth)
    ref = trace_from_bag(write_trace_bag(tmp_path / "made_polytropic", made))
    result = fit("M1", {"bag": ref}, "polytropic", max_nfev=30)
    assert result.overrides["n_pol"] == pytest.approx(1.25, rel=2e-3)
    assert result.factors == pytest.approx(TRUTH_AREAS, rel=5e-3)
    assert MODES["polytropic"].defaults()["n_pol"] == 1.0


def test_m2_calibration_fits_its_damping_in_place_of_the_friction(tmp_path):
    """M2 has no friction (A2 of the control model): where M1's modes fit u_fr, M2's fit its
    piston damping k_pst, the one dissipation it has. An M2 bag made under the coil law with
    k_pst 3 times the paper's is fitted back within 1 %, the areas within 0.5 %; "before" is
    the paper's k_pst."""
    space = MODES["coils"].for_model("M2")
    assert "k_pst" in space.names and "u_fr" not in space.names
    truth = {**area_overrides(TRUTH_AREAS, "areas"), **TRUTH_TRAVEL_TD, "valve_coils": 1.0,
             "k_pst": 3.0 * Parameters().k_pst}
    made = simulate_named("M2", PULSES, truth)
    ref = trace_from_bag(write_trace_bag(tmp_path / "made_with_damping", made))
    result = fit("M2", {"bag": ref}, "coils", max_nfev=30)
    assert result.overrides["k_pst"] == pytest.approx(3.0 * Parameters().k_pst, rel=1e-2)
    assert result.factors == pytest.approx(TRUTH_AREAS, rel=5e-3)
    assert space.defaults()["k_pst"] == Parameters().k_pst


def test_coil_law_generalises_where_dead_times_do_not():
    """Trained on M0's pulse sequence, M1 is scored on an M0 manoeuvre it has not seen:
    held fractional duties (sl 0.5, se 0.3 and 0.25, be 0.4) and pulses of other widths.
    The coil law keeps M1 near 5 % there (measured 4.6 %) and well closer than the edge
    dead-times (9.8 %), which pass a held duty d as d times the area where M0's valve opens
    fully or not at all (both fit the training pulses to 1.5 %)."""
    train = {"m0": simulate_named("M0", PULSES)}
    unseen = DutySchedule.from_rows([
        (0.0, 0, 0, 0, 0), (0.02, 0.5, 0, 0, 0), (0.12, 0, 1, 0, 0), (0.132, 0, 0, 0, 0), (0.16, 1, 1, 0, 0),
        (0.22, 0, 0, 0, 0), (0.26, 0, 0, 0.3, 0), (0.36, 0, 0, 0.25, 0), (0.42, 0, 0, 0, 0.4), (0.46, 0, 0, 0, 0),
        (0.5, 0, 0, 0, 1), (0.525, 0, 0, 0, 0), (0.6, 0, 0, 0, 0)])
    test = {"m0": simulate_named("M0", unseen)}
    chi = {}
    for mode in ("dead-times", "coils"):
        fitted = fit("M1", train, mode, max_nfev=15)
        chi[mode] = deviations("M1", test, fitted.overrides)["m0"].chi
    assert chi["coils"] < 0.055 and chi["coils"] < 0.6 * chi["dead-times"], chi


def test_leave_one_bag_out_fits_each_fold_without_its_bag():
    """Two M1 references made with different load/exhaust factors: the full fit is a
    compromise, but each held-out chi is that of the *other* bag's factors (the fold
    recovers them), so no information of the held-out bag leaks into its fold."""
    truth = {"a": {"load": 1.3, "exhaust": 0.8}, "b": {"load": 0.9, "exhaust": 1.2}}
    refs = {k: simulate_named("M1", SHORT, area_overrides(f)) for k, f in truth.items()}
    cv = cross_validate("M1", refs, "factors", max_nfev=20)
    assert set(cv.held_out) == set(refs) == set(cv.training) == set(cv.before)
    for name, other in (("a", "b"), ("b", "a")):
        expected = deviations("M1", {name: refs[name]}, area_overrides(truth[other]))[name].chi
        assert cv.held_out[name].chi == pytest.approx(expected, rel=0.05)
        assert cv.held_out[name].chi > 1.2 * cv.training[name].chi
    assert cv.score() == pytest.approx(math.sqrt(np.mean([d.chi ** 2 for d in cv.held_out.values()])))


def test_dead_times_improve_m1_on_m0_pulses():
    """On an M0 pulse sequence the joint fit of areas and dead-times beats areas alone by
    more than 2x, and lands on M0's own valve timing: every valve opens 1-4 ms after its
    command (M0: 3-4 ms to an eighth of the full area) and the load valves close 5-15 ms
    after it (M0: 6-17 ms). (The small exhaust valve's closing delay is not asserted: the
    fit trades it against M1's creeping sigmoid friction, docs/model_notes.md.)"""
    ref = {"m0": simulate_named("M0", PULSES)}
    areas = fit("M1", ref, "areas", max_nfev=15)
    both = fit("M1", ref, "dead-times", max_nfev=15)
    chi_areas = deviations("M1", ref, areas.overrides)["m0"].chi
    chi_both = deviations("M1", ref, both.overrides)["m0"].chi
    assert chi_both < 0.5 * chi_areas
    for v in ("sl", "bl", "se", "be"):
        assert 1e-3 < both.overrides[f"td_on_{v}"] < 4e-3, v
    for v in ("sl", "bl"):
        assert 5e-3 < both.overrides[f"td_off_{v}"] < 15e-3, v


def test_cli_writes_parameter_file_and_summary_the_report_shows(tmp_path, capsys):
    """epc-calibrate on two short bags: a table per bag, <model>_calibrated.yaml whose
    parameters are symbols --set accepts, and cross_validation.yaml; epc-report then shows
    each bag's held-out chi, the dead-time variant's 26 parameters in the size table, and
    refuses a parameter file that no longer matches the summary. The fits ran on the embedded
    Dask cluster (2 workers) and give exactly what they give in one process."""
    bags = tmp_path / "bags"
    write_trace_bag(bags / "short", simulate_named("M0", SHORT))
    write_trace_bag(bags / "short_6bar", simulate_named("M0", SHORT, {"p_sup": 6e5}))
    cal, docs = tmp_path / "cal", tmp_path / "docs"
    docs.mkdir()
    assert calibrate_cli(["--bags", str(bags), "--variant", "M1:areas", "--variant", "M1:dead-times",
                          "--max-nfev", "3", "--out-dir", str(cal), "--workers", "2"]) == 0
    text, err = capsys.readouterr()
    assert "epc-calibrate: M1:dead-times: fit 3/3 without short_6bar" in err.splitlines()  # progress
    assert calibrate_cli(["--bags", str(bags), "--variant", "M1:areas", "--variant", "M1:dead-times",
                          "--max-nfev", "3", "--out-dir", str(tmp_path / "here"), "--workers", "0"]) == 0
    assert load_cross_validation(tmp_path / "here" / CV_FILE) == load_cross_validation(cal / CV_FILE)
    assert "short_6bar" in text and "held-out" in text
    over = load_parameter_file(cal / "M1_calibrated.yaml")
    assert {s for s in over if s.startswith("A_eff_")} == {f"A_eff_{v}" for v in ("sl", "bl", "se", "be")}
    p, d = split_overrides(over)
    cv = load_cross_validation(cal / CV_FILE)
    best = next(v for v in cv["variants"] if v["label"] == cv["best"]["M1"])
    assert best["parameters"] == over and len(cv["variants"]) == 2
    assert (make_model("M1", p, d).dead_times is not None) == (best["mode"] == "dead-times")

    assert report_cli(["--bags", str(bags), "--calibration", str(cal), "--docs", str(docs)]) == 0
    report = (docs / "simplification_report.md").read_text()
    capsys.readouterr()
    dt = next(v for v in cv["variants"] if v["mode"] == "dead-times")
    for bag, chi in dt["chi_held_out"].items():
        row = next(line for line in report.splitlines() if line.startswith(f"| {bag} | ") and "**" in line)
        assert f"**{100 * chi:.2f}**" in row
    params_row = next(line for line in report.splitlines() if line.startswith("| parameters (1)"))
    assert " 26 " in params_row and " 18 " in params_row

    other = next(v for v in cv["variants"] if v["label"] != cv["best"]["M1"])
    save_parameter_file(cal / "M1_calibrated.yaml", other["parameters"])
    assert report_cli(["--bags", str(bags), "--calibration", str(cal), "--docs", str(docs)]) == 2
    assert "re-run epc-calibrate" in capsys.readouterr().err


@pytest.mark.parametrize("argv, needle", [
    (["--variant", "M3:areas"], "--variant"),
    (["--variant", "M1:everything"], "--variant"),
    (["--max-nfev", "0"], "--max-nfev"),
    (["--workers", "-1"], "--workers"),
    (["--scheduler", "localhost:8786"], "--scheduler"),
])
def test_cli_bad_arguments_exit_2_with_one_line(tmp_path, capsys, argv, needle):
    """Unknown variants or a non-positive iteration limit: one line on stderr, exit 2."""
    assert calibrate_cli([*argv, "--bags", str(tmp_path), "--out-dir", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and needle in err and not (tmp_path / "o").exists()
