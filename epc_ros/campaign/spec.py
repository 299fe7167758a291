"""The fault campaign's grid (YAML): fault kind x target x trigger time x severity x
operating point over a seeded family of random clutch profiles, plus a nominal run per
profile and operating point.

Validated like every input of the suite: :func:`parse_spec` raises :class:`CampaignError`
with one line naming the file and the field. docs/ecu.md is the schema's reference.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import reprlib
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from ..ecu import EcuParams
from ..faults.kinds import KINDS
from ..faults.scenario import FaultError, Scenario, parse_scenario, read_yaml
from ..models import MODELS
from ..models.parameters import DISTURBANCES, ParameterError, split_overrides

SPEC_FILE_BYTES = 2**20
"""Size limit of a campaign file [bytes]."""
MAX_SCENARIOS = 10**6
"""Most scenarios in one campaign."""
SETPOINT_LOSS = "setpoint_loss"
"""The campaign's own fault kind: no set-point reaches the ECU from ``at`` for ``duration``."""
NOMINAL = "none"
"""The kind column of a nominal run."""
FAULT_ID = "fault"


class CampaignError(ValueError):
    """A campaign grid that cannot be run."""


@dataclass(frozen=True)
class FaultCase:
    """One fault of the grid: ``kind``, ``target``, trigger time ``at`` [s], ``duration`` [s]
    (None: to the end), ``params`` (its severity, SI) and the plant scenario (None for a
    set-point loss and a nominal run)."""

    kind: str
    target: str = ""
    at: float = math.nan
    duration: float | None = None
    params: tuple[tuple[str, float], ...] = ()
    scenario: Scenario | None = None

    @property
    def severity(self) -> str:
        """The parameters as ``name=value`` (SI), space separated."""
        return " ".join(f"{k}={v!r}" for k, v in self.params)

    @property
    def setpoint_lost(self) -> tuple[tuple[float, float], ...]:
        """The set-point loss interval [start, end) [s] of this case (none for plant faults)."""
        if self.kind != SETPOINT_LOSS:
            return ()
        return ((self.at, math.inf if self.duration is None else self.at + self.duration),)


NOMINAL_CASE = FaultCase(NOMINAL)


@dataclass(frozen=True)
class CampaignSpec:
    """A campaign: plant ``model``, scenario length ``duration`` and sample time ``dt`` [s],
    ``profiles`` random clutch profiles (seeds ``seed`` .. ``seed + profiles - 1``), the
    operating points (disturbance overrides, the cross product of the lists), the ECU's
    parameters and the fault cases."""

    model: str = "M1"
    duration: float = 1.0
    dt: float = 1e-3
    seed: int = 0
    profiles: int = 1
    operating_points: tuple[tuple[tuple[str, float], ...], ...] = ((),)
    ecu: EcuParams = field(default_factory=EcuParams)
    faults: tuple[FaultCase, ...] = ()
    source: str = ""

    @property
    def op_columns(self) -> tuple[str, ...]:
        """The disturbance symbols the operating points set."""
        return tuple(k for k, _ in self.operating_points[0])

    def groups(self) -> list[Group]:
        """The scenarios, grouped by (operating point, profile): the nominal run, then each fault."""
        out, k = [], 0
        per = 1 + len(self.faults)
        for j, op in enumerate(self.operating_points):
            for i in range(self.profiles):
                out.append(Group(k, j, self.seed + i, op))
                k += per
        return out

    def __len__(self) -> int:
        return len(self.operating_points) * self.profiles * (1 + len(self.faults))

    def case(self, index: int) -> FaultCase:
        """Case ``index`` of a group (0: nominal)."""
        return NOMINAL_CASE if index == 0 else self.faults[index - 1]

    def digest(self) -> str:
        """Hash of everything that decides the rows (what a resumed run must match)."""
        doc = {"model": self.model, "duration": self.duration, "dt": self.dt, "seed": self.seed,
               "profiles": self.profiles, "operating_points": self.operating_points,
               "ecu": {f.name: getattr(self.ecu, f.name) for f in fields(EcuParams)},
               "faults": [(c.kind, c.target, c.at, c.duration, c.params) for c in self.faults]}
        return hashlib.sha256(json.dumps(doc, default=repr).encode()).hexdigest()[:20]


@dataclass(frozen=True)
class Group:
    """The scenarios ``first`` .. ``first + 1 + len(faults)`` - 1 on one operating point ``op``
    (index ``op_index``) and one profile (seed ``profile``)."""

    first: int
    op_index: int
    profile: int
    op: tuple[tuple[str, float], ...]


# ---------------------------------------------------------------------- parsing
def _values(where: str, name: str, value: Any) -> list[Any]:
    """A field that is one value or a non-empty list of them."""
    items = value if isinstance(value, list) else [value]
    if not items:
        raise CampaignError(f"{where}: {name}: an empty list")
    return items


def _number(where: str, name: str, value: Any, lo: float, hi: float, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not lo <= value <= hi:
        raise CampaignError(f"{where}: {name}: expected a number in [{lo:g}, {hi:g}] {unit}, got {reprlib.repr(value)}")
    return float(value)


def _integer(where: str, name: str, value: Any, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise CampaignError(f"{where}: {name}: expected an integer in [{lo}, {hi}], got {reprlib.repr(value)}")
    return value


def _operating_points(where: str, value: Any) -> tuple[tuple[tuple[str, float], ...], ...]:
    if value is None:
        return ((),)
    if not isinstance(value, dict) or not value:
        raise CampaignError(f"{where}: operating_points: expected a mapping of disturbances ({', '.join(DISTURBANCES)})"
                            f" to values or lists, got {reprlib.repr(value)}")
    axes = []
    for name, items in value.items():
        if name not in DISTURBANCES:
            raise CampaignError(f"{where}: operating_points: unknown disturbance {reprlib.repr(name)}"
                                f" (expected one of {', '.join(DISTURBANCES)})")
        axes.append([(name, _number(where, f"operating_points.{name}", v, -math.inf, math.inf, ""))
                     for v in _values(where, f"operating_points.{name}", items)])
    points = tuple(tuple(p) for p in itertools.product(*axes))
    for p in points:
        try:
            split_overrides(dict(p))
        except ParameterError as exc:
            raise CampaignError(f"{where}: operating_points: {exc}") from None
    return points


def _ecu(where: str, value: Any) -> EcuParams:
    if value is None:
        return EcuParams()
    names = [f.name for f in fields(EcuParams)]
    if not isinstance(value, dict) or any(k not in names for k in value):
        bad = next((k for k in value if k not in names), None) if isinstance(value, dict) else None
        raise CampaignError(f"{where}: ecu: unknown field {reprlib.repr(bad)} (expected: {', '.join(names)})"
                            if bad is not None else f"{where}: ecu: expected a mapping of EcuParams fields")
    try:
        return EcuParams(**value)
    except (ParameterError, TypeError) as exc:
        raise CampaignError(f"{where}: ecu: {exc}") from None


CASE_FIELDS = ("kind", "target", "at", "duration")


def _cases(where: str, k: int, entry: Any, duration: float) -> list[FaultCase]:
    here = f"{where}: faults[{k}]"
    if not isinstance(entry, dict):
        raise CampaignError(f"{here}: expected a mapping with kind, target, at, got {reprlib.repr(entry)}")
    kind = entry.get("kind")
    if kind != SETPOINT_LOSS and kind not in KINDS:
        raise CampaignError(f"{here}: kind: unknown kind {reprlib.repr(kind)}"
                            f" (expected one of {', '.join((*KINDS, SETPOINT_LOSS))})")
    if "at" not in entry:
        raise CampaignError(f"{here}: at: missing (the trigger time [s], or a list of them)")
    params = KINDS[kind].params if kind in KINDS else {}
    unknown = [str(n) for n in entry if n not in CASE_FIELDS and n not in params]
    if unknown:
        raise CampaignError(f"{here}: unknown field {unknown[0]!r} for kind {kind}"
                            f" (expected: {', '.join((*CASE_FIELDS, *params))})")
    targets = KINDS[kind].targets if kind in KINDS else ("setpoint",)
    target_list = _values(here, "target", entry.get("target", list(targets) if len(targets) == 1 else None))
    if target_list == [None]:
        raise CampaignError(f"{here}: target: missing (one of {', '.join(targets)}, or a list)")
    ats = [_number(here, "at", a, 0.0, duration, "s") for a in _values(here, "at", entry["at"])]
    durations = ([None] if entry.get("duration") is None else
                 [_number(here, "duration", d, 1e-9, math.inf, "s")
                  for d in _values(here, "duration", entry["duration"])])
    axes = [[(n, v) for v in _values(here, n, entry[n])] for n in params if n in entry]
    out = []
    for target, at, dur, ps in itertools.product(target_list, ats, durations, itertools.product(*axes)):
        if kind == SETPOINT_LOSS:
            if target != "setpoint":
                raise CampaignError(f"{here}: target: {reprlib.repr(target)} is no target of {kind}"
                                    " (expected setpoint)")
            out.append(FaultCase(kind, target, at, dur))
            continue
        doc = {"id": FAULT_ID, "kind": kind, "target": target, "trigger": {"at": at}, **dict(ps)}
        if dur is not None:
            doc["duration"] = dur
        try:
            scenario = parse_scenario({"faults": [doc]})
        except FaultError as exc:
            raise CampaignError(f"{here}: {str(exc).replace(f'faults[0] (id {FAULT_ID!r}): ', '')}") from None
        f = scenario.faults[0]
        out.append(FaultCase(kind, str(target), at, dur, tuple(f.params.items()), scenario))
    return out


TOP_FIELDS = ("model", "duration", "dt", "seed", "profiles", "operating_points", "ecu", "faults")


def parse_spec(doc: Any, source: str = "campaign") -> CampaignSpec:
    """A CampaignSpec from the mapping of a campaign file; raises CampaignError (one line)."""
    if not isinstance(doc, dict):
        raise CampaignError(f"{source}: expected a mapping with {', '.join(TOP_FIELDS)}, got {reprlib.repr(doc)}")
    unknown = [str(k) for k in doc if k not in TOP_FIELDS]
    if unknown:
        raise CampaignError(f"{source}: unknown field {unknown[0]!r} (expected: {', '.join(TOP_FIELDS)})")
    model = doc.get("model", "M1")
    if model not in MODELS:
        raise CampaignError(f"{source}: model: expected one of {', '.join(MODELS)}, got {reprlib.repr(model)}")
    duration = _number(source, "duration", doc.get("duration", 1.0), 0.01, 3600.0, "s")
    dt = _number(source, "dt", doc.get("dt", 1e-3), 1e-5, 0.1, "s")
    entries = doc.get("faults") or []
    if not isinstance(entries, list):
        raise CampaignError(f"{source}: faults: expected a list of fault entries, got {reprlib.repr(entries)}")
    spec = CampaignSpec(
        model=model, duration=duration, dt=dt,
        seed=_integer(source, "seed", doc.get("seed", 0), 0, 2**31),
        profiles=_integer(source, "profiles", doc.get("profiles", 1), 1, MAX_SCENARIOS),
        operating_points=_operating_points(source, doc.get("operating_points")),
        ecu=_ecu(source, doc.get("ecu")),
        faults=tuple(c for k, e in enumerate(entries) for c in _cases(source, k, e, duration)),
        source=source)
    if len(spec) > MAX_SCENARIOS:
        raise CampaignError(f"{source}: {len(spec)} scenarios, more than {MAX_SCENARIOS}")
    return spec


def load_spec(path: str | Path, overrides: Mapping[str, Any] | None = None) -> CampaignSpec:
    """The campaign in the YAML file ``path`` (top-level fields replaced by ``overrides``);
    raises CampaignError naming the file and the field."""
    try:
        doc = read_yaml(path, SPEC_FILE_BYTES)
    except FaultError as exc:
        raise CampaignError(str(exc)) from None
    if isinstance(doc, dict) and overrides:
        doc = {**doc, **overrides}
    return parse_spec(doc, str(path))
