"""Fuzz suite over the offline tools' inputs: CSV bytes, flags, ``--set``/``--ctl`` values,
schedules, trace files and bag metadata. Whatever the input, a tool ends with exit 0 and
output made of finite numbers, or one ``PROG: error: ...`` line and exit 2: never a
traceback, never an internal error, never NaN printed as a result.

The corpus is derandomized (the same 60 examples per test on every run: 12 tests, 11 s of
CPU, 70 s wall on this shared 2-core machine at a load average of 9);
``EPC_ROS_FUZZ_EXAMPLES=N`` draws N fresh random examples per test instead.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from epc_ros.cli import closed_loop, sim
from epc_ros.cli import eval as eval_cli
from epc_ros.control import ControllerParams
from epc_ros.models.parameters import Disturbances, Parameters, symbols
from epc_ros.schema import SIGNS, bounds, field_of
from epc_ros.simulation import DutySchedule

ROOT = Path(__file__).resolve().parents[2]
DUTY = ROOT / "launch_scripts/manoeuvres/reference_clutch_cycle.csv"
ACTIVE_DUTY = b"t,sl,bl,se,be\n0,1,1,0,0\n0.01,0.5,0,0,0\n0.015,0,0,1,1\n0.025,0,0,0.5,0\n"
"""A schedule that moves every valve within the fuzz tests' short horizons (<= 30 ms)."""

_N = os.environ.get("EPC_ROS_FUZZ_EXAMPLES")
FUZZ = settings(
    max_examples=int(_N) if _N else 60,
    derandomize=not _N,
    database=None,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow,
                           HealthCheck.data_too_large],
)


@contextmanager
def scratch(*, cwd: bool = False) -> Iterator[Path]:
    """A fresh empty directory for one example (pytest's tmp_path is shared by all examples
    of a test); ``cwd``: also the working directory meanwhile (command-line fuzzing, where a
    token may become an output path)."""
    with tempfile.TemporaryDirectory(prefix="epc-fuzz-") as d:
        old = os.getcwd()
        if cwd:
            os.chdir(d)
        try:
            yield Path(d)
        finally:
            os.chdir(old)


# --- building blocks ------------------------------------------------------------------

SPECIAL_NUMBERS = ("nan", "NaN", "-nan", "inf", "-inf", "Infinity", "1e309", "-1e309", "1.7e308",
                   "5e-324", "-0", "0", "1e-300", "1e-12", "1e6", "1e9", "0x10", "1_0", "0,5",
                   "--1", "1e", ".", "", " ", "+1", "\u0663", "1\u00a0", "\"1\"", "1e5e5")
NUMBER_TEXT = st.one_of(
    st.sampled_from(SPECIAL_NUMBERS),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(0.0, 1.0).map(repr),
    st.integers(-10**6, 10**6).map(str),
    st.text(max_size=6),
)
"""A CSV field or flag value: numbers in every spelling Python may or may not accept."""

FLOAT_FLAG = st.one_of(st.sampled_from(SPECIAL_NUMBERS), st.floats().map(repr))

SMALL_T_END = st.floats(1e-3, 0.03)
"""Horizons short enough to simulate in milliseconds [s]."""

T_END = st.one_of(
    SMALL_T_END.map(repr),
    st.floats(3600.0, 1.8e308, exclude_min=True).map(repr),
    st.floats(max_value=0.0).map(repr),
    st.sampled_from(["nan", "inf", "-inf", "0", "-0", "5e-324", "1e9", "1e6", "3600.0000001"]),
)
"""--t-end: short valid ones and every kind of invalid one (nothing runs for long)."""

DT_OUT = st.one_of(
    st.floats(1e-4, 0.02).map(repr),
    st.sampled_from(["1e-6", "9.99e-7", "1e-12", "5e-324", "0", "-1e-3", "nan", "inf", "-inf", "1e300"]),
)


def csv_text(header: list[str], rows: list[list[str]], newline: str) -> str:
    return newline.join([",".join(header)] + [",".join(r) for r in rows]) + newline


HEADER = st.one_of(
    st.just(["t", "sl", "bl", "se", "be"]),
    st.permutations(["t", "sl", "bl", "se", "be"]),
    st.lists(st.sampled_from(["t", "sl", "bl", "se", "be", "x", "", " t", "T"]), max_size=7),
    st.lists(st.text(max_size=5), max_size=6),
)
ROWS = st.lists(st.lists(NUMBER_TEXT, min_size=0, max_size=7), max_size=8)
NEWLINE = st.sampled_from(["\n", "\r\n", "\r", "\n\n"])
ENCODING = st.sampled_from(["utf-8", "utf-8-sig", "utf-16", "utf-32", "latin-1"])


@st.composite
def structured_csv(draw, header=HEADER, rows=ROWS) -> bytes:
    """A CSV that may be right or wrong in any of its parts, in some encoding."""
    text = csv_text(draw(header), draw(rows), draw(NEWLINE))
    if draw(st.booleans()):
        text = draw(st.sampled_from(["\ufeff", "#", "\u00e9", "\"", ",", ""])) + text
    return text.encode(draw(ENCODING), errors="replace")


@st.composite
def mutated(draw, data: bytes) -> bytes:
    """``data`` with a few bytes flipped, dropped or inserted, or cut short."""
    buf = bytearray(data)
    for _ in range(draw(st.integers(1, 4))):
        k = draw(st.integers(0, len(buf) - 1))
        op = draw(st.sampled_from(["flip", "drop", "insert", "cut"]))
        if op == "flip":
            buf[k] ^= 1 << draw(st.integers(0, 7))
        elif op == "drop":
            del buf[k]
        elif op == "insert":
            buf[k:k] = draw(st.binary(min_size=1, max_size=4))
        else:
            del buf[k:]
        if not buf:
            break
    return bytes(buf)


def duty_bytes() -> st.SearchStrategy[bytes]:
    """Duty-schedule files: structured CSVs, mutations of the reference cycle, raw bytes."""
    return st.one_of(structured_csv(), mutated(ACTIVE_DUTY), mutated(DUTY.read_bytes()), st.binary(max_size=400))


def finite_csv_output(text: str) -> np.ndarray:
    """The numbers of a CSV on stdout, asserted to be all finite."""
    lines = text.splitlines()
    assert lines and lines[0].startswith("t,"), text[:200]
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    assert data.size and np.all(np.isfinite(data)), "non-finite numbers in the output"
    return data


def finite_figures(text: str) -> list[float]:
    """The numbers printed by a tool, asserted finite (``nan``/``inf`` are refused)."""
    assert not re.search(r"\b(nan|inf)\b", text, re.IGNORECASE), text
    return [float(v) for v in re.findall(r"-?\d+\.\d+", text)]


# --- epc-sim --------------------------------------------------------------------------


@FUZZ
@given(data=duty_bytes())
def test_sim_duty_file_bytes(cli, data):
    """Any bytes as --duty: exit 0 with finite CSV output, or one error line and exit 2."""
    with scratch() as tmp_path:
        duty = tmp_path / "duty.csv"
        duty.write_bytes(data)
        res = cli.call("epc-sim", sim.run, ["--model", "M1", "--duty", str(duty), "--t-end", "0.02"])
        if res.status == 0:
            assert finite_csv_output(res.out)[-1, 0] == pytest.approx(0.02)


TIME = st.one_of(
    st.floats(0.0, 0.03),
    st.floats(3600.0, 1.8e308, exclude_min=True),
    st.floats(max_value=-0.0),
    st.sampled_from([0.0, 5e-324, 1e-12, 1e6, 1e9, math.nan, math.inf, -math.inf]),
)
"""Schedule times: short valid horizons and every kind of impossible one."""


@st.composite
def schedule_csv(draw) -> str:
    """``t,sl,bl,se,be`` with valid duty cycles and times drawn from TIME."""
    ts = draw(st.lists(TIME, min_size=1, max_size=5))
    if draw(st.booleans()):
        ts = sorted(t for t in ts if not math.isnan(t)) or [0.0]
    rows = [[repr(t)] + [repr(draw(st.floats(0.0, 1.0))) for _ in range(4)] for t in ts]
    return csv_text(["t", "sl", "bl", "se", "be"], rows, "\n")


@FUZZ
@given(text=schedule_csv(), dt_out=DT_OUT, model=st.sampled_from(["M0", "M1", "M2"]))
def test_sim_schedule_times_and_dt_out(cli, text, dt_out, model):
    """The default horizon (the schedule's last t) and --dt-out at and beyond their limits:
    a finite output on the grid, or one error line; an error leaves no --out file."""
    with scratch() as tmp_path:
        duty = tmp_path / "duty.csv"
        duty.write_text(text)
        out = tmp_path / "out.csv"
        res = cli.call("epc-sim", sim.run, ["--model", model, "--duty", str(duty), "--dt-out", dt_out,
                                            "--out", str(out)])
        if res.status == 0:
            data = finite_csv_output(out.read_text())
            t_end = DutySchedule.from_csv(duty).t_end
            assert data[-1, 0] <= t_end * (1 + 1e-9) and data[-1, 0] > t_end - float(dt_out) * (1 + 1e-6)
        else:
            assert sorted(p.name for p in tmp_path.iterdir()) == ["duty.csv"]


def in_range(cls: type, name: str) -> st.SearchStrategy[str]:
    """``name=value`` with a value inside the symbol's physical range."""
    lo, hi = bounds(field_of(cls, name))
    return st.floats(lo, hi).map(lambda v: f"{name}={v!r}")


SET_ITEM = st.one_of(
    st.one_of(*[in_range(cls, n) for cls in (Parameters, Disturbances) for n in symbols(cls)]),
    st.builds(lambda n, v: f"{n}={v}", st.sampled_from(symbols(Parameters) + symbols(Disturbances)), NUMBER_TEXT),
    st.sampled_from(["=", "p_sup", "p_sup==1", " p_sup = 7e5 ", "=1", "p_sup=", "P_SUP=7e5", "p_sup=7e5=1"]),
    st.text(max_size=12),
)
"""--set items: in-range values of every symbol, hostile values, malformed items."""


@pytest.fixture(scope="module")
def active_duty(tmp_path_factory) -> Path:
    """ACTIVE_DUTY as a file."""
    path = tmp_path_factory.mktemp("duty") / "active.csv"
    path.write_bytes(ACTIVE_DUTY)
    return path


@FUZZ
@given(items=st.lists(SET_ITEM, max_size=3), model=st.sampled_from(["M0", "M1", "M2"]),
       t_end=T_END)
def test_sim_set_values_and_t_end(cli, active_duty, items, model, t_end):
    """--set NAME=VALUE and --t-end of any kind: finite output or one error line."""
    argv = ["--model", model, "--duty", str(active_duty), "--t-end", t_end, "--dt-out", "1e-3"]
    for item in items:
        argv += ["--set", item]
    res = cli.call("epc-sim", sim.run, argv)
    if res.status == 0:
        finite_csv_output(res.out)


SIM_TOKENS = st.lists(st.one_of(
    st.sampled_from(["--model", "--duty", "--t-end", "--dt-out", "--set", "--help", "-h",
                     "M0", "M1", "M3", "--", "-", "--model=M2", "--t-end=", "--duty=" + str(DUTY),
                     str(DUTY), "/dev/null", "/", "/nonexistent/x.csv"]),
    NUMBER_TEXT,
), max_size=8)


@FUZZ
@given(tokens=SIM_TOKENS)
def test_sim_argv_tokens(cli, tokens):
    """Any command line (ending in a short horizon): exit 0 or one error line, exit 2."""
    with scratch(cwd=True):
        cli.call("epc-sim", sim.run, [*tokens, "--t-end", "0.01"], allowed=(0, 2) if tokens else (2,))


# --- epc-eval -------------------------------------------------------------------------


TRACE_HEADER = st.one_of(
    st.just(["t", "p_ch", "x_pst"]),
    st.just(["t", "p_ch", "x_pst", "v_pst", "m_d_sl"]),
    st.permutations(["t", "p_ch", "x_pst", "v_pst"]),
    st.lists(st.sampled_from(["t", "p_ch", "x_pst", "m_d_sl", "", "x"]), max_size=5),
)
TRACE_VALUE = {"t": None, "p_ch": st.floats(1e5, 1e6), "x_pst": st.floats(0.0, 0.03)}


@st.composite
def trace_csv(draw) -> bytes:
    """A trace CSV over the reference's span with plausible values, often one of them
    replaced by a hostile field (NaN, inf, text...); sometimes too short or cut."""
    header = draw(TRACE_HEADER)
    n = draw(st.one_of(st.integers(2, 12), st.sampled_from([0, 1])))
    t = np.linspace(0.0, 0.3 if draw(st.booleans()) else draw(st.floats(0.0, 0.3)), n)
    rows = [[repr(float(t[k])) if name == "t" else repr(draw(TRACE_VALUE.get(name, st.floats(-1.0, 1.0))))
             for name in header] for k in range(n)]
    if rows and header and draw(st.booleans()):
        rows[draw(st.integers(0, n - 1))][draw(st.integers(0, len(header) - 1))] = draw(NUMBER_TEXT)
    return csv_text(header, rows, draw(NEWLINE)).encode()


NON_FINITE = st.sampled_from(["nan", "NaN", "-nan", "inf", "-inf", "Infinity", "-Infinity", "1e309",
                              "-1e400", " nan ", "+inf"])


@FUZZ
@given(column=st.sampled_from(["t", "p_ch", "x_pst"]), row=st.integers(0, 9), value=NON_FINITE,
       side=st.sampled_from(["--reference", "--candidate"]))
def test_eval_refuses_non_finite_signal(cli, small_trace, column, row, value, side):
    """NaN or inf anywhere in t, p_ch or x_pst of either trace: exit 2 naming the file,
    the line and the column, never a chi."""
    ref_csv, _, _ = small_trace
    t = np.linspace(0.0, 0.3, 10)
    fields = {"t": [repr(float(v)) for v in t], "p_ch": ["2e5"] * 10, "x_pst": ["0.01"] * 10}
    fields[column][row] = value
    with scratch() as tmp_path:
        path = tmp_path / "trace.csv"
        path.write_text(csv_text(["t", "p_ch", "x_pst"], [list(r) for r in zip(*fields.values())], "\n"))
        other = "--candidate" if side == "--reference" else "--reference"
        res = cli.call("epc-eval", eval_cli.run, [side, str(path), other, str(ref_csv)], allowed=(2,))
    assert f"line {row + 2}, column {column}" in res.err and "not a finite number" in res.err


def has_non_finite(data: bytes) -> bool:
    return bool(re.search(rb"(?i)\b(nan|inf|infinity)\b|1e309", data))


@FUZZ
@given(data=st.one_of(trace_csv(), st.binary(max_size=200)), side=st.sampled_from(["--reference", "--candidate"]))
def test_eval_trace_csv(cli, small_trace, data, side):
    """A hostile trace CSV on either side: finite chi values or one error line; NaN or inf
    in either signal is refused, never printed as chi."""
    with scratch() as tmp_path:
        ref_csv, _, _ = small_trace
        path = tmp_path / "trace.csv"
        path.write_bytes(data)
        other = "--candidate" if side == "--reference" else "--reference"
        res = cli.call("epc-eval", eval_cli.run, [side, str(path), other, str(ref_csv), "--json"])
        if res.status == 0:
            assert not has_non_finite(data)
            assert all(math.isfinite(v) for v in finite_figures(res.out))


YAML_VALUE = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(), st.floats(), st.text(max_size=8)),
    lambda inner: st.one_of(st.lists(inner, max_size=3), st.dictionaries(st.text(max_size=6), inner, max_size=3)),
    max_leaves=6,
)
METADATA = st.one_of(
    st.tuples(st.sampled_from(["custom_data", "rosbag2_bagfile_information"]), YAML_VALUE),
    st.tuples(st.just("raw"), st.one_of(st.binary(max_size=200), st.text(max_size=200).map(str.encode))),
)
"""A replacement for a bag's custom_data, for its whole information block, or raw bytes."""


@FUZZ
@given(meta=METADATA)
def test_eval_bag_metadata(cli, small_trace, meta):
    """A bag whose metadata.yaml or custom_data has any shape: exit 0 or one error line."""
    with scratch() as tmp_path:
        ref_csv, bag, _ = small_trace
        work = tmp_path / "bag"
        shutil.copytree(bag, work)
        kind, value = meta
        if kind == "raw":
            (work / "metadata.yaml").write_bytes(value)
        else:
            doc = yaml.safe_load((bag / "metadata.yaml").read_text())
            if kind == "custom_data":
                doc["rosbag2_bagfile_information"]["custom_data"] = value
            else:
                doc[kind] = value
            (work / "metadata.yaml").write_text(yaml.safe_dump(doc))
        cli.call("epc-eval", eval_cli.run, ["--reference", str(ref_csv), "--candidate", str(work)])


@FUZZ
@given(data=st.data())
def test_eval_damaged_bag(cli, small_trace, data):
    """A bag whose MCAP file has flipped, dropped or inserted bytes: exit 0 or one error line."""
    with scratch() as tmp_path:
        ref_csv, bag, _ = small_trace
        work = tmp_path / "bag"
        shutil.copytree(bag, work)
        mcap = next(work.glob("*.mcap"))
        mcap.write_bytes(data.draw(mutated(mcap.read_bytes())))
        cli.call("epc-eval", eval_cli.run, ["--reference", str(ref_csv), "--candidate", str(work)])


# --- epc-closed-loop ------------------------------------------------------------------

_SCALED = [f for f in dataclasses.fields(ControllerParams) if bounds(f) in (SIGNS["pos"], SIGNS["nonneg"])]
CTL_ITEM = st.one_of(
    st.builds(lambda f, k: f"{f.name}={f.default * k!r}", st.sampled_from(_SCALED), st.floats(0.1, 10.0)),
    st.builds(lambda f, v: f"{f.name}={v!r}", st.sampled_from(_SCALED), st.floats(0.0, 1e-3)),
    st.sampled_from(["force_order=0", "force_order=1", "pole_shape=butterworth", "force_order=3"]),
    st.builds(lambda n, v: f"{n}={v}", st.sampled_from([f.name for f in dataclasses.fields(ControllerParams)]),
              st.one_of(NUMBER_TEXT, st.sampled_from(["true", "false", "triple", "butterworth", "1.5", "2.0"]))),
    st.sampled_from(["=", "lambda_c", "lambda_c==1", "pole_shape=", "=1"]),
    st.text(max_size=10),
)
"""--ctl items: scaled defaults, small values, hostile values, malformed items."""

LOOP_FLAGS = {"--dt": "1e-3", "--delay": "0", "--jitter": "0", "--noise-p": "0", "--noise-x": "0"}
LOOP_VALUE = st.one_of(st.sampled_from(["0", "1e-4", "5e-4", "1e-3", "2e-3", "0.004", "1e3", "1e-5"]), FLOAT_FLAG)


@pytest.fixture(scope="module")
def ramp_profile(tmp_path_factory) -> Path:
    """A t,x_ref profile that moves from t = 0 (a 5 mm ramp over 20 ms)."""
    path = tmp_path_factory.mktemp("profile") / "ramp.csv"
    path.write_text("t,x_ref\n0,0\n0.02,0.005\n")
    return path


def _dt_too_small(text: str) -> bool:
    try:
        return 0.0 < float(text) < 2e-4
    except ValueError:
        return False


@FUZZ
@given(items=st.lists(CTL_ITEM, max_size=2),
       flags=st.dictionaries(st.sampled_from(sorted(LOOP_FLAGS)), LOOP_VALUE, max_size=2),
       model=st.sampled_from(["M0", "M1", "M2"]))
def test_closed_loop_flags(cli, ramp_profile, items, flags, model):
    """--ctl values, and --dt, --delay, --jitter, noise of any kind: finite figures or one
    error line."""
    values = {**LOOP_FLAGS, **flags}
    if _dt_too_small(values["--dt"]):
        values["--dt"] = "1e-3"  # a valid but tiny sample time is a long run, not a fuzz case
    argv = ["--model", model, "--profile", str(ramp_profile), "--t-end", "0.03", "--no-step"]
    for flag, value in values.items():
        argv.append(f"{flag}={value}")
    for item in items:
        argv += ["--ctl", item]
    res = cli.call("epc-closed-loop", closed_loop.run, argv)
    if res.status == 0:
        finite_figures(res.out)


@FUZZ
@given(data=st.one_of(structured_csv(header=st.one_of(st.just(["t", "x_ref"]), HEADER)),
                      st.binary(max_size=200)),
       t_end=st.one_of(SMALL_T_END.map(repr), st.sampled_from(["nan", "inf", "-1", "0", "1e9"])))
def test_closed_loop_profile_file(cli, data, t_end):
    """Any bytes as the t,x_ref --profile file: finite figures or one error line."""
    with scratch() as tmp_path:
        path = tmp_path / "profile.csv"
        path.write_bytes(data)
        res = cli.call("epc-closed-loop", closed_loop.run, ["--profile", str(path), "--t-end", t_end, "--no-step"])
        if res.status == 0:
            finite_figures(res.out)


EVAL_TOKENS = st.lists(st.one_of(
    st.sampled_from(["--reference", "--candidate", "--json", "--help", "--", "-", "--reference=", "/dev/null",
                     "/", "/nonexistent", str(DUTY), str(ROOT / "bags/steps_small"),
                     str(ROOT / "bags/steps_small/metadata.yaml"), str(ROOT / "bags/reference_clutch_cycle")]),
    st.text(max_size=8),
), max_size=6)


@FUZZ
@given(tokens=EVAL_TOKENS)
def test_eval_argv_tokens(cli, tokens):
    """Any epc-eval command line over real and bogus paths: exit 0 or one error line."""
    with scratch(cwd=True):
        res = cli.call("epc-eval", eval_cli.run, tokens)
    if res.status == 0 and "--help" not in tokens and "-h" not in tokens:
        assert all(math.isfinite(v) for v in finite_figures(res.out))


LOOP_TOKENS = st.lists(st.one_of(
    st.sampled_from(["--model", "--profile", "--t-end", "--dt", "--set", "--ctl", "--noise-p", "--noise-x",
                     "--delay", "--jitter", "--no-step", "--help", "M0", "M1", "M2", "M3",
                     "clutch_ramps", "step_5mm", "clutch_engagement", "/", "0", "1e-3", "2e-3",
                     "-1", "nan", "inf", "lambda_c=50", "p_sup=7e5", "=", "--"]),
    st.text(max_size=6),
), max_size=8)


@FUZZ
@given(tokens=LOOP_TOKENS)
def test_closed_loop_argv_tokens(cli, tokens):
    """Any epc-closed-loop command line (ending in a short run): exit 0 or one error line."""
    with scratch(cwd=True):
        res = cli.call("epc-closed-loop", closed_loop.run, [*tokens, "--t-end", "0.02", "--no-step"])
    if res.status == 0:
        finite_figures(res.out)
