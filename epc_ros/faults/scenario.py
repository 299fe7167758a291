"""Fault scenario files (YAML): a list of faults, each with an id, kind, target, its
parameters, a trigger, a duration and a seed, plus an optional nominal sensor model.

Validated like every input of the suite: :func:`load_scenario` raises :class:`FaultError`
with one line naming the file, the entry (``faults[2] (id 'sl_stuck')``) and the field.
docs/faults.md is the schema's reference.
"""

from __future__ import annotations

import math
import re
import reprlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ..io.table import TableError, read_text
from ..schema import outside
from .kinds import KINDS, SENSORS, SIGNAL_SPAN, SIGNAL_UNIT, Kind

SCENARIO_FILE_BYTES = 2**20
"""Size limit of a scenario file [bytes]."""
MAX_FAULTS = 1000
"""Most faults in one scenario."""
MAX_TIME = 3600.0
"""Latest trigger time and longest duration [s] (the longest offline run)."""
MAX_SEED = 2**63 - 1

ID_PATTERN = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,62}$")
"""A fault id: also a ROS parameter name segment (``faults.<id>.active``)."""

SIGNALS: dict[str, str] = {"x_pst": "m", "p_ch": "Pa", "v_pst": "m/s"}
"""Plant signals a level trigger can watch (true values, before the sensors) and their SI units."""
UNITS: dict[str, dict[str, float]] = {
    "m": {"m": 1.0, "mm": 1e-3, "um": 1e-6},
    "Pa": {"Pa": 1.0, "kPa": 1e3, "bar": 1e5, "MPa": 1e6},
    "m/s": {"m/s": 1.0, "mm/s": 1e-3},
}
OPERATORS = (">=", "<=", ">", "<")
_WHEN = re.compile(r"^\s*([A-Za-z_]+)\s*(>=|<=|>|<)\s*([-+0-9.eE]+)\s*([A-Za-z/]*)\s*$")


class FaultError(ValueError):
    """A fault scenario (or a fault command) that cannot be used."""


@dataclass(frozen=True)
class Trigger:
    """When a fault takes effect: at time ``at`` [s]; when ``signal op level`` (SI) first
    holds on a step; or on command (``command``)."""

    at: float | None = None
    signal: str | None = None
    op: str | None = None
    level: float | None = None
    command: bool = False

    def holds(self, values: Mapping[str, float]) -> bool:
        """Whether a level trigger's condition holds for the plant signals ``values``."""
        v, level = values[self.signal or ""], float(self.level or 0.0)
        return {">": v > level, "<": v < level, ">=": v >= level, "<=": v <= level}[self.op or ">"]

    def describe(self) -> str:
        if self.at is not None:
            return f"at {self.at:g} s"
        if self.signal is not None:
            return f"when {self.signal} {self.op} {self.level:g} {SIGNALS[self.signal]}"
        return "on command"


@dataclass(frozen=True)
class Fault:
    """One fault of a scenario: parameters in SI, ``duration`` [s] (None: until cleared)."""

    id: str
    kind: str
    target: str
    params: dict[str, float]
    trigger: Trigger
    duration: float | None = None
    seed: int | None = None

    @property
    def spec(self) -> Kind:
        return KINDS[self.kind]

    def describe(self) -> str:
        """One line: id, kind, target, parameters, trigger, duration."""
        ps = "".join(f" {k}={v:g}" for k, v in self.params.items())
        dur = f" for {self.duration:g} s" if self.duration is not None else ""
        return f"{self.id}: {self.kind} {self.target}{ps} {self.trigger.describe()}{dur}"


@dataclass(frozen=True)
class SensorModel:
    """The nominal sensor of one published signal: ``resolution`` (0: none) and white noise
    of std ``noise`` (0: none) in the signal's SI unit. The default is the ideal sensor."""

    resolution: float = 0.0
    noise: float = 0.0

    @property
    def ideal(self) -> bool:
        return self.resolution == 0.0 and self.noise == 0.0


@dataclass(frozen=True)
class Scenario:
    """Faults in file order, the nominal sensors by signal, the scenario seed, the source."""

    faults: tuple[Fault, ...] = ()
    sensors: dict[str, SensorModel] = field(default_factory=dict)
    seed: int = 0
    source: str = ""

    def fault(self, fault_id: str) -> Fault:
        """The fault called ``fault_id``; FaultError naming the known ids otherwise."""
        for f in self.faults:
            if f.id == fault_id:
                return f
        known = ", ".join(f.id for f in self.faults) or "none"
        raise FaultError(f"unknown fault id {fault_id!r} (known: {known})")

    def sensor(self, signal: str) -> SensorModel:
        return self.sensors.get(signal, SensorModel())

    def check_not_past(self, t_now: float) -> None:
        """FaultError for a time trigger before ``t_now`` [s] (a scenario loaded into a running plant)."""
        for k, f in enumerate(self.faults):
            if f.trigger.at is not None and f.trigger.at < t_now:
                raise FaultError(f"{_where(self.source, k, f.id)}: trigger.at={f.trigger.at!r} s is in the past"
                                 f" (the plant is at t={t_now:g} s)")

    def as_dict(self) -> dict[str, Any]:
        """The scenario as the mapping :func:`parse_scenario` reads (e.g. for bag metadata)."""
        out: dict[str, Any] = {"seed": self.seed}
        if self.sensors:
            out["sensors"] = {s: {"resolution": m.resolution, "noise": m.noise} for s, m in self.sensors.items()}
        faults = []
        for f in self.faults:
            t = f.trigger
            trig: dict[str, Any] = ({"at": t.at} if t.at is not None else
                                    {"when": f"{t.signal} {t.op} {t.level!r}"} if t.signal else {"on": "command"})
            entry: dict[str, Any] = {"id": f.id, "kind": f.kind, "target": f.target, **f.params, "trigger": trig}
            if f.duration is not None:
                entry["duration"] = f.duration
            if f.seed is not None:
                entry["seed"] = f.seed
            faults.append(entry)
        out["faults"] = faults
        return out

    def to_yaml(self) -> str:
        return yaml.safe_dump(self.as_dict(), sort_keys=False)


@dataclass(frozen=True)
class Command:
    """A scheduled command: fault ``id`` activated (``active``) or cleared at time ``t`` [s]."""

    t: float
    id: str
    active: bool


_COMMAND = re.compile(r"^\s*([A-Za-z][A-Za-z0-9_]*)\s*=\s*(on|off)\s*@\s*(\S+)\s*$")


def parse_command(text: str, scenario: Scenario, flag: str = "--command") -> Command:
    """``ID=on@T`` or ``ID=off@T`` (T [s]) for a fault of ``scenario``; FaultError naming ``flag``."""
    m = _COMMAND.match(text)
    if m is None:
        raise FaultError(f"{flag}: expected ID=on@SECONDS or ID=off@SECONDS, got {text!r}")
    fid, state, when = m.groups()
    scenario.fault(fid)
    try:
        t = float(when)
    except ValueError:
        raise FaultError(f"{flag} {text}: {when!r} is not a number of seconds") from None
    interval = outside(t, 0.0, MAX_TIME)
    if interval is not None:
        raise FaultError(f"{flag} {text}: t={t!r} s is outside {interval} s")
    return Command(t, fid, state == "on")


# ---------------------------------------------------------------------- parsing
class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader refusing a key given twice in one mapping (YAML would keep the last)."""

    def construct_mapping(self, node, deep=False):
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"key {key!r} given twice", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_implicit_resolver(  # YAML 1.2 floats: 7.0e5 and 1e-7 are numbers, not text
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def _where(source: str, k: int, fault_id: Any = None) -> str:
    head = f"{source}: " if source else ""
    name = f" (id {fault_id!r})" if isinstance(fault_id, str) else ""
    return f"{head}faults[{k}]{name}"


def _number(where: str, name: str, value: Any, unit: str, lo: float, hi: float, *, open_lo: bool = False) -> float:
    """``value`` as a float inside [lo, hi] (``(lo, hi]`` with open_lo); FaultError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise FaultError(f"{where}: {name}: expected a number [{unit}], got {reprlib.repr(value)}")
    interval = outside(float(value), lo, hi, low_open=open_lo)
    if interval is not None:
        raise FaultError(f"{where}: {name}={value!r} [{unit}] is outside {interval} {unit}")
    return float(value)


def _seed(where: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_SEED:
        raise FaultError(f"{where}: seed: expected an integer in [0, 2^63 - 1], got {reprlib.repr(value)}")
    return int(value)


def _parse_when(where: str, text: Any) -> Trigger:
    if not isinstance(text, str):
        raise FaultError(f"{where}: trigger.when: expected text like 'x_pst > 8 mm', got {reprlib.repr(text)}")
    m = _WHEN.match(text)
    if m is None:
        raise FaultError(f"{where}: trigger.when: expected 'SIGNAL OP LEVEL [UNIT]' (e.g. 'x_pst > 8 mm'),"
                         f" got {text!r}")
    signal, op, number, unit = m.groups()
    if signal not in SIGNALS:
        raise FaultError(f"{where}: trigger.when: unknown signal {signal!r} (expected one of {', '.join(SIGNALS)})")
    scales = UNITS[SIGNALS[signal]]
    unit = unit or SIGNALS[signal]
    if unit not in scales:
        raise FaultError(f"{where}: trigger.when: unit {unit!r} does not fit {signal}"
                         f" (expected one of {', '.join(scales)})")
    try:
        level = float(number) * scales[unit]
    except ValueError:
        raise FaultError(f"{where}: trigger.when: {number!r} is not a number") from None
    if not math.isfinite(level):
        raise FaultError(f"{where}: trigger.when: the level must be finite, got {number!r}")
    return Trigger(signal=signal, op=op, level=level)


def _parse_trigger(where: str, value: Any) -> Trigger:
    if not isinstance(value, dict) or len(value) != 1:
        raise FaultError(f"{where}: trigger: expected one of {{at: SECONDS}}, {{when: 'x_pst > 8 mm'}},"
                         f" {{on: command}}, got {reprlib.repr(value)}")
    (key, arg), = value.items()
    if key is True:
        key = "on"  # YAML 1.1 reads the key on as true
    if key == "at":
        if isinstance(arg, (int, float)) and not isinstance(arg, bool) and arg < 0:
            raise FaultError(f"{where}: trigger.at={arg!r} s is in the past (before t = 0)")
        return Trigger(at=_number(where, "trigger.at", arg, "s", 0.0, MAX_TIME))
    if key == "when":
        return _parse_when(where, arg)
    if key == "on":
        if arg != "command":
            raise FaultError(f"{where}: trigger.on: expected 'command', got {reprlib.repr(arg)}")
        return Trigger(command=True)
    raise FaultError(f"{where}: trigger: unknown trigger {key!r} (expected at, when or on)")


COMMON_FIELDS = ("id", "kind", "target", "trigger", "duration", "seed")


def _parse_fault(source: str, entry: Any, seen: dict[str, int], k: int) -> Fault:
    where = _where(source, k)
    if not isinstance(entry, dict):
        raise FaultError(f"{where}: expected a mapping with id, kind, target, trigger, got {reprlib.repr(entry)}")
    fid = entry.get("id")
    if not isinstance(fid, str) or not ID_PATTERN.match(fid):
        raise FaultError(f"{where}: id: expected a name of letters, digits and _ starting with a letter"
                         f" (at most 63), got {reprlib.repr(fid)}")
    where = _where(source, k, fid)
    if fid in seen:
        raise FaultError(f"{where}: id: {fid!r} is already the id of faults[{seen[fid]}]")
    kind_name = entry.get("kind")
    if kind_name not in KINDS:
        raise FaultError(f"{where}: kind: unknown kind {reprlib.repr(kind_name)} (expected one of {', '.join(KINDS)})")
    kind = KINDS[kind_name]
    target = entry.get("target")
    if target not in kind.targets:
        raise FaultError(f"{where}: target: {reprlib.repr(target)} is no target of {kind.name}"
                         f" (expected one of {', '.join(kind.targets)})")
    unknown = [str(n) for n in entry if n not in COMMON_FIELDS and n not in kind.params]
    if unknown:
        allowed = ", ".join((*COMMON_FIELDS, *kind.params))
        raise FaultError(f"{where}: unknown field {unknown[0]!r} for kind {kind.name} (expected: {allowed})")
    if "trigger" not in entry:
        raise FaultError(f"{where}: trigger: missing (at, when or on)")
    params: dict[str, float] = {}
    for name, spec in kind.params.items():
        if name not in entry:
            if spec.default is None:
                raise FaultError(f"{where}: {name}: missing ({spec.doc} [{spec.unit_of(target)}])")
            params[name] = spec.default
            continue
        lo, hi = spec.bounds(target)
        params[name] = _number(where, name, entry[name], spec.unit_of(target), lo, hi, open_lo=spec.low_open)
    if kind.name == "slow_armature" and not (params["extra_on"] or params["extra_off"]):
        raise FaultError(f"{where}: extra_on, extra_off: at least one must be > 0 s")
    duration = entry.get("duration")
    if duration is not None:
        duration = _number(where, "duration", duration, "s", 0.0, MAX_TIME, open_lo=True)
    seed = None if entry.get("seed") is None else _seed(where, entry["seed"])
    seen[fid] = k
    return Fault(fid, kind.name, target, params, _parse_trigger(where, entry["trigger"]), duration, seed)


def _parse_sensors(source: str, value: Any) -> dict[str, SensorModel]:
    head = f"{source}: " if source else ""
    if not isinstance(value, dict):
        raise FaultError(f"{head}sensors: expected a mapping of signals ({', '.join(SENSORS)}) to"
                         f" {{resolution, noise}}, got {reprlib.repr(value)}")
    out: dict[str, SensorModel] = {}
    for signal, spec in value.items():
        where = f"{head}sensors.{signal}"
        if signal not in SENSORS:
            raise FaultError(f"{head}sensors: unknown signal {reprlib.repr(signal)}"
                             f" (expected one of {', '.join(SENSORS)})")
        if not isinstance(spec, dict) or set(spec) - {"resolution", "noise"}:
            raise FaultError(f"{where}: expected a mapping with resolution and/or noise, got {reprlib.repr(spec)}")
        unit, span = SIGNAL_UNIT[signal], SIGNAL_SPAN[signal]
        out[signal] = SensorModel(
            resolution=_number(where, "resolution", spec.get("resolution", 0.0), unit, 0.0, span),
            noise=_number(where, "noise", spec.get("noise", 0.0), unit, 0.0, span))
    return out


def parse_scenario(doc: Any, source: str = "") -> Scenario:
    """A Scenario from the mapping of a scenario file; raises FaultError (one line)."""
    head = f"{source}: " if source else ""
    if doc is None:
        doc = {}
    if not isinstance(doc, dict):
        raise FaultError(f"{head}expected a mapping with faults: (and seed:, sensors:), got {reprlib.repr(doc)}")
    unknown = sorted(str(k) for k in doc if k not in ("faults", "seed", "sensors"))
    if unknown:
        raise FaultError(f"{head}unknown top-level field {unknown[0]!r} (expected faults, seed, sensors)")
    seed = _seed(source or "scenario", doc.get("seed", 0))
    sensors = _parse_sensors(source, doc["sensors"]) if doc.get("sensors") is not None else {}
    entries = doc.get("faults") or []
    if not isinstance(entries, list):
        raise FaultError(f"{head}faults: expected a list of faults, got {reprlib.repr(entries)}")
    if len(entries) > MAX_FAULTS:
        raise FaultError(f"{head}faults: {len(entries)} faults, more than {MAX_FAULTS}")
    seen: dict[str, int] = {}
    faults = tuple(_parse_fault(source, e, seen, k) for k, e in enumerate(entries))
    return Scenario(faults, sensors, seed, source)


def read_yaml(path: str | Path, max_bytes: int = SCENARIO_FILE_BYTES) -> Any:
    """The YAML document in ``path`` (at most ``max_bytes``; a key twice refused, 7e5 a number);
    raises FaultError naming the file."""
    try:
        text = read_text(path, max_bytes=max_bytes)
    except TableError as exc:
        raise FaultError(str(exc)) from None
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as exc:
        raise FaultError(f"{path}: not YAML ({' '.join(str(exc).split())})") from None


def load_scenario(path: str | Path) -> Scenario:
    """The scenario in the YAML file ``path``; raises FaultError naming the file, entry and field."""
    return parse_scenario(read_yaml(path), str(path))
