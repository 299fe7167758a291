"""PNG figures: valid files of sensible size whose drawn lines are the data they claim."""

from __future__ import annotations

import numpy as np
import pytest

from epc_ros.cli.eval import load_trace, run
from epc_ros.evaluation import differences_of
from epc_ros.io.trace_bag import setpoint_from_bag
from epc_ros.plotting import DPI, plot_run

REF = "reference_clutch_cycle"


def test_differences_are_candidate_minus_reference_on_the_reference_base(bags_dir):
    """differences_of: zero against itself; a known offset where the indices compare."""
    ref = load_trace(bags_dir / REF)
    t, d_p, d_x = differences_of(ref, ref)
    assert t[0] == pytest.approx(0.0, abs=1e-9) and t[-1] == pytest.approx(ref.t[-1])
    assert not d_p.any() and not d_x.any()
    cand = load_trace(bags_dir / f"{REF}_p_sup_6bar")
    t, d_p, d_x = differences_of(ref, cand)
    assert np.allclose(d_p, np.interp(t, cand.t, cand.p_ch) - np.interp(t, ref.t, ref.p_ch))
    assert d_p.min() < -1e5  # 6 bar supply instead of 9.5: the chamber lags by bars


def test_run_plot_draws_outputs_differences_and_valves(bags_dir, tmp_path, png_size):
    """plot_run with a reference: a PNG of DPI * figure size whose lines are the traces,
    their differences and the candidate's four duty cycles."""
    ref, cand = load_trace(bags_dir / REF), load_trace(bags_dir / f"{REF}_p_sup_6bar")
    setpoint = (np.array([0.0, 1.0]), np.array([0.01, 0.003]))
    path, lines = plot_run(cand, tmp_path / "sub" / "run.png", reference=ref, setpoint=setpoint, title="t")
    width, height = png_size(path)
    assert (width, height) == (8 * DPI, int(round((1.6 * 5 + 1.5) * DPI)))
    assert path.stat().st_size > 20_000  # five panels of curves, not an empty canvas
    x, y = lines["x_pst: candidate"]
    assert np.array_equal(x, cand.t) and np.allclose(y, cand.x_pst * 1e3)
    assert np.allclose(lines["p_ch: reference"][1], ref.p_ch * 1e-5)
    assert np.allclose(lines["x_pst: set-point x_ref"][1], [10.0, 3.0])
    t, d_p, d_x = differences_of(ref, cand)
    assert np.array_equal(lines["dx_pst: candidate - reference"][0], t)
    assert np.allclose(lines["dx_pst: candidate - reference"][1], d_x * 1e3)
    assert np.allclose(lines["dp_ch: candidate - reference"][1], d_p * 1e-5)
    for j, valve in enumerate(("sl", "bl", "se", "be")):
        assert np.array_equal(lines[f"duty: {valve}"][1], cand.duty[:, j])
    assert cand.duty.max() == 1.0  # the valves did switch in this manoeuvre


def test_run_plot_without_reference_has_three_panels(bags_dir, tmp_path, png_size):
    """Without a reference: x_pst, p_ch and duty only, no difference panels."""
    cand = load_trace(bags_dir / REF)
    path, lines = plot_run(cand, tmp_path / "alone.png")
    assert png_size(path) == (8 * DPI, int(round((1.6 * 3 + 1.5) * DPI)))
    assert {k.split(":")[0] for k in lines} == {"x_pst", "p_ch", "duty"}


def test_eval_plot_option_writes_the_png(bags_dir, tmp_path, capsys, png_size):
    """epc-eval --plot: the indices as usual, the PNG written and its path on stderr."""
    png = tmp_path / "cmp.png"
    assert run(["--reference", str(bags_dir / REF), "--candidate", str(bags_dir / "steps_big"),
                "--plot", str(png), "--json"]) == 0
    captured = capsys.readouterr()
    assert '"chi"' in captured.out and str(png) in captured.err
    assert png_size(png)[0] == 8 * DPI


def test_eval_plot_to_an_unwritable_place_is_one_line(bags_dir, tmp_path, capsys):
    """A PNG path under a regular file: one error line, exit 2, no traceback."""
    (tmp_path / "file").write_text("")
    assert run(["--reference", str(bags_dir / REF), "--candidate", str(bags_dir / REF),
                "--plot", str(tmp_path / "file" / "x.png")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("epc-eval: error: cannot write")


def test_setpoint_of_a_bag_without_x_ref_is_none(bags_dir):
    """The reference bags are open loop: no /epc/x_ref, so no set-point to draw."""
    assert setpoint_from_bag(bags_dir / REF) is None
