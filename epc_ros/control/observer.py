"""Observer of the piston motion on M2's mechanics, driven by the measured p_ch and x_pst.

Only p_ch and x_pst are measured. With p_ch known, M2's piston equation is linear in
``[x_pst, v_pst]`` apart from the known input ``a_known = ((p_ch - p_amb) A_pst - F_l1(x_pst)) / m_pst``.
The (extended-state Luenberger) observer adds a lumped force F_d = m_pst delta [N] that M2
lacks (friction, load-characteristic error) as a polynomial in time of order ``force_order``
(0: none, 1: constant, 2: ramp), state ``q = [x_hat, v_hat, delta_0, .., delta_{n-1}]``:

- ``x_hat' = v_hat + l1 (x_pst - x_hat)``
- ``v_hat' = a_known - k_pst/m_pst v_hat + delta_0 + l2 (x_pst - x_hat)``
- ``delta_j' = delta_{j+1} + l_{j+3} (x_pst - x_hat)`` (the last without delta_{j+1})

Gains place all estimation-error poles at ``-omega_obs``. delta gives the controller integral
action without an integrator on the tracking error; the ramp order removes the velocity bias
a pressure-proportional friction would cause. The observer needs no sigma_v, so valve
saturation cannot wind it up.
"""

from __future__ import annotations

import numpy as np

from ..models.m2 import M2Design
from ..models.parameters import Disturbances, Parameters
from .lti import ZohLti


def observer_gains(kappa: float, omega: float, force_order: int) -> np.ndarray:
    """Gains ``[l1, .., l_{n+2}]`` placing the error poles at ``(s + omega)^(n+2)``.

    The error's characteristic polynomial is
    ``s^(n+2) + (l1 + kappa) s^(n+1) + (kappa l1 + l2) s^n + l3 s^(n-1) + .. + l_{n+2}``.
    """
    c = np.poly(np.full(force_order + 2, -float(omega)))[1:]
    l = c.copy()
    l[0] = c[0] - kappa
    l[1] = c[1] - kappa * l[0]
    return l


class PistonObserver:
    """See the module docstring. ``omega`` [rad/s]; ``force_order`` in {0, 1, 2}."""

    def __init__(self, p: Parameters, d: Disturbances, omega: float, force_order: int = 2) -> None:
        self.p, self.d = p, d
        self._m2 = M2Design(p, d)
        self._m_pst = float(p.m_pst)
        kap = p.k_pst / p.m_pst
        n = 2 + int(force_order)
        self.gains = observer_gains(kap, omega, int(force_order))
        A = np.zeros((n, n))
        A[0, 1] = 1.0
        A[1, 1] = -kap
        for j in range(1, n - 1):
            A[j, j + 1] = 1.0
        A[:, 0] -= self.gains
        B = np.zeros((n, 2))
        B[:, 0] = self.gains
        B[1, 1] = 1.0
        self.A_obs = A
        self._lti = ZohLti(A, B, omega=float(omega))
        self.q = [0.0] * n  # Python floats: the hot path avoids tiny numpy arrays
        self._n = n

    def reset(self, x_pst: float, v_pst: float = 0.0) -> None:
        """Start at ``x_pst`` [m], ``v_pst`` [m/s], no lumped force."""
        self.q = [float(x_pst), float(v_pst)] + [0.0] * (self._n - 2)

    def a_known(self, p_ch: float, x_pst: float) -> float:
        """Known part of the piston acceleration [m/s^2] at measured p_ch, x_pst (M2's at v_pst = 0)."""
        return self._m2.piston_accel(p_ch, 0.0, x_pst)

    def advance(self, p_ch: float, x_pst: float, dt: float) -> None:
        """Advance by ``dt`` [s] with the measurements held (zero-order hold)."""
        self.q = self._lti.step(self.q, (x_pst, self.a_known(p_ch, x_pst)), dt)

    @property
    def x_pst(self) -> float:
        return self.q[0]

    @property
    def v_pst(self) -> float:
        return self.q[1]

    @property
    def F_d(self) -> float:
        """Estimated lumped force [N]."""
        return self._m_pst * self.q[2] if self._n > 2 else 0.0

    @property
    def dF_d(self) -> float:
        """Estimated rate of the lumped force [N/s] (0 below force_order 2)."""
        return self._m_pst * self.q[3] if self._n > 3 else 0.0


class PressureObserver:
    """Observer of p_ch on M2's chamber equation, driven by the applied sigma_v.

    State ``[p_hat, delta_p]`` [Pa, Pa/s]: ``p_hat' = (R T_amb sigma_v - p_ch A_pst v_pst) / V + delta_p
    + l1 (p_ch - p_hat)``, ``delta_p' = l2 (p_ch - p_hat)``; poles at ``(s + omega)^2``.
    delta_p is the pressure rate M2 does not explain (heating of the air, valve dynamics,
    supply pressure and flow-area errors); p_hat is the noise-filtered pressure.
    """

    def __init__(self, p: Parameters, d: Disturbances, omega: float) -> None:
        self.p, self.d = p, d
        self._m2 = M2Design(p, d)
        w = float(omega)
        l1, l2 = 2.0 * w, w * w
        self._lti = ZohLti(np.array([[-l1, 1.0], [-l2, 0.0]]), np.array([[l1, 1.0], [l2, 0.0]]), omega=w)
        self.q = [0.0, 0.0]

    def reset(self, p_ch: float) -> None:
        self.q = [float(p_ch), 0.0]

    def advance(self, p_ch: float, sigma_v: float, v_pst: float, x_pst: float, dt: float) -> None:
        """Advance by ``dt`` [s]: measured ``p_ch`` [Pa], applied ``sigma_v`` [kg/s], estimates."""
        u = self._m2.chamber_rate(self.q[0], v_pst, x_pst, sigma_v)
        self.q = self._lti.step(self.q, (p_ch, u), dt)

    @property
    def p_ch(self) -> float:
        return self.q[0]

    @property
    def delta_p(self) -> float:
        return self.q[1]
