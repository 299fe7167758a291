"""What every EPC model exposes to the solver, the simulation layer and the size index."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ._jit import copy_into, kernel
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


# ---------------------------------------------------------------------- the kernel contract
@kernel
def no_mode(x, u, P, q) -> None:
    """mode kernel of a smooth model: no discrete mode (``q`` is empty)."""


@kernel
def no_guards(x, u, q, P, g) -> None:
    """guards kernel of a smooth model: no guards (``g`` is empty)."""


@kernel
def keep_state(x, u, q, P, out) -> None:
    """reset kernel of a smooth model: out = x (never called: nothing switches)."""
    copy_into(out, x)


@dataclass(frozen=True)
class Kernels:
    """What a model gives the compiled solver: its family of numba kernels (scipy's
    ``OdeSolver`` takes ``fun`` and ``jac`` the same way), all on the model's constants
    array ``P`` and an int mode array ``q`` of ``n_mode`` entries, writing into their last
    argument:

    - ``rhs(x, u, q, P, out)``: dx/dt for the frozen mode q;
    - ``jac(x, u, q, P, J)``: d rhs / dx;
    - ``mode(x, u, P, q)``: the discrete mode at (x, u);
    - ``guards(x, u, q, P, g)``: guard values for the frozen mode (``len(guard_tol)``);
    - ``reset(x, u, q, P, out)``: the state snapped onto a located switching surface.

    ``name`` keys the solver compiled for the family
    (:func:`epc_ros.simulation.rosenbrock.solver_for`): one name, one set of kernels.
    A smooth model gives only rhs and jac.
    """

    name: str
    rhs: Callable[..., None]
    jac: Callable[..., None]
    mode: Callable[..., None] = no_mode
    guards: Callable[..., None] = no_guards
    reset: Callable[..., None] = keep_state
    n_mode: int = 0


class Model(Protocol):
    """A hybrid ODE ``dx/dt = rhs(x, u, mode)`` with inputs ``u`` (4 duty cycles) held.

    ``mode(x, u)`` gives the discrete mode; within one solver step the mode is frozen and
    ``rhs``/``jac`` use the frozen one. ``guards`` are continuous functions whose sign
    changes mark mode switches that must be located in time (tolerances ``guard_tol``);
    ``reset`` snaps the state onto the switching surface once a crossing is located.

    The compiled stepper does not call these methods: it calls the model's ``kernels``
    (the same functions the methods call) with the model's constants array ``P``.
    ``output_index`` gives the states that are the outputs. Valve dead-times
    (``dead_times``) and coils (``valve_coils``), where a model has them, act in the input
    stage in front of it (:func:`epc_ros.models.input_stage.input_stage`).
    """

    name: str
    state_names: tuple[str, ...]
    p: Parameters
    d: Disturbances
    atol: np.ndarray
    guard_tol: np.ndarray
    structure: Structure
    kernels: Kernels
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
