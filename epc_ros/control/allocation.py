"""Valve allocation: demanded sigma_v -> four duty cycles [m_d_sl, m_d_bl, m_d_se, m_d_be].

Inverts M1's ideal-valve flow model (eq. 42-43) at the current p_ch: a valve's mass flow is
proportional to its duty cycle, ``mdot = m_d A_eff xi(p_ch)``. Load valves serve
``sigma_v > 0``, exhaust valves ``sigma_v < 0``, never both; the small valve serves the
fine flows, the big one joins at full small-valve flow. A demand the valves cannot meet
gives full opening of that side.
"""

from __future__ import annotations

import math

import numpy as np

from ..models.parameters import VALVES, Disturbances, Parameters
from ._kernels import side_flows


def full_flows(p: Parameters, d: Disturbances, p_ch: float) -> tuple[float, float, float, float]:
    """Mass flows [kg/s] into the chamber of each valve fully open alone at p_ch (sl, bl, se, be).

    Load flows are >= 0 while p_ch < p_sup; exhaust flows (as flows into the chamber) <= 0
    while p_ch > p_amb.
    """
    return ValveFlows(p, d)(p_ch)


class ValveFlows:
    """:func:`full_flows` for the controller's hot path: the effective areas looked up once and
    one orifice evaluation per side (the flow is linear in the area), equal to rounding."""

    def __init__(self, p: Parameters, d: Disturbances) -> None:
        self.areas = tuple(p.A_eff(v) for v in VALVES)
        self._p_sup, self._p_amb, self._T = d.p_sup, d.p_amb, d.T_amb
        self._kappa, self._R = p.kappa, p.R
        self._last: tuple[float, tuple[float, float, float, float]] = (math.nan, (0.0, 0.0, 0.0, 0.0))

    def __call__(self, p_ch: float) -> tuple[float, float, float, float]:
        """Flows [kg/s] into the chamber of each valve fully open alone at ``p_ch`` (sl, bl, se, be);
        the last call's kept (the controller asks for the same p_ch more than once per sample)."""
        last = self._last
        if p_ch == last[0]:
            return last[1]
        load, exhaust = side_flows(p_ch, self._p_sup, self._p_amb, self._T, self._kappa, self._R)
        a = self.areas
        q = a[0] * load, a[1] * load, a[2] * exhaust, a[3] * exhaust
        self._last = (p_ch, q)
        return q


def allocate(p: Parameters, d: Disturbances, sigma_v: float, p_ch: float, deadband: float = 0.0) -> np.ndarray:
    """Duty cycles in [0, 1] realising ``sigma_v`` [kg/s] at ``p_ch`` [Pa] (see module doc).

    ``|sigma_v| <= deadband`` [kg/s] (or NaN) closes all valves.
    """
    return np.array(allocate_flows(full_flows(p, d, p_ch), sigma_v, deadband))


def allocate_flows(
    flows: tuple[float, float, float, float], sigma_v: float, deadband: float = 0.0, big_min: float = 0.0
) -> list[float]:
    """:func:`allocate` given the full flows ``(q_sl, q_bl, q_se, q_be)`` [kg/s] at p_ch (floats in and out).

    ``big_min`` in [0, 1): a big valve's duty below this stays 0 (the small valve alone, at full opening).
    """
    u = [0.0, 0.0, 0.0, 0.0]
    if not math.isfinite(sigma_v) or abs(sigma_v) <= deadband or sigma_v == 0.0:
        return u
    q_sl, q_bl, q_se, q_be = flows
    if sigma_v > 0.0:
        small, big, i = q_sl, q_bl, 0
        demand = sigma_v
    else:
        small, big, i = -q_se, -q_be, 2
        demand = -sigma_v
    if small <= 0.0 or big <= 0.0:
        return u  # no pressure difference to drive this side: nothing to open
    if demand <= small:
        u[i] = demand / small
    else:
        u[i] = 1.0
        share = min(1.0, (demand - small) / big)
        u[i + 1] = share if share >= big_min else 0.0
    return u


class Pwm:
    """On/off realisation of fractional duty cycles with period ``period`` [s].

    At the start of each period the demanded duty cycles are latched; valve j is then on
    (1) for the first ``duty_j * period`` of the period and off (0) for the rest. A period
    restarts early when the demand switches between the load and the exhaust side.
    """

    def __init__(self, period: float) -> None:
        self.period = float(period)
        self._t0 = -math.inf
        self._duty = np.zeros(4)

    def reset(self) -> None:
        self._t0 = -math.inf
        self._duty = np.zeros(4)

    def __call__(self, t: float, duty: np.ndarray) -> np.ndarray:
        side_changed = bool(np.any(duty[:2] > 0) and np.any(self._duty[2:] > 0)) or bool(
            np.any(duty[2:] > 0) and np.any(self._duty[:2] > 0)
        )
        if t - self._t0 >= self.period - 1e-9 or side_changed:
            self._t0 = t
            self._duty = np.array(duty, dtype=float)
        phase = t - self._t0
        return (phase < self._duty * self.period - 1e-9).astype(float)
