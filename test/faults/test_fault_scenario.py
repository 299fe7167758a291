"""Scenario files: the schema, and every bad file ends in one line naming entry and field."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from epc_ros.faults import KINDS, FaultError, load_scenario, parse_scenario
from epc_ros.faults.kinds import SPAN
from epc_ros.faults.scenario import _UniqueKeyLoader

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "launch_scripts/faults").glob("*.yaml"))


def _entry(**over) -> dict:
    base = {"id": "f1", "kind": "area_factor", "target": "bl", "factor": 0.5, "trigger": {"at": 0.1}}
    base.update(over)
    return {k: v for k, v in base.items() if v is not None}


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_files_load_and_round_trip(path):
    """Every example under launch_scripts/faults/ loads, and as_dict() parses to the same scenario."""
    sc = load_scenario(path)
    assert sc.faults
    again = parse_scenario(sc.as_dict(), str(path))
    assert again.faults == sc.faults and again.sensors == sc.sensors and again.seed == sc.seed


def test_the_examples_cover_every_kind():
    """all_kinds.yaml holds one fault of each kind (the docs' example set)."""
    kinds = {f.kind for f in load_scenario(ROOT / "launch_scripts/faults/all_kinds.yaml").faults}
    assert kinds == set(KINDS)


def test_units_in_a_level_trigger():
    """'x_pst > 8 mm' is 0.008 m, 'p_ch >= 4.5 bar' 4.5e5 Pa; no unit means SI."""
    sc = parse_scenario({"faults": [
        _entry(id="a", trigger={"when": "x_pst > 8 mm"}),
        _entry(id="b", trigger={"when": "p_ch >= 4.5 bar"}),
        _entry(id="c", trigger={"when": "v_pst<-0.01"}),
    ]})
    t = [f.trigger for f in sc.faults]
    assert (t[0].signal, t[0].op, t[0].level) == ("x_pst", ">", pytest.approx(0.008))
    assert (t[1].op, t[1].level) == (">=", pytest.approx(4.5e5))
    assert (t[2].signal, t[2].op, t[2].level) == ("v_pst", "<", -0.01)


def test_yaml_1_2_exponents_are_numbers(tmp_path):
    """1.0e-7 and 7e5 are numbers (PyYAML alone reads 7.0e5 as text)."""
    f = tmp_path / "s.yaml"
    f.write_text("faults:\n  - {id: k, kind: leak, target: chamber, area: 1.0e-7, trigger: {at: 1e-1}}\n")
    (fault,) = load_scenario(f).faults
    assert fault.params == {"area": 1e-7} and fault.trigger.at == 0.1


BAD = {
    "unknown kind": ([_entry(kind="melt")], "faults[0] (id 'f1'): kind: unknown kind 'melt'"),
    "unknown target": ([_entry(target="xx")], "faults[0] (id 'f1'): target: 'xx' is no target of area_factor"),
    "target of another kind": ([_entry(target="p_ch")], "target: 'p_ch' is no target of area_factor"),
    "unknown field": ([_entry(colour="red")], "faults[0] (id 'f1'): unknown field 'colour' for kind area_factor"),
    "field of another kind": ([_entry(std=1.0)], "unknown field 'std' for kind area_factor"),
    "out of range": ([_entry(factor=1.5)], "faults[0] (id 'f1'): factor=1.5 [-] is outside [0, 1] -"),
    "not a number": ([_entry(factor="half")], "factor: expected a number [-], got 'half'"),
    "boolean": ([_entry(factor=True)], "factor: expected a number [-], got True"),
    "nan": ([_entry(factor=float("nan"))], "factor=nan [-] is outside [0, 1] -"),
    "missing parameter": ([_entry(factor=None)], "faults[0] (id 'f1'): factor: missing"),
    "duplicate id": ([_entry(), _entry(factor=0.2)], "faults[1] (id 'f1'): id: 'f1' is already the id of faults[0]"),
    "bad id": ([_entry(id="9 lives")], "faults[0]: id: expected a name"),
    "no id": ([_entry(id=None)], "faults[0]: id: expected a name"),
    "past trigger": ([_entry(trigger={"at": -0.5})], "faults[0] (id 'f1'): trigger.at=-0.5 s is in the past"),
    "no trigger": ([_entry(trigger=None)], "faults[0] (id 'f1'): trigger: missing"),
    "two triggers": ([_entry(trigger={"at": 1, "on": "command"})], "trigger: expected one of"),
    "unknown trigger": ([_entry(trigger={"after": 1})], "trigger: unknown trigger 'after'"),
    "bad command": ([_entry(trigger={"on": "radio"})], "trigger.on: expected 'command', got 'radio'"),
    "bad level": ([_entry(trigger={"when": "x_pst is big"})], "trigger.when: expected 'SIGNAL OP LEVEL [UNIT]'"),
    "unknown signal": ([_entry(trigger={"when": "T_ch > 300"})], "trigger.when: unknown signal 'T_ch'"),
    "wrong unit": ([_entry(trigger={"when": "x_pst > 8 bar"})], "trigger.when: unit 'bar' does not fit x_pst"),
    "zero duration": ([_entry(duration=0)], "duration=0 [s] is outside (0, 3600] s"),
    "negative seed": ([_entry(seed=-1)], "seed: expected an integer"),
    "float seed": ([_entry(seed=1.5)], "seed: expected an integer"),
    "zero resolution": ([{"id": "q", "kind": "quantisation", "target": "x_pst", "resolution": 0.0,
                          "trigger": {"at": 0}}], "resolution=0.0 [m] is outside (0, 0.1] m"),
    "signal span": ([{"id": "b", "kind": "bias", "target": "x_pst", "bias": 0.5,
                      "trigger": {"at": 0}}], "bias=0.5 [m] is outside [-0.1, 0.1] m"),
    "slow without delay": ([{"id": "s", "kind": "slow_armature", "target": "se", "trigger": {"at": 0}}],
                           "extra_on, extra_off: at least one must be > 0 s"),
    "entry not a mapping": (["stuck"], "faults[0]: expected a mapping"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_entries_name_the_entry_and_the_field(case):
    """Each bad entry: FaultError, one line, naming the file, the entry and the field."""
    entries, expected = BAD[case]
    with pytest.raises(FaultError) as info:
        parse_scenario({"faults": entries}, "F.yaml")
    message = str(info.value)
    assert message.startswith("F.yaml: ") and "\n" not in message
    assert expected in message


@pytest.mark.parametrize("doc,expected", [
    ([1, 2], "F.yaml: expected a mapping with faults:"),
    ({"fault": []}, "F.yaml: unknown top-level field 'fault'"),
    ({"faults": {"a": 1}}, "F.yaml: faults: expected a list"),
    ({"seed": "x"}, "F.yaml: seed: expected an integer"),
    ({"sensors": {"T_ch": {}}}, "F.yaml: sensors: unknown signal 'T_ch'"),
    ({"sensors": {"x_pst": {"noise": -1.0}}}, "F.yaml: sensors.x_pst: noise=-1.0 [m] is outside [0, 0.1] m"),
    ({"sensors": {"p_ch": {"gain": 2}}}, "F.yaml: sensors.p_ch: expected a mapping with resolution and/or noise"),
])
def test_bad_top_level(doc, expected):
    """The top level and the sensors section are checked the same way."""
    with pytest.raises(FaultError, match="^" + expected.replace("(", r"\(").replace("[", r"\[")):
        parse_scenario(doc, "F.yaml")


@pytest.mark.parametrize("text,expected", [
    ("faults: [\n", "not YAML"),
    ("faults:\n  - {id: a, id: b}\n", "key 'id' given twice"),
    ("\x00\x01", "binary data"),
])
def test_unreadable_files(tmp_path, text, expected):
    """Broken YAML, a key given twice, binary data: one line naming the file."""
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(FaultError) as info:
        load_scenario(f)
    assert str(info.value).startswith(str(f)) and expected in str(info.value) and "\n" not in str(info.value)


def test_missing_file():
    """A file that is not there: one line naming it."""
    with pytest.raises(FaultError, match="nope.yaml"):
        load_scenario("nope.yaml")


def test_an_empty_file_is_an_empty_scenario(tmp_path):
    """An empty file: no faults, ideal sensors."""
    f = tmp_path / "empty.yaml"
    f.write_text("")
    sc = load_scenario(f)
    assert sc.faults == () and sc.sensor("x_pst").ideal


def test_run_time_checks():
    """At run time: a time trigger before the plant's time is in the past; an unknown id is refused."""
    sc = parse_scenario({"faults": [_entry(trigger={"at": 0.5})]}, "F.yaml")
    sc.check_not_past(0.5)
    with pytest.raises(FaultError, match=r"F.yaml: faults\[0\] \(id 'f1'\): trigger.at=0.5 s is in the past"):
        sc.check_not_past(0.6)
    with pytest.raises(FaultError, match="unknown fault id 'f2' \\(known: f1\\)"):
        sc.fault("f2")


def _yaml_blocks(path: Path) -> list[str]:
    text = path.read_text()
    return [b.split("```", 1)[0] for b in text.split("```yaml\n")[1:]]


def test_the_docs_examples_parse_and_cover_every_kind():
    """docs/faults.md: its YAML blocks are valid scenarios, the examples hold every kind, and
    the kinds table names each kind with its parameters, each with its unit, range (``span``:
    the signal's; none: +- the span) and default."""
    doc = ROOT / "docs/faults.md"
    blocks = [parse_scenario(yaml.load(b, Loader=_UniqueKeyLoader), "docs") for b in _yaml_blocks(doc)]
    assert {f.kind for sc in blocks for f in sc.faults} == set(KINDS)
    table = doc.read_text()
    for kind in KINDS.values():
        (row,) = [line for line in table.splitlines()
                  if line.startswith(f"| `{kind.name}` | {' '.join(kind.targets)} |")]
        assert all(f"`{name}`" in row for name in kind.params), row
        for name, param in kind.params.items():
            (part,) = [p for p in row.split("|")[3].split(";") if f"`{name}`" in p]
            assert f"[{param.unit}]" in part, (name, part)
            limits = re.search(r" in ([\[(])([^,]+), ([^\]]+)\]", part)
            if param.lo == SPAN:
                assert limits is None, (name, part)
                continue
            assert limits is not None and (limits[1] == "(") == param.low_open, (name, part)
            assert float(limits[2]) == param.lo and (limits[3] == "span") == (param.hi == SPAN), (name, part)
            assert param.hi == SPAN or float(limits[3]) == param.hi, (name, part)
            assert (param.default is None) == ("default" not in part), (name, part)
