"""Model-based residuals of the ECU: the chamber's mass balance from the controller's observer,
against M1's valve flows under the duty cycles commanded. Pure Python and numpy, no ROS.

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

from ..models.clutch import chamber_volume
from ..models.orifice import signed_flow
from ..models.parameters import VALVES, Disturbances, Parameters

FACTORS = (*VALVES, "path")
EYE = np.eye(5)
"""The estimated factors, in the order of theta."""

NOMINAL_THETA = (1.0, 1.0, 1.0, 1.0, 0.0)
P_MAX = 1.0
"""Largest variance of a factor (an unexcited one stays unknown, not unbounded)."""
JUMP = 100.0
"""An innovation beyond JUMP of its variances (10 sigma) is an abrupt change, not a random walk:
the variances are reset to P_MAX before the update, so the data that follow decide which
factor changed (else the change goes to the factor the prior happened to trust least)."""


class FlowEstimator:
    """The mass-balance Kalman filter (module docstring) on the model ``p``, ``d``.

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
        self.p, self.d = p, d
        self.areas = tuple(p.A_eff(v) for v in VALVES)

    def reset(self) -> None:
        """Nominal factors, variances at their bound; the next update starts a new interval."""
        self.theta = np.array(NOMINAL_THETA)
        self.P = EYE * P_MAX
        self._last: tuple[float, float, float, tuple[float, ...]] | None = None
        self.residual = 0.0
        self.jumps = 0
        self.phi = np.zeros(5)
        """The last interval's regressors [kg]."""
        """Intervals whose innovation exceeded JUMP variances (each reopened every factor)."""
        """The last interval's mass balance error with the nominal factors [kg/s]."""

    def skip(self, t: float, p_ch: float, x_pst: float, duty: tuple[float, ...]) -> None:
        """No estimate from the interval ending at ``t`` [s] (a sensor did not move: frozen or at rest); the next
        one starts here."""
        self._last = (t, p_ch, x_pst, tuple(duty))

    def regressors(self, p_ch: float, duty: tuple[float, ...], dt: float) -> np.ndarray:
        """phi [kg] of the interval: each factor's mass at p_ch [Pa] under ``duty`` for ``dt`` [s]."""
        p, d = self.p, self.d
        T = d.T_amb
        load = signed_flow(1.0, d.p_sup, T, p_ch, T, p.kappa, p.R) * dt
        exhaust = -signed_flow(1.0, p_ch, T, d.p_amb, T, p.kappa, p.R) * dt
        a = self.areas
        path = a[0] * (load if self.theta[4] >= 0.0 else -exhaust)
        return np.array((duty[0] * a[0] * load, duty[1] * a[1] * load, duty[2] * a[2] * exhaust,
                         duty[3] * a[3] * exhaust, path))

    def update(self, t: float, p_ch: float, x_pst: float, duty: tuple[float, ...]) -> None:
        """The estimate at ``t`` [s] at ``p_ch`` [Pa], ``x_pst`` [m]; ``duty`` (sl, bl, se, be) acts from ``t`` on."""
        if not (math.isfinite(p_ch) and math.isfinite(x_pst)):
            return
        last, self._last = self._last, (t, p_ch, x_pst, tuple(duty))
        if last is None or t <= last[0]:
            return
        t0, p0, x0, u = last
        dt = t - t0
        p, d = self.p, self.d
        V0, V1 = chamber_volume(x0, p.V_d, p.A_pst), chamber_volume(x_pst, p.V_d, p.A_pst)
        p_mid = 0.5 * (p0 + p_ch)
        dm = (0.5 * (V0 + V1) * (p_ch - p0) / p.n_pol + p_mid * (V1 - V0)) / (p.R * d.T_amb)
        phi = self.regressors(p_mid, u, dt)
        self.phi = phi
        self.residual = (dm - float(phi[:4].sum())) / dt
        P = self.P + EYE * (self.q * dt)
        e = dm - float(phi @ self.theta)
        Pphi = P @ phi
        s = float(phi @ Pphi) + self.r
        if e * e > JUMP * s:
            P = EYE * P_MAX  # a change no random walk explains (a fault's onset): every factor open again
            self.jumps += 1
            Pphi = P @ phi
            s = float(phi @ Pphi) + self.r
        k = Pphi / s
        self.theta = self.theta + k * e
        P = P - np.outer(k, Pphi)
        P = 0.5 * (P + P.T)
        diag = P.diagonal()
        if diag.max() > P_MAX:
            scale = np.sqrt(np.minimum(1.0, P_MAX / np.maximum(diag, 1e-300)))
            P = P * np.outer(scale, scale)
        self.P = P

    def sigmas(self) -> np.ndarray:
        """Standard deviations of the factors' estimates."""
        return np.sqrt(np.maximum(self.P.diagonal(), 0.0))

    def side_efficiency(self, side: int) -> tuple[float, float] | None:
        """(net flow as a share of the nominal, its std) of the last interval's commanded valves of one side
        (0: load, 2: exhaust), None if none of them was commanded. Well determined when the valves always
        open together (their split is not): ``phi . theta`` is what the data fix."""
        phi = self.phi
        nominal = float(phi[side] + phi[side + 1])
        if nominal == 0.0 or phi[2 - side] + phi[3 - side] != 0.0:
            return None
        return float(phi @ self.theta) / nominal, math.sqrt(max(float(phi @ self.P @ phi), 0.0)) / abs(nominal)

    def lost_supply_factor(self, p_ch: float) -> float:
        """The load valves' flow factor [-] with the supply vented to p_amb at ``p_ch`` [Pa]: their flow
        reversed, chamber to ambient, over the nominal supply's (0 at p_ch = p_amb)."""
        p, d = self.p, self.d
        T = d.T_amb
        load = signed_flow(1.0, d.p_sup, T, p_ch, T, p.kappa, p.R)
        return -signed_flow(1.0, p_ch, T, d.p_amb, T, p.kappa, p.R) / load if load > 0.0 else -math.inf
