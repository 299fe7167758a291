"""The sweep engine as a library: closed-loop rows equal `epc-closed-loop`, and
`evaluate_many` (what calibration calls) equals resimulate + deviation_of, here and on Dask."""

from __future__ import annotations

import csv
import os
from pathlib import Path

import dask
import numpy as np
import pytest

from epc_ros.cli.closed_loop import run as closed_loop_run
from epc_ros.control import clutch_engagement
from epc_ros.evaluation import deviation_of
from epc_ros.io.trace_bag import trace_from_bag
from epc_ros.simulation.simulate import resimulate
from epc_ros.sweep import EngineError, SweepSpec, evaluate, evaluate_many, local_client, map_batches, remote_client

ROOT = Path(__file__).resolve().parents[2]
REF = ROOT / "bags/reference_clutch_cycle_p_sup_6bar"


def test_closed_loop_row_equals_epc_closed_loop(tmp_path, capsys):
    """--closed-loop rows: the tracking figures and outputs of `epc-closed-loop --set ...`."""
    spec = SweepSpec("M1", profile=clutch_engagement(), t_end=0.8)
    over = {"p_sup": 7.5e5, "T_amb": 273.0}
    row = evaluate(spec, over)
    assert row["status"] == "ok"
    out = tmp_path / "cl.csv"
    assert closed_loop_run(["--model", "M1", "--profile", "clutch_engagement", "--t-end", "0.8", "--no-step",
                            *(f"--set={k}={v!r}" for k, v in over.items()), "--out", str(out)]) == 0
    stdout = capsys.readouterr().out
    with open(out, newline="") as fh:
        data = {k: np.array([float(r[k]) for r in rows]) for rows in [list(csv.DictReader(fh))] for k in rows[0]}
    e = data["x_pst"] - data["x_r"]
    assert row["rms_error"] == pytest.approx(float(np.sqrt(np.mean(e**2))), rel=1e-12)
    assert row["max_error"] == pytest.approx(float(np.max(np.abs(e))), rel=1e-12)
    assert row["rms_error_set"] == pytest.approx(float(np.sqrt(np.mean((data["x_pst"] - data["x_set"]) ** 2))),
                                                 rel=1e-12)
    assert f"valve switchings    {row['switches']:8d}" in stdout
    assert row["p_ch_max"] == data["p_ch"].max() and row["x_pst_end"] == data["x_pst"][-1]
    # the controller holds the piston near the reference on this plant: well under 1 mm RMS
    assert 0.0 < row["rms_error"] < 1e-3


def test_closed_loop_failure_is_a_row():
    """A non-physical plant in closed loop is a row with its status, not an exception."""
    row = evaluate(SweepSpec("M1", profile=clutch_engagement(), t_end=0.2), {"V_d": -1.0})
    assert set(row) == {"status"} and row["status"].startswith("ParameterError: V_d=-1.0")


@pytest.fixture(scope="module")
def reference():
    return trace_from_bag(REF)


def _candidates() -> list[dict[str, float]]:
    return [{"A_eff_sl": f * 1.11e-6, "A_eff_be": g * 6.06e-6} for f in (0.8, 1.0, 1.25) for g in (0.9, 1.1)]


def test_evaluate_many_equals_resimulate_and_deviation_of(reference):
    """evaluate_many over calibration candidates: chi of each equals deviation_of(ref,
    resimulate(ref, model, candidate)), the calibration's own evaluation, in order."""
    spec = SweepSpec.resimulating(reference, "M1")
    cands = _candidates()
    rows = evaluate_many(spec, cands)
    assert len(rows) == len(cands)
    for cand, row in zip(cands, rows):
        dev = deviation_of(reference, resimulate(reference, "M1", cand))
        assert row["status"] == "ok"
        assert (row["chi_p"], row["chi_x"], row["chi"]) == pytest.approx((dev.chi_p, dev.chi_x, dev.chi), rel=1e-12)
    # the candidates differ in what they do to the fit: not all the same chi
    assert len({round(r["chi"], 9) for r in rows}) == len(rows)
    # the recorded conditions are those of the bag (6 bar supply), not the defaults
    assert spec.overrides["p_sup"] == pytest.approx(6e5)


def test_evaluate_many_on_a_local_cluster_equals_here(reference):
    """The same rows from two worker processes of the embedded cluster, any batch size."""
    spec = SweepSpec.resimulating(reference, "M2", rtol=1e-5)
    cands = _candidates() + [{"A_eff_sl": -1.0}]
    here = evaluate_many(spec, cands)
    assert here[-1]["status"].startswith("ParameterError: A_eff_sl=-1.0")
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), local_client(2) as client:
        assert evaluate_many(spec, cands, client, batch_size=2) == here
        assert evaluate_many(spec, cands, client) == here
        # a batch lost to the cluster (its worker died: not an error of a scenario) is an EngineError
        with pytest.raises(EngineError, match="items 0-1: KilledWorker"):
            map_batches(lambda x: os._exit(3), [1, 2], client=client, batch_size=2)


def test_unreachable_scheduler_is_an_engine_error():
    """No scheduler at the address: EngineError naming it, after the timeout, not a hang."""
    with pytest.raises(EngineError, match="cannot connect to the Dask scheduler tcp://127.0.0.1:9"):
        with remote_client("tcp://127.0.0.1:9", timeout=2.0):
            pass
