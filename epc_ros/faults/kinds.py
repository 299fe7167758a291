"""The fault kinds: targets, parameters (unit, range, default) and the models they act on.

One declarative table, :data:`KINDS`, from which scenario validation and the docs' tables
come. A parameter range given as ``SPAN`` scales with the target signal (p_ch: 1e6 Pa,
x_pst: 0.1 m, :data:`SIGNAL_SPAN`), so one sensor kind serves both signals.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..models.parameters import VALVES

SENSORS: tuple[str, ...] = ("p_ch", "x_pst")
"""The published signals a sensor fault can act on."""

SIGNAL_UNIT: dict[str, str] = {"p_ch": "Pa", "x_pst": "m"}
SIGNAL_SPAN: dict[str, float] = {"p_ch": 1e6, "x_pst": 0.1}
"""Largest magnitude [SI] of a bias, spike, noise std or resolution on each signal."""

SPAN = -1.0
"""Marker of a range bound that is +- the target signal's SIGNAL_SPAN."""

MODELS_ALL: tuple[str, ...] = ("M0", "M1", "M2")


@dataclass(frozen=True)
class Param:
    """A fault parameter: unit ('signal' = the target signal's), range [lo, hi] (SPAN: +- the
    signal's span; ``(lo, hi]`` with ``low_open``), default (None: required), doc."""

    unit: str
    lo: float
    hi: float
    default: float | None
    doc: str
    low_open: bool = False

    def bounds(self, target: str) -> tuple[float, float]:
        """[lo, hi] in SI for ``target``."""
        span = SIGNAL_SPAN.get(target, 1.0)
        lo = -span if self.lo == SPAN else self.lo
        hi = span if self.hi == SPAN else self.hi
        return lo, hi

    def unit_of(self, target: str) -> str:
        return SIGNAL_UNIT.get(target, "-") if self.unit == "signal" else self.unit


@dataclass(frozen=True)
class Kind:
    """A fault kind: the targets it accepts, its parameters, the models it acts on, what it does."""

    name: str
    targets: tuple[str, ...]
    params: dict[str, Param] = field(default_factory=dict)
    doc: str = ""
    models: tuple[str, ...] = MODELS_ALL
    physical: bool = True  # acts on the plant (else on a published signal)


def _sensor(name: str, doc: str, **params: Param) -> Kind:
    return Kind(name, SENSORS, params, doc, physical=False)


KINDS: dict[str, Kind] = {k.name: k for k in (
    Kind("stuck_closed", VALVES, {}, "the valve passes nothing, whatever its command or armature"),
    Kind("stuck_open", VALVES, {}, "the valve passes its full area, whatever its command or armature"),
    Kind("area_factor", VALVES, {"factor": Param("-", 0.0, 1.0, None, "flow area factor (clogging)")},
         "the valve's flow area times `factor`"),
    Kind("slow_armature", VALVES, {
        "extra_on": Param("s", 0.0, 0.1, 0.0, "extra opening delay"),
        "extra_off": Param("s", 0.0, 0.1, 0.0, "extra closing delay"),
    }, "each rising command edge acts `extra_on` later, each falling one `extra_off` later"),
    Kind("coil_open", VALVES, {}, "open coil circuit: no coil current, the valve closes on its spring"),
    Kind("leak", ("chamber",), {"area": Param("m^2", 0.0, 1e-4, None, "effective orifice area (contraction included)")},
         "an orifice from the chamber to ambient"),
    Kind("supply_pressure", ("supply",), {
        "p_sup": Param("Pa", 5e4, 2e6, None, "supply pressure reached, absolute"),
        "ramp": Param("s", 0.0, 3600.0, 0.0, "ramp time to it (0: a step)"),
    }, "the supply pressure steps (or ramps, a staircase on the step grid) to `p_sup`"),
    Kind("supply_lost", ("supply",), {}, "the supply line vented: p_sup = p_amb"),
    _sensor("bias", "published value + `bias`", bias=Param("signal", SPAN, SPAN, None, "offset")),
    _sensor("gain", "published value times `gain`", gain=Param("-", 0.0, 10.0, None, "gain")),
    _sensor("noise", "white Gaussian noise of std `std` (seeded)", std=Param("signal", 0.0, SPAN, None, "std")),
    _sensor("quantisation", "rounded to a multiple of `resolution`",
            resolution=Param("signal", 0.0, SPAN, None, "step", low_open=True)),
    _sensor("stuck", "frozen at the value published at its onset"),
    _sensor("dropout", "no message"),
    _sensor("spike", "+ `amplitude` for the fault's duration (default one step)",
            amplitude=Param("signal", SPAN, SPAN, None, "spike height")),
    _sensor("delay", "published `delay` late (whole steps)", delay=Param("s", 0.0, 1.0, None, "extra delay")),
)}
"""Every fault kind by name."""

VALVE_KINDS = tuple(k for k, v in KINDS.items() if v.targets == VALVES)
SENSOR_KINDS = tuple(k for k, v in KINDS.items() if not v.physical)
