"""The EPC models M0, M1, M2: numpy and numba-compiled scalar kernels, no ROS, no I/O."""

from __future__ import annotations

from .base import Model, Structure
from .faults import ModelFaults
from .m0 import M0
from .m1 import M1, sigma_v, valve_mass_flows
from .m2 import M2
from .parameters import VALVES, Disturbances, ParameterError, Parameters

MODELS: dict[str, type] = {"M0": M0, "M1": M1, "M2": M2}


def make_model(name: str, p: Parameters | None = None, d: Disturbances | None = None,
               faults: ModelFaults | None = None) -> Model:
    """Model ``name`` (M0, M1, M2) with parameters ``p``, disturbances ``d`` and the
    physical ``faults`` in effect (None: nominal)."""
    try:
        cls = MODELS[name]
    except KeyError:
        raise ParameterError(f"unknown model {name!r}: expected one of {', '.join(MODELS)}") from None
    return cls(p or Parameters(), d or Disturbances(), faults=faults)


__all__ = [
    "M0", "M1", "M2", "MODELS", "VALVES", "Disturbances", "Model", "ModelFaults", "ParameterError",
    "Parameters", "Structure", "make_model", "sigma_v", "valve_mass_flows",
]
