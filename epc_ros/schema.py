"""The one field schema of every configurable dataclass: model parameters and disturbances,
controller and ECU parameters, node configs.

A field is declared once, with :func:`spec` (``spec(default, unit, check, doc)``: physics,
control, ECU) or :func:`setting` (``setting(default, doc, unit=, lo=, hi=)``: node configs);
both give the same metadata: ``unit``, ``doc``, closed range ``bounds`` (numbers) or
``choices`` (strings), ``read_only`` and ``physical`` (its range is a physical one). From it
come validation (:func:`validate_settings`, called by each ``__post_init__``; cross-field
rules stay there), coercion of override values (:func:`build`), the ROS parameter
descriptors (``epc_ros.nodes.config.descriptor``) and the docs tables (:func:`table_row`).
No ROS, no numpy.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import reprlib
import sys
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

C = TypeVar("C", bound="DataclassInstance")


class ParameterError(ValueError):
    """A parameter, disturbance or config value that is unknown, of the wrong type or out of range."""


MAX = sys.float_info.max
TINY = math.ulp(0.0)
"""Smallest positive double: a closed range from it is "> 0"."""

SIGNS: dict[str, tuple[float, float]] = {
    "pos": (TINY, MAX), "nonneg": (0.0, MAX), "any": (-MAX, MAX), "count": (1, 128),
}
"""The sign words :func:`spec` takes as ``check``, as the closed ranges they stand for."""


def _field(default: Any, factory: Callable[[], Any] | None, meta: dict[str, Any]) -> Any:
    if factory is not None:
        return dataclasses.field(default_factory=factory, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def spec(default: Any, unit: str, check: str | tuple[Any, ...], doc: str, *, read_only: bool = False,
         physical: bool = False) -> Any:
    """A dataclass field with ``unit``, ``check`` (a sign word of :data:`SIGNS`, a closed range
    ``(lo, hi)`` or the allowed strings) and ``doc``; ``physical``: out-of-range values are
    refused as physically impossible. A ``None`` default (a derived value) also accepts None."""
    if isinstance(check, str):
        rng, choices = SIGNS[check], ()
    elif all(isinstance(c, str) for c in check):
        rng, choices = None, tuple(check)
    else:
        rng, choices = (check[0], check[1]), ()
    return _field(default, None, {"unit": unit, "doc": doc, "bounds": rng, "choices": choices,
                                  "read_only": read_only, "physical": physical})


def setting(default: Any = dataclasses.MISSING, doc: str = "", *, unit: str = "",
            lo: float | None = None, hi: float | None = None, choices: Sequence[str] = (),
            read_only: bool = True, factory: Callable[[], Any] | None = None) -> Any:
    """A field of a node's config dataclass: a ROS parameter of the same name, with its
    ``doc``, ``unit``, closed range ``[lo, hi]`` (numbers), allowed ``choices`` (strings, or the
    elements of a string list) and read-only flag."""
    return _field(default, factory, {"unit": unit, "doc": doc, "bounds": None if lo is None else (lo, hi),
                                     "choices": tuple(choices), "read_only": read_only, "physical": False})


def default_of(f: dataclasses.Field) -> Any:
    """The default value of a dataclass field."""
    factory: Callable[[], Any] = f.default_factory  # type: ignore[assignment]  # MISSING when a default is set
    return factory() if f.default is dataclasses.MISSING else f.default


def kind_of(f: dataclasses.Field) -> type:
    """The type a field holds: its default's (float for a None default)."""
    default = default_of(f)
    return float if default is None else type(default)


def field_of(cls: Any, name: str) -> dataclasses.Field:
    """Field ``name`` of dataclass ``cls``; ParameterError for a name that is none of its fields."""
    for f in dataclasses.fields(cls):
        if f.name == name:
            return f
    raise ParameterError(f"unknown field of {cls.__name__}: {name}")


def bounds(f: dataclasses.Field) -> tuple[float, float] | None:
    """Closed range [lo, hi] of a numeric field in its unit, or None (strings, lists, flags)."""
    return f.metadata["bounds"]


def interval(lo: float, hi: float, *, low_open: bool = False) -> str:
    """``[lo, hi]`` (``(lo, hi]`` with ``low_open``) as text; the ends standing for > 0 and
    finite as ``(0`` and ``inf)``."""
    left = "(-inf" if lo == -MAX else "(0" if lo == TINY else f"{'(' if low_open else '['}{lo:g}"
    return f"{left}, {'inf)' if hi == MAX else f'{hi:g}]'}"


def outside(value: float, lo: float, hi: float, *, low_open: bool = False) -> str | None:
    """None if ``value`` is finite and inside [lo, hi] (``(lo, hi]`` with ``low_open``), else
    that interval as text for a message, e.g. ``"(0, 1]"``."""
    inside = math.isfinite(value) and (value > lo if low_open else value >= lo) and value <= hi
    return None if inside else interval(lo, hi, low_open=low_open)


def _unit(f: dataclasses.Field) -> str:
    return f" [{f.metadata['unit']}]" if f.metadata["unit"] else ""


def refusal(f: dataclasses.Field, shown: str) -> str:
    """Why the value shown as ``shown`` is out of field ``f``'s range (one line)."""
    lo, hi = f.metadata["bounds"]
    if f.metadata["physical"]:
        unit = f.metadata["unit"]
        return f"{f.name}={shown} [{unit}] is outside its physical range [{lo:g}, {hi:g}] {unit}"
    must = {(TINY, MAX): "> 0", (0.0, MAX): ">= 0"}.get((lo, hi), f"in {interval(lo, hi)}")
    return f"{f.name}={shown}{_unit(f)} is refused: must be {must}"


def check_field(f: dataclasses.Field, value: Any) -> None:
    """Raise ParameterError naming the field unless ``value`` has its type (an int passes as a
    float) and lies in its range or choices; numbers must be finite."""
    meta, kind, shown = f.metadata, kind_of(f), reprlib.repr(value)
    if value is None and f.default is None:
        return
    if kind is tuple:
        if isinstance(value, str) or not isinstance(value, (tuple, list)) or not value:
            raise ParameterError(f"{f.name}: expected a non-empty list, got {shown}")
        if isinstance(default_of(f)[0], int):
            if any(isinstance(v, bool) or not isinstance(v, int) for v in value):
                raise ParameterError(f"{f.name}: expected a list of integers, got {reprlib.repr(list(value))}")
            return
        bad = [v for v in value if not isinstance(v, str) or (meta["choices"] and v not in meta["choices"])]
        if bad:
            raise ParameterError(f"{f.name}: {bad[0]!r} is not one of {', '.join(meta['choices'])}")
    elif kind is str:
        if not isinstance(value, str):
            raise ParameterError(f"{f.name}: expected a string, got {shown}")
        if meta["choices"] and value not in meta["choices"]:
            raise ParameterError(f"{f.name}={shown}: expected one of {', '.join(meta['choices'])}")
    elif kind is bool:
        if not isinstance(value, bool):
            raise ParameterError(f"{f.name}: expected true or false, got {shown}")
    else:
        number = (int, float) if kind is float else (int,)
        if isinstance(value, bool) or not isinstance(value, number):
            raise ParameterError(f"{f.name}: expected {'a number' if kind is float else 'an integer'}{_unit(f)},"
                                 f" got {shown}")
        if isinstance(value, float) and not math.isfinite(value):
            raise ParameterError(f"{f.name}: must be finite, got {shown}")
        rng = meta["bounds"]
        if rng is not None and not rng[0] <= value <= rng[1]:
            raise ParameterError(refusal(f, shown))


def validate_settings(obj: Any) -> None:
    """Check every field of ``obj`` (:func:`check_field`); call from a ``__post_init__``."""
    for f in dataclasses.fields(obj):
        check_field(f, getattr(obj, f.name))


def coerce(f: dataclasses.Field, value: Any) -> Any:
    """``value`` as field ``f``'s type where it converts without loss (a number or numeric
    text for a float field, an integral one for an int field, a list as a tuple); otherwise
    unchanged, for :func:`check_field` to name what is wrong."""
    kind = kind_of(f)
    if kind is int and isinstance(value, str):
        with contextlib.suppress(ValueError):
            return int(value)
    if kind in (float, int) and isinstance(value, (int, float, str)) and not isinstance(value, bool):
        try:
            number = float(value)
        except (ValueError, OverflowError):
            return value
        if kind is float:
            return number
        return int(number) if number.is_integer() and not isinstance(value, int) else value
    if kind is tuple and isinstance(value, list):
        return tuple(value)
    return value


def build(cls: type[C], overrides: Mapping[str, Any], base: C | None = None, *, noun: str = "parameter") -> C:
    """A validated ``cls`` with ``overrides`` (name -> value, coerced) over ``base`` (default:
    the defaults); a name that is no field is refused as an unknown ``noun``."""
    known = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(str(k) for k in overrides if k not in known)
    if unknown:
        raise ParameterError(f"unknown {noun}: {', '.join(unknown)}")
    values = {k: coerce(known[k], v) for k, v in overrides.items()}
    return dataclasses.replace(base, **values) if base is not None else cls(**values)


def _shown(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, str):
        return f"`{value}`" if value else '`""`'
    if isinstance(value, tuple):
        return f"`[{', '.join(str(v) for v in value)}]`"
    return "" if value is None else repr(value)


def table_row(f: dataclasses.Field) -> str:
    """The docs' table row of a field: ``| `name` | default | unit | range | set while running |``
    (the description column follows it in the docs)."""
    meta, default = f.metadata, default_of(f)
    rng = bounds(f)
    if meta["choices"]:
        some = "some of " if isinstance(default, tuple) else ""
        limits = some + ", ".join(f"`{c}`" for c in meta["choices"])
    elif rng is not None and kind_of(f) in (int, float):
        limits = interval(*rng)
    else:
        limits = ""
    unit = "" if meta["unit"] == "-" else meta["unit"]
    return f"| `{f.name}` | {_shown(default)} | {unit} | {limits} | {'no' if meta['read_only'] else 'yes'} |"
