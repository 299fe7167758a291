"""Model-based residuals of the ECU: the chamber's mass balance from the controller's observer,
against M1's valve flows under the duty cycles commanded. numpy and numba, no ROS.

Per law update k the controller's state gives p_hat, x_hat (observer estimates at t_k). Over
[t_(k-1), t_k] the chamber gained, by M2's isothermal chamber (n_pol = 1: the air mass
p V / (R T_amb); else its polytropic increment),

    dm = (V dp / n_pol + p dV) / (R T_amb)            (p, V: the interval's means)

while M1's valves (eq. 42-43) under the duty u commanded at t_(k-1) pass
``sum_j theta_j u_j A_j xi_j(p) dt``, xi the orifice flow per unit area from the supply
(load valves) or to ambient (exhaust valves). A Kalman filter estimates the five factors

    theta = (theta_sl, theta_bl, theta_se, theta_be, theta_path)

of ``dm = phi . theta``: the valves' flow efficiencies (1 nominal: 0 stuck closed, between:
clogged, negative on the load side: the flow reversed, a supply lost) and a path the commands
do not open, in units of a small valve's area A_sl: ``theta_path > 0`` from the supply (a load
valve stuck open), ``< 0`` to ambient (a leak, an exhaust valve stuck open). Its regressor is
the orifice flow of the side its sign says (both are positive functions of p_ch alone, so two
separate path factors could not be told apart in a hold, where only they act). Each
factor is a random walk (``q`` per square root of a second); an unexcited factor keeps its
estimate while its variance grows (to 1). The factors are not clipped to their physical signs:
a projected Kalman update with correlated variances drifts along the directions it cannot see.
"""

from __future__ import annotations

import math

import numpy as np

from ..models.parameters import VALVES, Disturbances, Parameters
from ._kernels import P_MAX, flow_update, model_constants

FACTORS = (*VALVES, "path")
"""The estimated factors, in the order of theta."""
NOMINAL_THETA = (1.0, 1.0, 1.0, 1.0, 0.0)


class FlowEstimator:
    """The mass-balance Kalman filter (module docstring) on the model ``p``, ``d``; its update is compiled
    (:func:`~epc_ros.ecu._kernels.flow_update`).

    ``q`` [1/sqrt(s)]: random-walk intensity of each factor; ``r_mass`` [kg]: std of one
    interval's mass balance error.
    """

    def __init__(self, p: Parameters, d: Disturbances, q: float, r_mass: float) -> None:
        self.set_model(p, d)
        self.q = q * q
        self.r = r_mass ** 2
        self.reset()

    def set_model(self, p: Parameters, d: Disturbances) -> None:
        """The controller's model of the plant (its valve areas and disturbances)."""
        self.model = model_constants(p, d)

    def reset(self) -> None:
        """Nominal factors, variances at their bound; the next update starts a new interval."""
        self.theta = np.array(NOMINAL_THETA)
        self.P = np.eye(len(FACTORS)) * P_MAX
        self._last = np.full(7, math.nan)  # the interval's start: t [s], p_ch [Pa], x_pst [m], duty sl..be
        self.residual = 0.0
        """The last interval's mass balance error with the nominal factors [kg/s]."""
        self.jumps = 0
        """Intervals whose innovation exceeded JUMP variances (each reopened every factor)."""
        self.phi = np.zeros(len(FACTORS))
        """The last interval's regressors [kg]."""

    def skip(self, t: float, p_ch: float, x_pst: float, duty: tuple[float, ...]) -> None:
        """No estimate from the interval ending at ``t`` [s] (a sensor did not move: frozen or at rest); the next
        one starts here."""
        self._last[:] = (t, p_ch, x_pst, *duty)

    def update(self, t: float, p_ch: float, x_pst: float, duty: tuple[float, ...]) -> None:
        """The estimate at ``t`` [s] at ``p_ch`` [Pa], ``x_pst`` [m]; ``duty`` (sl, bl, se, be) acts from ``t`` on."""
        status, residual = flow_update(self.theta, self.P, self.phi, self._last, self.model, t, p_ch, x_pst,
                                       duty[0], duty[1], duty[2], duty[3], self.q, self.r)
        if status:
            self.residual = residual
            self.jumps += status == 2
