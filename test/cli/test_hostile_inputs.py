"""The hostile inputs listed in issue 13 ("What was measured"), one by one, against every
offline tool: each ends in one ``PROG: error: ...`` line naming the problem and exit 2
(or, where the input is usable, exit 0), never a traceback."""

from __future__ import annotations

import dataclasses
import gzip
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from epc_ros.cli import calibrate, closed_loop, make_bags, report, sim
from epc_ros.cli import eval as eval_cli
from epc_ros.io.trace_bag import write_trace_bag

ROOT = Path(__file__).resolve().parents[2]
DUTY = ROOT / "launch_scripts/manoeuvres/reference_clutch_cycle.csv"
HEADER = "t,sl,bl,se,be\n"
ROW = "0,0,0,0,0\n"


def _duty_files() -> dict[str, bytes]:
    text = DUTY.read_text()
    return {
        "one_row_t0": (HEADER + ROW).encode(),
        "last_t_1e6": (HEADER + ROW + "1e6,0,0,0,0\n").encode(),
        "last_t_1.7e308": (HEADER + ROW + "1.7e308,0,0,0,0\n").encode(),
        "field_over_128KiB": (HEADER + ROW + "1," + "0" * (200 * 1024) + "1,0,0,0\n").encode(),
        "utf16": text.encode("utf-16"),
        "utf32": text.encode("utf-32"),
        "latin1": (text + "# r\u00e9f\u00e9rence\n").encode("latin-1"),
        "gzip": gzip.compress(text.encode()),
        "png": b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(64),
        "elf": Path(sys.executable).resolve().read_bytes()[:4096],
        "header_only": HEADER.encode(),
        "empty": b"",
        "ragged": (HEADER + "0,0,0\n").encode(),
        "duty_nan": (HEADER + "0,nan,0,0,0\n1,0,0,0,0\n").encode(),
        "duty_2": (HEADER + "0,2,0,0,0\n1,0,0,0,0\n").encode(),
        "t_decreasing": (HEADER + "0,0,0,0,0\n1,0,0,0,0\n0.5,0,0,0,0\n").encode(),
        "t_negative": (HEADER + "-1,0,0,0,0\n1,0,0,0,0\n").encode(),
        "unterminated_quote": (HEADER + '0,"0,0,0,0\n').encode(),
    }


DUTY_FILES = _duty_files()


@pytest.mark.parametrize("name", sorted(DUTY_FILES))
def test_sim_refuses_hostile_duty_files(cli, tmp_path, name):
    """Every hostile --duty file of the issue: one error line, exit 2, no output file."""
    duty = tmp_path / "duty.csv"
    duty.write_bytes(DUTY_FILES[name])
    out = tmp_path / "out.csv"
    cli.call("epc-sim", sim.run, ["--model", "M1", "--duty", str(duty), "--out", str(out)], allowed=(2,))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["duty.csv"]


@pytest.mark.parametrize("flags, needle", [
    (["--t-end", "inf"], "--t-end=inf"),
    (["--t-end", "1e9"], "--t-end=1000000000.0"),
    (["--t-end", "-1"], "--t-end=-1.0"),
    (["--t-end", "nan"], "--t-end=nan"),
    (["--dt-out", "1e-12"], "--dt-out=1e-12"),
    (["--dt-out", "5e-324"], "--dt-out=5e-324"),
    (["--dt-out", "inf"], "--dt-out=inf"),
    (["--dt-out", "0"], "--dt-out=0.0"),
    (["--t-end", "3600", "--dt-out", "1e-3"], "more than 1000001"),
    (["--model", "M0", "--set", "p_amb=1e-300"], "p_amb"),
    (["--set", "p_sup=1e30"], "p_sup=1e+30"),
    (["--set", "p_sup=1"], "p_sup"),
    (["--set", "p_amb=2e6"], "p_amb"),
    (["--set", "kappa=1"], "kappa"),
    (["--set", "p_sup"], "NAME=VALUE"),
    (["--set", "p_sup=abc"], "expected a number"),
    (["--out", "/nonexistent-dir/out.csv"], "no such directory"),
    (["--out", "/"], "is a directory"),
    (["--duty", "/dev/zero"], "binary data"),
    (["--duty", "/nonexistent.csv"], "No such file"),
    (["--duty", "/"], "Is a directory"),
])
def test_sim_refuses_hostile_flags(cli, flags, needle):
    """Every hostile flag of the issue: one error line naming it, exit 2."""
    argv = ["--model", "M1", "--duty", str(DUTY), *flags]
    res = cli.call("epc-sim", sim.run, argv, allowed=(2,))
    assert needle in res.err


def test_sim_dt_out_above_t_end_is_refused_not_nan(cli):
    """--dt-out inf used to exit 0 with t=nan: now refused, naming both limits."""
    res = cli.call("epc-sim", sim.run, ["--model", "M2", "--duty", str(DUTY), "--t-end", "0.1",
                                        "--dt-out", "0.2"], allowed=(2,))
    assert "--dt-out=0.2" in res.err and "--t-end=0.1" in res.err


# --- traces and bags ---------------------------------------------------------------------


@pytest.fixture(scope="module")
def traces(tmp_path_factory, small_trace):
    """A 0.3 s M2 reference (CSV and bag) and a bag whose p_ch holds a NaN."""
    root = tmp_path_factory.mktemp("hostile")
    ref_csv, bag, tr = small_trace
    p_ch = tr.p_ch.copy()
    p_ch[7] = np.nan
    nan_bag = write_trace_bag(root / "nan_bag", dataclasses.replace(tr, p_ch=p_ch))
    return ref_csv, bag, nan_bag


def _with_custom_data(bag: Path, dest: Path, custom: object) -> Path:
    shutil.copytree(bag, dest)
    doc = yaml.safe_load((bag / "metadata.yaml").read_text())
    doc["rosbag2_bagfile_information"]["custom_data"] = custom
    (dest / "metadata.yaml").write_text(yaml.safe_dump(doc))
    return dest


@pytest.mark.parametrize("custom", [["p_sup", 7e5], "p_sup=7e5", 42, {"p_sup": "lots"}, {"p_sup": [1, 2]},
                                    {"p_sup": {"a": 1}}])
def test_eval_and_calibrate_refuse_custom_data_of_the_wrong_shape(cli, tmp_path, traces, custom):
    """custom_data that is a list, a string, a number, or holds a condition that is not a
    number (a word, a list, a mapping): one error line, exit 2, from epc-eval and
    epc-calibrate alike."""
    ref_csv, bag, _ = traces
    bad = _with_custom_data(bag, tmp_path / "bad", custom)
    if not isinstance(custom, dict) or not isinstance(custom["p_sup"], str):
        res = cli.call("epc-eval", eval_cli.run, ["--reference", str(ref_csv), "--candidate", str(bad)], allowed=(2,))
        assert "custom_data" in res.err
    res = cli.call("epc-calibrate", calibrate.run, ["--train", str(bad), "--out-dir", str(tmp_path / "cal")],
                   allowed=(2,))
    assert not (tmp_path / "cal").exists()


@pytest.mark.parametrize("text, needle", [
    ("t,p_ch,x_pst\n", "0 data row(s)"),
    ("t,p_ch,x_pst\n0,1e5,0\n", "at least two"),
    ("t,p_ch,x_pst\n0,1e5,0\n0.1,nan,0\n0.2,1e5,0\n", "nan is not a finite number"),
    ("t,p_ch,x_pst\n0,1e5,0\n0.1,2e5,inf\n0.2,1e5,0\n", "inf is not a finite number"),
    ("t,p_ch,x_pst\n0,1e5,0\n0,2e5,0\n", "increase strictly"),
    ("t,p_ch\n0,1e5\n1,1e5\n", "missing column(s) x_pst"),
])
@pytest.mark.parametrize("side", ["--candidate", "--reference"])
def test_eval_refuses_bad_trace_csv(cli, tmp_path, traces, text, needle, side):
    """A header-only, one-sample, NaN, inf or unordered trace CSV on either side: exit 2."""
    ref_csv, _, _ = traces
    path = tmp_path / "trace.csv"
    path.write_text(text)
    other = "--reference" if side == "--candidate" else "--candidate"
    res = cli.call("epc-eval", eval_cli.run, [side, str(path), other, str(ref_csv)], allowed=(2,))
    assert needle in res.err


def test_eval_refuses_nan_in_a_bag(cli, traces):
    """A NaN recorded in a bag's /epc/p_ch: exit 2 naming the signal and the sample."""
    ref_csv, _, nan_bag = traces
    res = cli.call("epc-eval", eval_cli.run, ["--reference", str(ref_csv), "--candidate", str(nan_bag)], allowed=(2,))
    assert "p_ch is nan at sample 8" in res.err


@pytest.mark.parametrize("seed", range(8))
def test_eval_bit_flipped_bag_no_traceback(cli, tmp_path, traces, seed):
    """Eight bags with one bit flipped in their MCAP file: exit 0 or one error line."""
    ref_csv, bag, _ = traces
    work = tmp_path / "bag"
    shutil.copytree(bag, work)
    mcap = next(work.glob("*.mcap"))
    data = bytearray(mcap.read_bytes())
    rng = np.random.default_rng(seed)
    k = int(rng.integers(len(data)))
    data[k] ^= 1 << int(rng.integers(8))
    mcap.write_bytes(bytes(data))
    cli.call("epc-eval", eval_cli.run, ["--reference", str(ref_csv), "--candidate", str(work)])


@pytest.mark.parametrize("where", ["declarations", "chunk", "summary"])
def test_eval_refuses_a_bit_flipped_reference_bag(cli, tmp_path, bags_dir, where):
    """A committed reference bag with one bit flipped in its schema records, in a chunk or in
    its summary: epc-eval refuses it, exit 2, one line naming the CRC that failed."""
    src = bags_dir / "steps_big"
    work = shutil.copytree(src, tmp_path / src.name)
    mcap = work / f"{src.name}.mcap"
    data = bytearray(mcap.read_bytes())
    data[{"declarations": 40, "chunk": len(data) // 2, "summary": len(data) - 500}[where]] ^= 0x10
    mcap.write_bytes(bytes(data))
    res = cli.call("epc-eval", eval_cli.run, ["--reference", str(work), "--candidate", str(src)], allowed=(2,))
    assert str(mcap) in res.err and "CRC mismatch" in res.err


def _alias_bomb() -> str:
    """A YAML mapping ``defs:`` whose alias ``*h`` stands for 9^8 (43 million) leaves."""
    lines = ["a: &a [x, x, x, x, x, x, x, x, x]"]
    lines += [f"{n}: &{n} [{', '.join([f'*{p}'] * 9)}]" for p, n in zip("abcdefg", "bcdefgh")]
    return "defs:\n" + "".join(f"  {line}\n" for line in lines)


def test_yaml_alias_bombs_end_in_one_short_line(cli, tmp_path, traces):
    """A billion-laughs YAML as a calibrated parameter file (epc-report) or as a bag's
    custom_data (epc-eval): one error line of at most 1000 characters, not a 200 MB one."""
    _, bag, _ = traces
    bags, cal, docs = tmp_path / "bags", tmp_path / "cal", tmp_path / "docs"
    shutil.copytree(bag, bags / "bag")
    cal.mkdir()
    docs.mkdir()
    (cal / "M1_calibrated.yaml").write_text(_alias_bomb() + "parameters:\n  A_eff_sl: *h\n")
    res = cli.call("epc-report", report.run, ["--bags", str(bags), "--calibration", str(cal), "--docs", str(docs)],
                   allowed=(2,))
    assert "A_eff_sl: expected a number" in res.err and len(res.err) <= 1000 + len("epc-report: error: \n")
    doc = yaml.safe_load((bag / "metadata.yaml").read_text())
    doc["rosbag2_bagfile_information"]["custom_data"] = {"p_sup": "BOMB"}
    text = yaml.safe_dump(doc, sort_keys=False).replace("BOMB", "*h")
    (bags / "bag" / "metadata.yaml").write_text(_alias_bomb() + text)
    res = cli.call("epc-eval", eval_cli.run, ["--reference", str(bags / "bag"), "--candidate", str(bag)], allowed=(2,))
    assert "custom_data 'p_sup'" in res.err and len(res.err) < 1100


def test_eval_refuses_a_directory_that_is_not_a_bag(cli, tmp_path, traces):
    """A directory without metadata.yaml: exit 2, named."""
    ref_csv, _, _ = traces
    res = cli.call("epc-eval", eval_cli.run, ["--reference", str(ref_csv), "--candidate", str(tmp_path)], allowed=(2,))
    assert "not a rosbag2 bag" in res.err


# --- the other tools -------------------------------------------------------------------


def test_report_refuses_bad_directories_and_a_bad_bag(cli, tmp_path, traces):
    """epc-report: missing --bags/--docs, no bags, a NaN bag: exit 2 before any simulation."""
    _, _, nan_bag = traces
    docs = tmp_path / "docs"
    docs.mkdir()
    cli.call("epc-report", report.run, ["--bags", str(tmp_path / "none"), "--docs", str(docs)], allowed=(2,))
    cli.call("epc-report", report.run, ["--bags", str(docs), "--docs", str(docs)], allowed=(2,))
    bags = tmp_path / "bags"
    shutil.copytree(nan_bag, bags / "nan_bag")
    res = cli.call("epc-report", report.run, ["--bags", str(bags), "--docs", str(tmp_path / "nodocs")],
                   allowed=(2,))
    assert "--docs" in res.err
    res = cli.call("epc-report", report.run, ["--bags", str(bags), "--docs", str(docs)], allowed=(2,))
    assert "p_ch is nan" in res.err and list(docs.iterdir()) == []


def test_make_bags_refuses_unknown_case_and_bad_out(cli, tmp_path):
    """epc-make-bags: an unknown --only case, --out a file, --check without bags: exit 2."""
    res = cli.call("epc-make-bags", make_bags.run, ["--only", "nope", "--out", str(tmp_path)], allowed=(2,))
    assert "unknown reference case 'nope'" in res.err
    afile = tmp_path / "file"
    afile.write_text("x")
    cli.call("epc-make-bags", make_bags.run, ["--only", "steps_small", "--out", str(afile)], allowed=(2,))
    cli.call("epc-make-bags", make_bags.run, ["--check", "--out", str(tmp_path / "none")], allowed=(2,))


@pytest.mark.parametrize("flags, needle", [
    (["--profile", "/dev/zero"], "binary data"),
    (["--profile", "nope"], "neither a named profile"),
    (["--dt", "0"], "--dt"),
    (["--dt", "nan"], "--dt"),
    (["--t-end", "inf"], "--t-end"),
    (["--t-end", "1e9"], "--t-end"),
    (["--jitter", "0.01"], "--jitter"),
    (["--delay", "-1e-3"], "--delay"),
    (["--noise-p", "nan"], "--noise-p"),
    (["--noise-x", "-1"], "--noise-x"),
    (["--ctl", "lambda_c=-1"], "lambda_c"),
    (["--ctl", "lambda_c"], "NAME=VALUE"),
    (["--ctl", "pole_shape=square"], "pole_shape"),
    (["--ctl", "nope=1"], "nope"),
    (["--set", "p_sup=1e30"], "p_sup"),
    (["--out", "/nonexistent-dir/x.csv"], "no such directory"),
    (["--plot", "/"], "is a directory"),
])
def test_closed_loop_refuses_hostile_flags(cli, flags, needle):
    """epc-closed-loop: each bad flag or profile is one error line naming it, exit 2."""
    res = cli.call("epc-closed-loop", closed_loop.run, ["--no-step", "--t-end", "0.05", *flags], allowed=(2,))
    assert needle in res.err
