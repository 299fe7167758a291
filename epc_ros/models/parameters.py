"""Parameters and disturbances of the EPC models (EPC_MODEL.md, paper Tables 1-2).

Both are frozen dataclasses whose field names are the symbols of EPC_MODEL.md. Valve
parameters that differ between the small (``sl``, ``se``) and the big (``bl``, ``be``)
valves carry the suffix ``_small`` / ``_big``. Every field has a unit and a closed
physical range (:mod:`epc_ros.schema`; docs/input_validation.md says why each);
construction and :func:`replace` (``--set``, ROS parameters, YAML files) refuse a value
outside it, and a supply pressure not above the ambient one, with a :class:`ParameterError`
naming the symbol, the value and the range.
"""

from __future__ import annotations

import dataclasses
import math
import reprlib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import yaml

from ..io.atomic import atomic_text
from ..io.table import TableError, read_text
from ..schema import ParameterError, build, spec, validate_settings
from .clutch import clutch_load, clutch_load_slope, merged_load, merged_load_slope

VALVES: tuple[str, ...] = ("sl", "bl", "se", "be")
"""Valve names: small/big load (supply -> chamber), small/big exhaust (chamber -> ambient)."""

VALVE_SIZE: dict[str, str] = {"sl": "small", "bl": "big", "se": "small", "be": "big"}


def valid_duty(value: Any) -> Any:
    """True where ``value`` (a number or an array) is a duty cycle a model may see: a
    finite number in [0, 1]."""
    if isinstance(value, float):  # a message's value: 0.1 us, not the 5 us of the array path
        return 0.0 <= value <= 1.0  # NaN compares False, +-inf is outside
    return np.isfinite(value) & (value >= 0.0) & (value <= 1.0)


TD_MAX = 0.05
"""Largest valve command dead-time accepted [s] (M0's valves close 8-15 ms late)."""


def _r(value: Any, unit: str, lo: float, hi: float, doc: str) -> Any:
    """A field with unit, closed physical range [lo, hi] and doc (settable while running).

    A field whose default is ``None`` (derived, e.g. ``A_eff_sl``) also accepts ``None``.
    """
    return spec(value, unit, (lo, hi), doc, physical=True)


@dataclass(frozen=True)
class Disturbances:
    """Disturbance inputs d = [U_sup, p_sup, T_sup, p_amb, T_amb] (paper Table 1)."""

    U_sup: float = _r(24.0, "V", 6.0, 48.0, "supply voltage of the power stages")
    p_sup: float = _r(9.5e5, "Pa", 1e5, 2e6, "supply pressure, absolute")
    T_sup: float = _r(293.0, "K", 233.15, 398.15, "supply temperature")
    p_amb: float = _r(1.0e5, "Pa", 5e4, 1.1e5, "ambient pressure, absolute")
    T_amb: float = _r(293.0, "K", 233.15, 398.15, "ambient temperature")

    def __post_init__(self) -> None:
        validate_settings(self)
        if self.p_sup <= self.p_amb:
            raise ParameterError(
                f"p_sup={self.p_sup!r} [Pa] must be above p_amb={self.p_amb!r} [Pa] (both absolute)"
            )


DISTURBANCES: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(Disturbances))
"""Disturbance symbols (EPC_MODEL.md), in the order of d."""


@dataclass(frozen=True)
class Parameters:
    """Model parameters of M0/M1/M2 (paper Table 2 as read by EPC_MODEL.md), SI units."""

    kappa: float = _r(1.4, "-", 1.1, 1.67, "isentropic exponent of air")
    mu0: float = _r(4e-7 * math.pi, "Vs/Am", 1.2e-6, 1.3e-6, "vacuum permeability")
    R: float = _r(287.14, "J/kgK", 100.0, 1000.0, "gas constant of air")
    r_DS: float = _r(0.071, "Ohm", 0.0, 10.0, "on-resistance of the power-stage switch")
    U_BR: float = _r(71.0, "V", 30.0, 200.0, "breakdown (fast demagnetisation) voltage")
    d_small: float = _r(0.0015, "m", 1e-4, 0.01, "inlet diameter, small valves")
    d_big: float = _r(0.0035, "m", 1e-4, 0.01, "inlet diameter, big valves")
    d_arm_small: float = _r(0.010, "m", 0.001, 0.05, "armature diameter, small valves")
    d_arm_big: float = _r(0.012, "m", 0.001, 0.05, "armature diameter, big valves")
    s_small: float = _r(489.0, "N/m", 0.0, 1e5, "return spring rate, small valves")
    s_big: float = _r(567.0, "N/m", 0.0, 1e5, "return spring rate, big valves")
    x_0_small: float = _r(0.0102, "m", 0.0, 0.05, "return spring pretension, small valves")
    x_0_big: float = _r(0.0063, "m", 0.0, 0.05, "return spring pretension, big valves")
    x_lim1: float = _r(0.0, "m", -0.001, 0.001, "armature seat position (all valves)")
    x_lim2_small: float = _r(0.0009, "m", 1e-5, 0.005, "armature stroke limit, small valves")
    x_lim2_big: float = _r(0.0012, "m", 1e-5, 0.005, "armature stroke limit, big valves")
    m_small: float = _r(0.012, "kg", 0.001, 0.5, "armature mass, small valves")
    m_big: float = _r(0.016, "kg", 0.001, 0.5, "armature mass, big valves")
    N_small: float = _r(600.0, "-", 10.0, 1e5, "coil turns, small valves")
    N_big: float = _r(910.0, "-", 10.0, 1e5, "coil turns, big valves")
    R_coil_small: float = _r(11.24, "Ohm", 0.1, 1000.0, "coil resistance, small valves")
    R_coil_big: float = _r(9.339, "Ohm", 0.1, 1000.0, "coil resistance, big valves")
    Rel: float = _r(1.2e7, "A/Vs", 1e5, 1e10, "magnetic reluctance at closed valve")
    alpha: float = _r(0.63, "-", 0.1, 1.0, "flow contraction coefficient")
    k: float = _r(30.0, "Ns/m", 0.0, 1e4, "armature damping")
    c1: float = _r(1e7, "N/m", 1e5, 1e10, "seat stiffness")
    c2: float = _r(1e7, "N/m", 1e5, 1e10, "stroke-limit stiffness")
    k1: float = _r(1e7, "Ns/m", 0.0, 1e9, "seat damping")
    k2: float = _r(1e7, "Ns/m", 0.0, 1e9, "stroke-limit damping")
    s_hsp: float = _r(1e4, "N/m", 0.0, 1e6, "helper spring rate")
    x_hsp0: float = _r(0.06, "m", -0.5, 0.5, "helper spring relaxed length offset")
    x_dsp0: float = _r(0.33e-3, "m", 0.0, 0.01, "disc spring idle stroke (informative)")
    A_pst: float = _r(0.0227, "m^2", 1e-4, 0.1, "piston area")
    V_d: float = _r(5.59e-4, "m^3", 1e-6, 0.01, "dead volume of the chamber")
    m_pst: float = _r(9.4, "kg", 0.01, 100.0, "piston mass")
    k_ht: float = _r(0.02, "W/m^2K", 0.0, 1000.0, "heat transfer coefficient")
    A_ht: float = _r(0.07, "m^2", 0.0, 10.0, "heat transfer area")
    k_pst: float = _r(2250.0, "Ns/m", 0.0, 1e6, "piston damping")
    mu_pst: float = _r(0.135, "-", 0.0, 1.0, "piston friction coefficient")
    x_pst_lim1: float = _r(-0.005, "m", -0.05, 0.05, "piston lower stop")
    x_pst_lim2: float = _r(0.030, "m", 0.0, 0.2, "piston upper stop")
    c_pst: float = _r(1e8, "N/m", 1e5, 1e10, "piston stop stiffness")
    k_pst_lim: float = _r(1e8, "Ns/m", 0.0, 1e10, "piston stop damping")
    u_fr: float = _r(1000.0, "s/m", 1.0, 1e6, "M1 friction sigmoid steepness")
    n_pol: float = _r(1.0, "-", 1.0, 1.67,
                      "M1/M2 chamber polytropic exponent: 1 isothermal (A2, the paper), kappa adiabatic")
    a0: float = _r(600.0, "N", -1e6, 1e6, "clutch characteristic F_l, constant")
    a1: float = _r(1.2e6, "N/m", -5e7, 5e7, "clutch characteristic F_l, linear")
    a2: float = _r(-9.75e7, "N/m^2", -1e9, 1e9, "clutch characteristic F_l, quadratic")
    a3: float = _r(3.15e9, "N/m^3", -5e10, 5e10, "clutch characteristic F_l, cubic")
    A_eff_sl: float | None = _r(None, "m^2", 1e-9, 1e-4, "M1/M2 lumped effective area sl (default alpha pi d^2/4)")
    A_eff_bl: float | None = _r(None, "m^2", 1e-9, 1e-4, "M1/M2 lumped effective area bl (default alpha pi d^2/4)")
    A_eff_se: float | None = _r(None, "m^2", 1e-9, 1e-4, "M1/M2 lumped effective area se (default alpha pi d^2/4)")
    A_eff_be: float | None = _r(None, "m^2", 1e-9, 1e-4, "M1/M2 lumped effective area be (default alpha pi d^2/4)")
    td_on_sl: float = _r(0.0, "s", 0.0, TD_MAX, "M1/M2 opening dead-time of valve sl (small load)")
    td_off_sl: float = _r(0.0, "s", 0.0, TD_MAX, "M1/M2 closing dead-time of valve sl (small load)")
    td_on_bl: float = _r(0.0, "s", 0.0, TD_MAX, "M1/M2 opening dead-time of valve bl (big load)")
    td_off_bl: float = _r(0.0, "s", 0.0, TD_MAX, "M1/M2 closing dead-time of valve bl (big load)")
    td_on_se: float = _r(0.0, "s", 0.0, TD_MAX, "M1/M2 opening dead-time of valve se (small exhaust)")
    td_off_se: float = _r(0.0, "s", 0.0, TD_MAX, "M1/M2 closing dead-time of valve se (small exhaust)")
    td_on_be: float = _r(0.0, "s", 0.0, TD_MAX, "M1/M2 opening dead-time of valve be (big exhaust)")
    td_off_be: float = _r(0.0, "s", 0.0, TD_MAX, "M1/M2 closing dead-time of valve be (big exhaust)")
    valve_coils: float = _r(0.0, "-", 0.0, 1.0,
                            "M1/M2 valves: 0 ideal (A1, the paper), 1 opened and shut by M0's coil law")

    def __post_init__(self) -> None:
        validate_settings(self)
        for size in ("small", "big"):
            x_lim2 = getattr(self, f"x_lim2_{size}")
            if x_lim2 <= self.x_lim1:
                raise ParameterError(
                    f"x_lim2_{size}={x_lim2!r} [m]: the stroke limit must lie above the seat x_lim1={self.x_lim1!r}"
                )
        if self.valve_coils not in (0.0, 1.0):
            raise ParameterError(f"valve_coils={self.valve_coils!r}: must be 0 (ideal valves) or 1 (coil law)")
        if self.x_pst_lim2 <= self.x_pst_lim1:
            raise ParameterError(
                f"x_pst_lim2={self.x_pst_lim2!r} [m]: the upper piston stop must lie above"
                f" x_pst_lim1={self.x_pst_lim1!r}"
            )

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


T = TypeVar("T", Parameters, Disturbances)


def symbols(cls: type[Parameters] | type[Disturbances]) -> tuple[str, ...]:
    """Names (EPC_MODEL.md symbols) of all fields of ``cls``."""
    return tuple(f.name for f in dataclasses.fields(cls))


def _check_names(overrides: Mapping[Any, Any]) -> None:
    bad = [k for k in overrides if not isinstance(k, str)]
    if bad:
        raise ParameterError(f"parameter names must be symbols (strings), got {reprlib.repr(bad[0])}")


def replace(obj: T, overrides: Mapping[str, Any]) -> T:
    """A copy of ``obj`` with ``overrides`` (symbol -> value) applied and validated."""
    _check_names(overrides)
    return build(type(obj), overrides, obj, noun=f"{type(obj).__name__[:-1].lower()} name")


def split_overrides(
    overrides: Mapping[str, Any],
    parameters: Parameters | None = None,
    disturbances: Disturbances | None = None,
) -> tuple[Parameters, Disturbances]:
    """Apply mixed overrides (disturbance or parameter symbols) to the defaults."""
    p_names, d_names = set(symbols(Parameters)), set(symbols(Disturbances))
    _check_names(overrides)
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


PARAMETER_FILE_BYTES = 2**20
"""Size limit of a parameter file [bytes]."""


def load_parameter_file(path: str | Path) -> dict[str, float]:
    """Overrides (symbol -> value) from a YAML file, e.g. calibrated parameters.

    Format: a mapping of EPC_MODEL.md symbols to numbers, either at the top level or under
    ``parameters:`` (and ``disturbances:``); other top-level keys (``meta:`` ...) are ignored
    when the sections are used. Unknown symbols are refused.
    """
    try:
        doc = yaml.safe_load(read_text(path, max_bytes=PARAMETER_FILE_BYTES))
    except TableError as exc:
        raise ParameterError(str(exc)) from None
    except yaml.YAMLError as exc:
        raise ParameterError(f"{path}: not YAML ({' '.join(str(exc).split())})") from None
    if not isinstance(doc, dict):
        raise ParameterError(f"{path}: expected a mapping of parameter symbols to values")
    if "parameters" in doc or "disturbances" in doc:
        sections = [doc.get("parameters") or {}, doc.get("disturbances") or {}]
        if not all(isinstance(sec, dict) for sec in sections):
            raise ParameterError(f"{path}: parameters: and disturbances: must be mappings of symbols to values")
        doc = {**sections[0], **sections[1]}
    split_overrides(doc)  # validates names and values
    return {str(k): float(v) for k, v in doc.items()}


def save_parameter_file(path: str | Path, overrides: Mapping[str, float],
                        meta: Mapping[str, Any] | None = None) -> None:
    """Write overrides as a YAML file :func:`load_parameter_file` reads (atomically)."""
    split_overrides(overrides)
    doc: dict[str, Any] = {"parameters": {k: float(v) for k, v in overrides.items()}}
    if meta:
        doc["meta"] = dict(meta)
    with atomic_text(path) as fh:
        fh.write(yaml.safe_dump(doc, sort_keys=False))
