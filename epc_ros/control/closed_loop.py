"""Offline closed loop: controller + any plant model, sample-and-hold, no ROS."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from ..models.base import Model
from ..simulation import Stepper
from .controller import PositionController


@dataclass(frozen=True)
class ClosedLoopResult:
    """Samples at the controller's instants t [s].

    x_set: set-point [m]; x_r: filtered reference [m]; p_ch [Pa], x_pst [m]: plant outputs
    (true, before noise); v_pst [m/s] true; v_hat [m/s], F_d_hat [N]: estimates; sigma_v
    [kg/s]: clipped demand; duty (n, 4): duty cycles held after each sample.
    """

    t: np.ndarray
    x_set: np.ndarray
    x_r: np.ndarray
    p_ch: np.ndarray
    x_pst: np.ndarray
    v_pst: np.ndarray
    v_hat: np.ndarray
    F_d_hat: np.ndarray
    sigma_v: np.ndarray
    duty: np.ndarray
    model: str
    wall_time: float = float("nan")
    info: dict[str, float] = field(default_factory=dict)


def _v_index(model: Model) -> int:
    return model.state_names.index("v_pst")


def run_closed_loop(
    model: Model,
    controller: PositionController,
    x_ref_profile: Callable[[float], float],
    t_end: float,
    dt: float = 1e-3,
    *,
    x0: np.ndarray | None = None,
    noise_p: float = 0.0,
    noise_x: float = 0.0,
    jitter: float = 0.0,
    seed: int = 0,
    reset_controller: bool = True,
) -> ClosedLoopResult:
    """Close the loop over [0, t_end]: measure, update the controller, hold its duty for dt.

    ``noise_p`` [Pa], ``noise_x`` [m]: standard deviations of white measurement noise;
    ``jitter`` [s]: uniform random deviation of each sample instant (0 < jitter < dt/2).
    ``reset_controller=False`` keeps a controller that the caller has already reset (tests).
    """
    rng = np.random.default_rng(seed)
    stepper = Stepper(model, x0)
    n = int(np.floor(t_end / dt + 1e-9)) + 1
    t_nom = np.arange(n) * dt
    ts = t_nom + (rng.uniform(-jitter, jitter, n) if jitter > 0 else 0.0)
    ts[0] = 0.0
    out = {k: np.empty(n) for k in ("x_set", "x_r", "p_ch", "x_pst", "v_pst", "v_hat", "F_d_hat", "sigma_v")}
    duty = np.empty((n, 4))
    iv = _v_index(model)
    start = time.perf_counter()
    for k in range(n):
        if k:
            stepper.advance_to(ts[k], duty[k - 1])
        p_ch, x_pst = model.outputs(stepper.x)
        pm = p_ch + (noise_p * rng.standard_normal() if noise_p else 0.0)
        xm = x_pst + (noise_x * rng.standard_normal() if noise_x else 0.0)
        x_set = float(x_ref_profile(ts[k]))
        if k == 0 and reset_controller:
            controller.reset(ts[0], pm, xm)
        duty[k] = controller.update(ts[k], pm, xm, x_set)
        s = controller.last
        out["x_set"][k], out["x_r"][k] = x_set, s.x_r[0]
        out["p_ch"][k], out["x_pst"][k], out["v_pst"][k] = p_ch, x_pst, stepper.x[iv]
        out["v_hat"][k], out["F_d_hat"][k], out["sigma_v"][k] = s.v_hat, s.F_d_hat, s.sigma_v
    return ClosedLoopResult(t=ts, duty=duty, model=model.name, wall_time=time.perf_counter() - start, **out)


@dataclass(frozen=True)
class Figures:
    """Closed-loop figures: errors against the filtered reference x_r and the set-point [m]."""

    rms_error: float
    max_error: float
    rms_error_set: float
    switches: int

    def as_dict(self) -> dict[str, float]:
        return {"rms_error": self.rms_error, "max_error": self.max_error,
                "rms_error_set": self.rms_error_set, "switches": self.switches}


def switch_count(duty: np.ndarray) -> int:
    """Number of valve switchings: transitions of any valve between closed (0) and open (> 0)."""
    on = np.asarray(duty) > 0.0
    return int(np.count_nonzero(on[1:] != on[:-1]))


def figures(res: ClosedLoopResult, t_from: float = 0.0) -> Figures:
    """RMS and max |x_pst - x_r|, RMS |x_pst - x_set| and switch count from ``t_from`` [s] on."""
    m = res.t >= t_from
    e = res.x_pst[m] - res.x_r[m]
    es = res.x_pst[m] - res.x_set[m]
    return Figures(
        rms_error=float(np.sqrt(np.mean(e**2))),
        max_error=float(np.max(np.abs(e))),
        rms_error_set=float(np.sqrt(np.mean(es**2))),
        switches=switch_count(res.duty[m]),
    )


def settling_time(res: ClosedLoopResult, t_step: float, band: float) -> float:
    """Time [s] after ``t_step`` until x_pst stays within ``band`` [m] of the final set-point.

    ``inf`` if it never settles (or leaves the band again before the end).
    """
    m = res.t >= t_step
    t, x = res.t[m], res.x_pst[m]
    target = res.x_set[-1]
    outside = np.abs(x - target) > band
    if outside[-1]:
        return float("inf")
    if not outside.any():
        return 0.0
    k = int(np.nonzero(outside)[0][-1]) + 1
    return float(t[k] - t_step)
