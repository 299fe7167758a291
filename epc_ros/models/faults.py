"""Physical faults as the model kernels see them: valve areas, a chamber leak, the supply.

:class:`ModelFaults` is the set of physical faults in effect at one time (the scenario
layer, :mod:`epc_ros.faults`, decides which are). A model built with ``faults=None`` or
``ModelFaults()`` is exactly the nominal model: every term below is the identity then
(a factor 1.0, a floor 0.0, no leak branch), so its results are bit-identical.

Per valve ``j`` (sl, bl, se, be) the flow area the equations use is
``A_j = max(f_j A_j_nominal, floor_j)``: ``f_j`` the area factor (clogging, 0 = stuck
closed), ``floor_j = f_j A_j_full`` for a stuck-open valve (open whatever its armature or
command), else 0. M0 applies it to the geometric area of eq. 25 (so its Jacobian too),
M1/M2 to the lumped area ``m_d A_eff`` of eq. 42-43. ``A_leak`` [m^2] is an effective
orifice area (contraction included) from the chamber to ambient, eq. 21-22 with the
chamber upstream. ``p_sup`` [Pa] replaces the supply pressure when not None (a supply
step, a ramp's present value, ``p_amb`` for a lost supply); unlike the disturbance it may
equal p_amb. ``td_on``/``td_off`` [s]: extra delays of each valve's command edges (slow
armature), added to M1/M2's dead-times; on M0 they delay its duty commands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .parameters import ParameterError

NOMINAL4: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class ModelFaults:
    """Physical faults in effect (see the module docstring); the defaults are nominal."""

    area_factor: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    stuck_open: tuple[bool, bool, bool, bool] = (False, False, False, False)
    td_on: tuple[float, float, float, float] = NOMINAL4
    td_off: tuple[float, float, float, float] = NOMINAL4
    A_leak: float = 0.0
    p_sup: float | None = None

    def __post_init__(self) -> None:
        for name in ("area_factor", "stuck_open", "td_on", "td_off"):
            if len(getattr(self, name)) != 4:
                raise ParameterError(f"{name}: expected 4 values (sl, bl, se, be)")
        if not all(math.isfinite(f) and 0.0 <= f <= 1.0 for f in self.area_factor):
            raise ParameterError(f"area_factor={self.area_factor!r}: each must lie in [0, 1]")
        if not all(math.isfinite(t) and t >= 0.0 for t in self.td_on + self.td_off):
            raise ParameterError("td_on, td_off: extra valve delays must be finite and >= 0 s")
        if not (math.isfinite(self.A_leak) and self.A_leak >= 0.0):
            raise ParameterError(f"A_leak={self.A_leak!r} [m^2]: must be finite and >= 0")
        if self.p_sup is not None and not (math.isfinite(self.p_sup) and self.p_sup > 0.0):
            raise ParameterError(f"p_sup={self.p_sup!r} [Pa]: must be finite and > 0")

    @property
    def nominal(self) -> bool:
        """True when no fault is in effect."""
        return self == NOMINAL

    def floors(self, full: tuple[float, ...]) -> list[float]:
        """Per valve area floor [m^2] for full areas ``full``: ``f A_full`` if stuck open, else 0."""
        return [f * a if s else 0.0 for f, a, s in zip(self.area_factor, full, self.stuck_open)]

    def add_delays(self, td: tuple[tuple[float, ...], tuple[float, ...]] | None
                   ) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
        """Dead-times (td_on, td_off) per valve [s] with the extra delays added (None if all 0)."""
        on, off = td if td is not None else (NOMINAL4, NOMINAL4)
        on = tuple(a + b for a, b in zip(on, self.td_on))
        off = tuple(a + b for a, b in zip(off, self.td_off))
        return None if not any(on) and not any(off) else (on, off)


NOMINAL = ModelFaults()
"""No physical fault."""
