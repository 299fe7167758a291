"""What every EPC model exposes to the solver, the simulation layer and the size index."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .parameters import Disturbances, Parameters

Mode = tuple[int, ...]
"""Discrete (hybrid) mode of a model; empty for smooth models."""


@dataclass(frozen=True)
class Structure:
    """Structural description of a model, from which the size index (eq. 35) is counted.

    balance_volumes: names of the mass/energy/momentum balance volumes.
    control_inputs: names of the control inputs.
    disturbances: names of the disturbance inputs.
    parameters: names (Parameters symbols) the equations use.
    hybrid_terms: names of the terms switching between modes.
    relative_degree: relative degree of the performance output h = x_pst.
    """

    balance_volumes: tuple[str, ...]
    control_inputs: tuple[str, ...]
    disturbances: tuple[str, ...]
    parameters: tuple[str, ...]
    hybrid_terms: tuple[str, ...]
    relative_degree: int


class Model(Protocol):
    """A hybrid ODE ``dx/dt = rhs(x, u, mode)`` with inputs ``u`` (4 duty cycles) held.

    ``mode(x, u)`` gives the discrete mode; within one solver step the mode is frozen and
    ``rhs``/``jac`` use the frozen one. ``guards`` are continuous functions whose sign
    changes mark mode switches that must be located in time (tolerances ``guard_tol``);
    ``reset`` snaps the state onto the switching surface once a crossing is located.

    The compiled stepper does not call these methods: it calls the model's compiled
    kernels (the same functions the methods call), chosen by ``kind``, with the model's
    constants array ``P``. ``output_index`` gives the states that are the outputs.
    """

    name: str
    state_names: tuple[str, ...]
    p: Parameters
    d: Disturbances
    atol: np.ndarray
    guard_tol: np.ndarray
    structure: Structure
    kind: int
    P: np.ndarray
    output_index: tuple[int, int]

    def initial_state(self) -> np.ndarray: ...

    def mode(self, x: np.ndarray, u: np.ndarray) -> Mode: ...

    def rhs(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray: ...

    def jac(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray: ...

    def guards(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray: ...

    def reset(self, x: np.ndarray, u: np.ndarray, mode: Mode) -> np.ndarray: ...

    def outputs(self, x: np.ndarray) -> tuple[float, float]: ...

    def with_disturbances(self, d: Disturbances) -> Model: ...


def as_vector(a, n: int, name: str, dtype: type = float) -> np.ndarray:
    """``a`` as a fresh, writable, contiguous array of ``n`` values: the compiled kernels
    index without bounds checks, and one array type means one compiled signature."""
    v: np.ndarray = np.array(a, dtype=dtype)
    if v.shape != (n,):
        raise ValueError(f"{name}: expected {n} values, got shape {v.shape}")
    return v
