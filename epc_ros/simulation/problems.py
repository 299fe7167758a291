"""Problems with known answers for the hybrid stepper (test/simulation/test_solver.py).

They run through the same compiled stepper as the EPC models, each with a kernel family of
its own (:class:`~epc_ros.models.base.Kernels`: ``LINEAR``, ``BALL``, ``RELAY``, compiled
into a solver of their own on first use; production code never imports this module), and
expose what :class:`~epc_ros.simulation.solver.Stepper` reads from a model (``name``,
``state_names``, ``kernels``, ``P``, ``atol``, ``guard_tol``, ``initial_state``, ``outputs``):

- :class:`Linear`: ``dx/dt = A x + b``, e.g. a stiff system whose exact solution is
  ``expm(A t)``;
- :class:`BouncingBall`: a guard with known crossing times (``h = 0`` at
  ``sqrt(2 h0 / g)``, ...) and a reset (``v -> -e v`` on the surface);
- :class:`Relay`: ``dx/dt = -sign(x) + a`` with ``|a| < 1``, whose switching surface
  attracts from both sides: a frozen-mode solver would chatter on it; with a stick mode
  (``x = 0`` held while ``|a| <= 1``) it stays. ``a`` is the first input, so a change of
  inputs breaks it loose (as M0's friction does at breakaway).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..models._jit import kernel
from ..models.base import Kernels


# ---------------------------------------------------------------------- linear
@kernel
def linear_rhs(x, u, q, P, out):
    """out = A x + b with P = [A (n*n, row-major), b (n)]."""
    n = x.size
    for i in range(n):
        s = P[n * n + i]
        for j in range(n):
            s += P[i * n + j] * x[j]
        out[i] = s


@kernel
def linear_jac(x, u, q, P, J):
    n = x.size
    for i in range(n):
        for j in range(n):
            J[i, j] = P[i * n + j]


LINEAR = Kernels("linear", rhs=linear_rhs, jac=linear_jac)


@dataclass(frozen=True)
class Linear:
    """``dx/dt = A x + b`` from ``x0``."""

    A: np.ndarray
    b: np.ndarray
    x0: np.ndarray
    atol_value: float = 1e-10
    name: str = "linear"
    kernels: Kernels = LINEAR

    def __post_init__(self) -> None:
        n = len(self.x0)
        object.__setattr__(self, "P", np.concatenate([np.asarray(self.A, float).ravel(), np.asarray(self.b, float)]))
        object.__setattr__(self, "state_names", tuple(f"x{i}" for i in range(n)))
        object.__setattr__(self, "atol", np.full(n, self.atol_value))
        object.__setattr__(self, "guard_tol", np.zeros(0))

    def initial_state(self) -> np.ndarray:
        return np.array(self.x0, dtype=float)

    def outputs(self, x: np.ndarray) -> tuple[float, float]:
        return float(x[0]), float(x[-1])


# ---------------------------------------------------------------------- bouncing ball
B_G, B_E = 0, 1  # P: gravity [m/s^2], restitution [-]
BELOW = 1  # mode q[0]: below the floor (else 0)


@kernel
def ball_mode(x, u, P, q):
    q[0] = BELOW if x[0] < 0.0 else 0


@kernel
def ball_rhs(x, u, q, P, out):
    out[0] = x[1]
    out[1] = -P[B_G]


@kernel
def ball_jac(x, u, q, P, J):
    J[0, 0], J[0, 1], J[1, 0], J[1, 1] = 0.0, 1.0, 0.0, 0.0


@kernel
def ball_guards(x, u, q, P, g):
    g[0] = x[0]


@kernel
def ball_reset(x, u, q, P, out):
    """On the floor: h = 0, v -> -e v."""
    out[0] = 0.0
    out[1] = -P[B_E] * x[1]


BALL = Kernels("ball", rhs=ball_rhs, jac=ball_jac, mode=ball_mode, guards=ball_guards, reset=ball_reset, n_mode=1)


@dataclass(frozen=True)
class BouncingBall:
    """State ``[h, v]``: free fall from ``h0``, bouncing with restitution ``e``."""

    h0: float = 1.0
    g: float = 9.81
    e: float = 0.5
    name: str = "ball"
    kernels: Kernels = BALL
    state_names: tuple[str, ...] = ("h", "v")
    atol: np.ndarray = field(default_factory=lambda: np.array([1e-9, 1e-9]))
    guard_tol: np.ndarray = field(default_factory=lambda: np.array([1e-9]))

    def __post_init__(self) -> None:
        object.__setattr__(self, "P", np.array([self.g, self.e]))

    def initial_state(self) -> np.ndarray:
        return np.array([self.h0, 0.0])

    def outputs(self, x: np.ndarray) -> tuple[float, float]:
        return float(x[0]), float(x[1])

    def impact_times(self, n: int) -> np.ndarray:
        """The first n impact times [s]: sqrt(2 h0/g), then flights of 2 v_k / g, v_k = e^k v_0."""
        v = np.sqrt(2.0 * self.g * self.h0)
        t = [v / self.g]
        for _ in range(n - 1):
            v *= self.e
            t.append(t[-1] + 2.0 * v / self.g)
        return np.array(t)


# ---------------------------------------------------------------------- relay with sticking
@kernel
def relay_mode(x, u, P, q):
    """+1 / -1 sliding toward 0 from above / below, 0 stuck at x = 0 while |a| <= 1."""
    if x[0] > 0.0:
        q[0] = 1
    elif x[0] < 0.0:
        q[0] = -1
    else:
        a = u[0]
        q[0] = 0 if abs(a) <= 1.0 else (1 if a > 0.0 else -1)  # breaks loose along a


@kernel
def relay_rhs(x, u, q, P, out):
    out[0] = 0.0 if q[0] == 0 else -q[0] + u[0]


@kernel
def relay_guards(x, u, q, P, g):
    g[0] = x[0] * q[0] if q[0] != 0 else 1.0 - abs(u[0])


@kernel
def relay_reset(x, u, q, P, out):
    """A located crossing of x = 0 ends exactly on it."""
    out[0] = 0.0 if q[0] != 0 and x[0] * q[0] <= 0.0 else x[0]


@kernel
def relay_jac(x, u, q, P, J):
    J[0, 0] = 0.0


RELAY = Kernels("relay", rhs=relay_rhs, jac=relay_jac, mode=relay_mode, guards=relay_guards, reset=relay_reset,
                n_mode=1)


@dataclass(frozen=True)
class Relay:
    """State ``[x]``: ``dx/dt = -sign(x) + a``, a = u[0], with a stick mode at x = 0."""

    x0: float = 1.0
    name: str = "relay"
    kernels: Kernels = RELAY
    state_names: tuple[str, ...] = ("x",)
    atol: np.ndarray = field(default_factory=lambda: np.array([1e-9]))
    guard_tol: np.ndarray = field(default_factory=lambda: np.array([1e-9]))
    P: np.ndarray = field(default_factory=lambda: np.zeros(1), repr=False)

    def initial_state(self) -> np.ndarray:
        return np.array([self.x0])

    def outputs(self, x: np.ndarray) -> tuple[float, float]:
        return float(x[0]), float(x[0])
