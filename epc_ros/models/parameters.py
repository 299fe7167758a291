"""Parameters and disturbances of the EPC models (EPC_MODEL.md, paper Tables 1-2).

Both are frozen dataclasses whose field names are the symbols of EPC_MODEL.md. Valve
parameters that differ between the small (``sl``, ``se``) and the big (``bl``, ``be``)
valves carry the suffix ``_small`` / ``_big``. Every field has a unit and a constraint;
:func:`replace` (``--set``, ROS parameters, YAML files) refuses physically impossible
values with a :class:`ParameterError` that names the symbol.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import yaml

from .clutch import clutch_load, clutch_load_slope, merged_load, merged_load_slope

VALVES: tuple[str, ...] = ("sl", "bl", "se", "be")
"""Valve names: small/big load (supply -> chamber), small/big exhaust (chamber -> ambient)."""

VALVE_SIZE: dict[str, str] = {"sl": "small", "bl": "big", "se": "small", "be": "big"}


class ParameterError(ValueError):
    """A parameter or disturbance value that is unknown or physically impossible."""


def spec(value: Any, unit: str, check: str, doc: str) -> Any:
    """Dataclass field with unit, constraint (a key of ``CHECKS``) and doc."""
    return field(default=value, metadata={"unit": unit, "check": check, "doc": doc})


_f = spec


def _opt(unit: str, doc: str) -> Any:
    return field(default=None, metadata={"unit": unit, "check": "pos_or_none", "doc": doc})


CHECKS = {
    "pos": (lambda v: v > 0, "must be > 0"),
    "nonneg": (lambda v: v >= 0, "must be >= 0"),
    "any": (lambda v: True, ""),
    "unit": (lambda v: 0 < v <= 1, "must be in (0, 1]"),
    "gt1": (lambda v: v > 1, "must be > 1"),
    "pos_or_none": (lambda v: v is None or v > 0, "must be > 0"),
}


@dataclass(frozen=True)
class Disturbances:
    """Disturbance inputs d = [U_sup, p_sup, T_sup, p_amb, T_amb] (paper Table 1)."""

    U_sup: float = _f(24.0, "V", "pos", "supply voltage of the power stages")
    p_sup: float = _f(9.5e5, "Pa", "pos", "supply pressure, absolute")
    T_sup: float = _f(293.0, "K", "pos", "supply temperature")
    p_amb: float = _f(1.0e5, "Pa", "pos", "ambient pressure, absolute")
    T_amb: float = _f(293.0, "K", "pos", "ambient temperature")

    def __post_init__(self) -> None:
        _validate(self)


@dataclass(frozen=True)
class Parameters:
    """Model parameters of M0/M1/M2 (paper Table 2 as read by EPC_MODEL.md), SI units."""

    kappa: float = _f(1.4, "-", "gt1", "isentropic exponent of air")
    mu0: float = _f(4e-7 * math.pi, "Vs/Am", "pos", "vacuum permeability")
    R: float = _f(287.14, "J/kgK", "pos", "gas constant of air")
    r_DS: float = _f(0.071, "Ohm", "nonneg", "on-resistance of the power-stage switch")
    U_BR: float = _f(71.0, "V", "pos", "breakdown (fast demagnetisation) voltage")
    d_small: float = _f(0.0015, "m", "pos", "inlet diameter, small valves")
    d_big: float = _f(0.0035, "m", "pos", "inlet diameter, big valves")
    d_arm_small: float = _f(0.010, "m", "pos", "armature diameter, small valves")
    d_arm_big: float = _f(0.012, "m", "pos", "armature diameter, big valves")
    s_small: float = _f(489.0, "N/m", "nonneg", "return spring rate, small valves")
    s_big: float = _f(567.0, "N/m", "nonneg", "return spring rate, big valves")
    x_0_small: float = _f(0.0102, "m", "nonneg", "return spring pretension, small valves")
    x_0_big: float = _f(0.0063, "m", "nonneg", "return spring pretension, big valves")
    x_lim1: float = _f(0.0, "m", "any", "armature seat position (all valves)")
    x_lim2_small: float = _f(0.0009, "m", "pos", "armature stroke limit, small valves")
    x_lim2_big: float = _f(0.0012, "m", "pos", "armature stroke limit, big valves")
    m_small: float = _f(0.012, "kg", "pos", "armature mass, small valves")
    m_big: float = _f(0.016, "kg", "pos", "armature mass, big valves")
    N_small: float = _f(600.0, "-", "pos", "coil turns, small valves")
    N_big: float = _f(910.0, "-", "pos", "coil turns, big valves")
    R_coil_small: float = _f(11.24, "Ohm", "pos", "coil resistance, small valves")
    R_coil_big: float = _f(9.339, "Ohm", "pos", "coil resistance, big valves")
    Rel: float = _f(1.2e7, "A/Vs", "pos", "magnetic reluctance at closed valve")
    alpha: float = _f(0.63, "-", "unit", "flow contraction coefficient")
    k: float = _f(30.0, "Ns/m", "nonneg", "armature damping")
    c1: float = _f(1e7, "N/m", "pos", "seat stiffness")
    c2: float = _f(1e7, "N/m", "pos", "stroke-limit stiffness")
    k1: float = _f(1e7, "Ns/m", "nonneg", "seat damping")
    k2: float = _f(1e7, "Ns/m", "nonneg", "stroke-limit damping")
    s_hsp: float = _f(1e4, "N/m", "nonneg", "helper spring rate")
    x_hsp0: float = _f(0.06, "m", "any", "helper spring relaxed length offset")
    x_dsp0: float = _f(0.33e-3, "m", "nonneg", "disc spring idle stroke (informative)")
    A_pst: float = _f(0.0227, "m^2", "pos", "piston area")
    V_d: float = _f(5.59e-4, "m^3", "pos", "dead volume of the chamber")
    m_pst: float = _f(9.4, "kg", "pos", "piston mass")
    k_ht: float = _f(0.02, "W/m^2K", "nonneg", "heat transfer coefficient")
    A_ht: float = _f(0.07, "m^2", "nonneg", "heat transfer area")
    k_pst: float = _f(2250.0, "Ns/m", "nonneg", "piston damping")
    mu_pst: float = _f(0.135, "-", "nonneg", "piston friction coefficient")
    x_pst_lim1: float = _f(-0.005, "m", "any", "piston lower stop")
    x_pst_lim2: float = _f(0.030, "m", "any", "piston upper stop")
    c_pst: float = _f(1e8, "N/m", "pos", "piston stop stiffness")
    k_pst_lim: float = _f(1e8, "Ns/m", "nonneg", "piston stop damping")
    u_fr: float = _f(1000.0, "s/m", "pos", "M1 friction sigmoid steepness")
    a0: float = _f(600.0, "N", "any", "clutch characteristic F_l, constant")
    a1: float = _f(1.2e6, "N/m", "any", "clutch characteristic F_l, linear")
    a2: float = _f(-9.75e7, "N/m^2", "any", "clutch characteristic F_l, quadratic")
    a3: float = _f(3.15e9, "N/m^3", "any", "clutch characteristic F_l, cubic")
    A_eff_sl: float | None = _opt("m^2", "M1/M2 lumped effective area sl (default alpha pi d^2/4)")
    A_eff_bl: float | None = _opt("m^2", "M1/M2 lumped effective area bl (default alpha pi d^2/4)")
    A_eff_se: float | None = _opt("m^2", "M1/M2 lumped effective area se (default alpha pi d^2/4)")
    A_eff_be: float | None = _opt("m^2", "M1/M2 lumped effective area be (default alpha pi d^2/4)")

    def __post_init__(self) -> None:
        _validate(self)
        if self.x_lim2_small <= self.x_lim1 or self.x_lim2_big <= self.x_lim1:
            raise ParameterError("x_lim2: the stroke limit must lie above the seat x_lim1")
        if self.x_pst_lim2 <= self.x_pst_lim1:
            raise ParameterError("x_pst_lim2: the upper piston stop must lie above x_pst_lim1")

    def valve(self, name: str, symbol: str) -> float:
        """Valve parameter ``symbol`` (e.g. ``"d"``, ``"N"``) of valve ``name`` (``sl`` ...)."""
        return float(getattr(self, f"{symbol}_{VALVE_SIZE[name]}"))

    def A_eff(self, name: str) -> float:
        """Lumped effective flow area of valve ``name`` [m^2] (assumption A6)."""
        value = getattr(self, f"A_eff_{name}")
        if value is not None:
            return float(value)
        return self.alpha * math.pi * self.valve(name, "d") ** 2 / 4.0

    def F_l(self, x_pst: float) -> float:
        """Clutch load F_l(x_pst) [N], third-order polynomial."""
        return clutch_load(float(x_pst), self.a0, self.a1, self.a2, self.a3)

    def dF_l(self, x_pst: float) -> float:
        """dF_l/dx_pst [N/m]."""
        return clutch_load_slope(float(x_pst), self.a1, self.a2, self.a3)

    def F_l1(self, x_pst: float) -> float:
        """Clutch load with the helper spring merged in (assumption A7) [N]."""
        return merged_load(float(x_pst), self.a0, self.a1, self.a2, self.a3, self.s_hsp, self.x_hsp0)

    def dF_l1(self, x_pst: float) -> float:
        """dF_l1/dx_pst [N/m]."""
        return merged_load_slope(float(x_pst), self.a1, self.a2, self.a3, self.s_hsp)


def check_value(name: str, value: Any, unit: str, check: str, verdict: str = "physically impossible") -> None:
    """Raise ParameterError naming ``name`` unless ``value`` is a finite number passing ``check``."""
    if value is None and check == "pos_or_none":
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{name}: expected a number [{unit}], got {value!r}")
    if not math.isfinite(value):
        raise ParameterError(f"{name}: must be finite, got {value!r}")
    ok, reason = CHECKS[check]
    if not ok(value):
        raise ParameterError(f"{name}={value!r} [{unit}] is {verdict}: {reason}")


def _validate(obj: Any) -> None:
    for f in dataclasses.fields(obj):
        check_value(f.name, getattr(obj, f.name), f.metadata["unit"], f.metadata["check"])


T = TypeVar("T", Parameters, Disturbances)


def symbols(cls: type[Parameters] | type[Disturbances]) -> tuple[str, ...]:
    """Names (EPC_MODEL.md symbols) of all fields of ``cls``."""
    return tuple(f.name for f in dataclasses.fields(cls))


def unit(cls: type[Parameters] | type[Disturbances], name: str) -> str:
    """SI unit of field ``name``."""
    return {f.name: f.metadata["unit"] for f in dataclasses.fields(cls)}[name]


def replace(obj: T, overrides: Mapping[str, Any]) -> T:
    """A copy of ``obj`` with ``overrides`` (symbol -> value) applied and validated."""
    known = set(symbols(type(obj)))
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ParameterError(f"unknown {type(obj).__name__[:-1].lower()} name: {', '.join(unknown)}")
    values: dict[str, Any] = {}
    for name, value in overrides.items():
        try:
            values[name] = None if value is None else float(value)
        except (TypeError, ValueError):
            raise ParameterError(f"{name}: expected a number, got {value!r}") from None
    return dataclasses.replace(obj, **values)


def split_overrides(
    overrides: Mapping[str, Any],
    parameters: Parameters | None = None,
    disturbances: Disturbances | None = None,
) -> tuple[Parameters, Disturbances]:
    """Apply mixed overrides (disturbance or parameter symbols) to the defaults."""
    p_names, d_names = set(symbols(Parameters)), set(symbols(Disturbances))
    unknown = sorted(set(overrides) - p_names - d_names)
    if unknown:
        raise ParameterError(f"unknown parameter or disturbance name: {', '.join(unknown)}")
    p = replace(parameters or Parameters(), {k: v for k, v in overrides.items() if k in p_names})
    d = replace(disturbances or Disturbances(), {k: v for k, v in overrides.items() if k in d_names})
    return p, d


def parse_assignments(items: list[str]) -> dict[str, float]:
    """Parse ``NAME=VALUE`` strings (``--set``) into a mapping; raises ParameterError."""
    out: dict[str, float] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip():
            raise ParameterError(f"--set expects NAME=VALUE, got {item!r}")
        try:
            out[name.strip()] = float(text)
        except ValueError:
            raise ParameterError(f"{name.strip()}: expected a number, got {text!r}") from None
    return out


def non_default(obj: Parameters | Disturbances) -> dict[str, float]:
    """Fields of ``obj`` that differ from the defaults (for bag custom_data)."""
    default = type(obj)()
    return {
        f.name: getattr(obj, f.name)
        for f in dataclasses.fields(obj)
        if getattr(obj, f.name) != getattr(default, f.name)
    }


def load_parameter_file(path: str | Path) -> dict[str, float]:
    """Overrides (symbol -> value) from a YAML file, e.g. calibrated parameters.

    Format: a mapping of EPC_MODEL.md symbols to numbers, either at the top level or under
    ``parameters:`` (and ``disturbances:``); other top-level keys (``meta:`` ...) are ignored
    when the sections are used. Unknown symbols are refused.
    """
    try:
        doc = yaml.safe_load(Path(path).read_text())
    except OSError as exc:
        raise ParameterError(f"{path}: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise ParameterError(f"{path}: not YAML ({exc})") from None
    if not isinstance(doc, dict):
        raise ParameterError(f"{path}: expected a mapping of parameter symbols to values")
    if "parameters" in doc or "disturbances" in doc:
        doc = {**(doc.get("parameters") or {}), **(doc.get("disturbances") or {})}
    split_overrides(doc)  # validates names and values
    return {str(k): float(v) for k, v in doc.items()}


def save_parameter_file(path: str | Path, overrides: Mapping[str, float],
                        meta: Mapping[str, Any] | None = None) -> None:
    """Write overrides as a YAML file :func:`load_parameter_file` reads."""
    split_overrides(overrides)
    doc: dict[str, Any] = {"parameters": {k: float(v) for k, v in overrides.items()}}
    if meta:
        doc["meta"] = dict(meta)
    Path(path).write_text(yaml.safe_dump(doc, sort_keys=False))
