"""Offline closed loop: controller + any plant model, sampled, with loop delay and jitter, no ROS."""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import SupportsFloat

import numpy as np

from ..ecu import EcuParams, EcuSupervisor, EcuTask
from ..ecu.task import CodeChange, CodeLog
from ..faults.engine import FaultEvent
from ..faults.plant import FaultedPlant
from ..faults.scenario import Command, Scenario
from ..models.base import Model
from ..models.clutch import chamber_volume
from ..models.m2 import load_pressure
from ..models.parameters import ParameterError
from ..simulation import Stepper
from .controller import PositionController
from .profiles import XRefProfile


@dataclass(frozen=True)
class ClosedLoopResult:
    """Samples k at the plant's sampling instants t [s] (``t_k = k dt``).

    x_set: set-point the controller was given [m]; x_r: its shaped reference [m]; p_ch [Pa],
    x_pst [m]: plant outputs at t_k (true, before noise); v_pst [m/s] true; v_hat [m/s], F_d_hat
    [N]: estimates; sigma_v [kg/s]: clipped demand; duty (n, 4): duty cycles computed from
    sample k. ``t_seen``: the controller's time stamp of sample k; ``t_apply``: when its duty
    cycles took effect at the plant (both equal t without delay and jitter). With a fault
    scenario: ``p_meas``, ``x_meas`` what the controller was given (the published values, a
    dropped sample holding the last one, before ``noise_p``/``noise_x``) and the fault ``events``.
    With the ECU: ``x_set`` is the set-point the law tracked (the last received, or the
    reaction's), ``codes`` the trouble codes' status changes, ``reacting`` per sample whether
    the output was the ECU's reaction (:attr:`~epc_ros.ecu.EcuTask.reacting`).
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
    t_seen: np.ndarray | None = None
    t_apply: np.ndarray | None = None
    p_meas: np.ndarray | None = None
    x_meas: np.ndarray | None = None
    events: tuple[FaultEvent, ...] = ()
    codes: tuple[CodeChange, ...] = ()
    reacting: np.ndarray | None = None


def _v_index(model: Model) -> int:
    return model.state_names.index("v_pst")


def loop_times(n: int, dt: float, delay: float, jitter: float, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """``(t, t_seen, t_apply)`` [s] of :func:`run_closed_loop`'s timing model for n samples.

    ``t_k = k dt``; ``t_seen_k = t_k + U[0, jitter]``; ``t_apply_k = max(t_apply_(k-1), t_seen_k,
    t_k + delay + U'[0, jitter])`` with independent draws (none without jitter).
    """
    t = np.arange(n) * dt
    seen: np.ndarray
    if jitter > 0.0:
        seen = t + rng.uniform(0.0, jitter, n)
        apply = np.maximum(t + delay + rng.uniform(0.0, jitter, n), seen)
    else:
        seen = t
        apply = t + delay if delay > 0.0 else t
    return t, seen, np.maximum.accumulate(apply)


def _check_timing(t_end: float, dt: float, delay: float, jitter: float) -> None:
    for name, value in (("t_end", t_end), ("dt", dt), ("delay", delay), ("jitter", jitter)):
        if not math.isfinite(value):
            raise ParameterError(f"{name}={value!r} [s]: must be finite")
    if not (dt > 0.0 and t_end >= 0.0):
        raise ParameterError(f"dt={dt!r}, t_end={t_end!r} [s]: need dt > 0 and t_end >= 0")
    if delay < 0.0:
        raise ParameterError(f"delay={delay!r} [s]: must be >= 0")
    if not 0.0 <= jitter < dt:
        raise ParameterError(f"jitter={jitter!r} [s]: must be >= 0 and < dt={dt!r}")


def run_closed_loop(
    model: Model,
    controller: PositionController,
    x_ref_profile: Callable[[float], SupportsFloat],
    t_end: float,
    dt: float = 1e-3,
    *,
    x0: np.ndarray | None = None,
    noise_p: float = 0.0,
    noise_x: float = 0.0,
    delay: float = 0.0,
    jitter: float = 0.0,
    seed: int = 0,
    reset_controller: bool = True,
    faults: Scenario | None = None,
    fault_commands: Sequence[Command] = (),
    ecu: EcuParams | None = None,
    setpoint_period: float = 0.01,
    setpoint_lost: Sequence[tuple[float, float]] = (),
) -> ClosedLoopResult:
    """Close the loop over [0, t_end] as the real-time loop does: sample, update, apply later.

    Timing model (``delay``, ``jitter`` [s], ``0 <= jitter < dt``):

    - the plant's outputs are sampled on its grid ``t_k = k dt`` (exactly ``k * dt``);
    - the controller sees sample k at ``s_k = t_k + U[0, jitter]`` (receipt latency) and uses
      s_k as its time stamp (and the set-point ``x_ref(s_k)``);
    - the duty cycles computed from sample k take effect at the plant at
      ``a_k = t_k + delay + U'[0, jitter]`` (U' another, independent draw), but never before
      s_k (a command cannot act before its sample is seen; relevant only for delay < jitter)
      nor before a_(k-1) (a later command never overtakes an earlier one; with jitter < dt
      this holds by construction). Until a_0 the valves are closed;
    - the plant is integrated exactly to each application instant and each sampling instant.

    ``delay = jitter = 0`` is the lockstep sample-and-hold loop: duty k acts over
    [t_k, t_(k+1)) (what the ROS nodes do in simulated time with lockstep). A controller with
    ``t_preview = T > 0`` is also given the set-point ahead, ``x_ref(s_k + T)``. ``noise_p`` [Pa],
    ``noise_x`` [m]: standard deviations of white measurement noise. ``reset_controller=False``
    keeps a controller that the caller has already reset (tests). Raises ParameterError for
    a non-finite or negative time, ``dt <= 0`` or ``jitter >= dt``.

    ``faults``: a fault scenario (:mod:`epc_ros.faults`) on the plant, stepped every ``dt``:
    at each t_k the triggers are evaluated on the true state, then the sample is published
    through the sensor stage (a dropped one: the controller keeps the last), and the plant is
    integrated on with the physical faults then in effect (as the plant node in lockstep);
    ``fault_commands`` are delivered at the first sample at or after their times.

    ``ecu``: the controller runs as the ECU does (:class:`~epc_ros.ecu.EcuTask`: monitors,
    trouble codes, reactions; the timeouts on the controller's time stamps s_k). The set-point
    arrives as the replay sends it: at a sample whose ``x_ref(s_k)`` differs from the last one
    sent, else every ``setpoint_period`` [s]; none while s_k lies in one of the ``setpoint_lost``
    intervals [start, end) [s]. A dropped sample (a fault) is no update: the ECU checks its
    timeouts and the valves keep the last duty cycles (or the override). Without codes and
    reactions the result equals the loop without ``ecu`` bit for bit.
    """
    _check_timing(t_end, dt, delay, jitter)
    _check_setpoints(setpoint_period, setpoint_lost)
    rng = np.random.default_rng(seed)
    plant = None if faults is None else FaultedPlant(model, faults, dt, x0, fault_commands)
    stepper = Stepper(model, x0) if plant is None else plant.stepper
    inputs = (lambda u: u) if plant is None else plant.inputs
    meas = np.empty((0 if plant is None else n_samples(t_end, dt), 2))
    events: list[FaultEvent] = []
    n = n_samples(t_end, dt)
    ts, seen, apply = loop_times(n, dt, delay, jitter, rng)
    out = {k: np.empty(n) for k in ("x_set", "x_r", "p_ch", "x_pst", "v_pst", "v_hat", "F_d_hat", "sigma_v")}
    duty = np.empty((n, 4))
    iv = _v_index(model)
    u_now = np.zeros(4)  # valves closed until the first command acts
    pending: deque[int] = deque()  # samples whose duty cycles have not acted yet
    t_preview = controller.params.t_preview  # the profile is known ahead: the controller gets x_ref(s_k + T)
    # the ECU is told the plant's operating point (supply pressure, temperature, voltage), as a vehicle's
    # sensors tell it; its valves are the controller's model
    supervisor = None if ecu is None else EcuSupervisor(ecu, p=controller.p, d=model.d)
    task = None if supervisor is None else EcuTask(controller, supervisor, started=not reset_controller)
    codes = None if task is None else CodeLog(task.supervisor.memory)
    reacting = np.zeros(n if task is not None else 0, dtype=bool)
    sent_t, sent_x = -math.inf, math.nan  # the last set-point sent to the ECU
    lost = np.zeros(n, dtype=bool)  # no set-point reaches the ECU at sample k
    for a, b in setpoint_lost:
        lost |= (seen >= a) & (seen < b)
    start = time.perf_counter()
    for k in range(n):
        while pending and apply[pending[0]] <= ts[k]:
            j = pending.popleft()
            _advance(stepper, apply[j], inputs(u_now))
            u_now = duty[j]
        if k:
            _advance(stepper, ts[k], inputs(u_now))
        p_ch, x_pst = model.outputs(stepper.x)
        pm, xm = p_ch, x_pst
        dropped = False
        if plant is not None:
            events += plant.begin_step(float(ts[k]))
            p_pub, x_pub = plant.publish()
            held = meas[k - 1] if k else (p_ch, x_pst)  # a dropped sample: the last one stays
            meas[k] = (held[0] if p_pub is None else p_pub, held[1] if x_pub is None else x_pub)
            pm, xm = float(meas[k, 0]), float(meas[k, 1])
            dropped = p_pub is None or x_pub is None
        pm += noise_p * rng.standard_normal() if noise_p else 0.0
        xm += noise_x * rng.standard_normal() if noise_x else 0.0
        s_k = float(seen[k])
        x_set = float(x_ref_profile(s_k))
        ahead = float(x_ref_profile(s_k + t_preview)) if t_preview > 0.0 else None
        if task is None:
            if k == 0 and reset_controller:
                controller.reset(s_k, pm, xm)
            duty[k] = controller.update(s_k, pm, xm, x_set) if ahead is None else \
                controller.update(s_k, pm, xm, x_set, ahead)
        else:
            if (x_set != sent_x or s_k - sent_t >= setpoint_period - 1e-9) and not lost[k]:
                task.setpoint(s_k, x_set)
                sent_t, sent_x = s_k, x_set
            if dropped:
                override = task.check(s_k)
                duty[k] = override if override is not None else duty[k - 1] if k else 0.0
            else:
                duty[k] = task.step(s_k, s_k, pm, xm, ahead)
            reacting[k] = task.reacting
            codes.poll(s_k)  # type: ignore[union-attr]
            x_set = x_set if task.x_ref is None else task.x_ref
        pending.append(k)
        s = controller.last
        out["x_set"][k], out["x_r"][k] = x_set, math.nan if s is None else s.x_r[0]
        out["p_ch"][k], out["x_pst"][k], out["v_pst"][k] = p_ch, x_pst, stepper.x[iv]
        if s is None:  # the ECU overrode the law from the first sample on
            out["v_hat"][k] = out["F_d_hat"][k] = out["sigma_v"][k] = math.nan
        else:
            out["v_hat"][k], out["F_d_hat"][k], out["sigma_v"][k] = s.v_hat, s.F_d_hat, s.sigma_v
    faulted = plant is not None
    return ClosedLoopResult(t=ts, duty=duty, model=model.name, wall_time=time.perf_counter() - start,
                            info={"delay": float(delay), "jitter": float(jitter)},
                            t_seen=seen, t_apply=apply, p_meas=meas[:, 0] if faulted else None,
                            x_meas=meas[:, 1] if faulted else None, events=tuple(events),
                            codes=() if codes is None else tuple(codes.changes),
                            reacting=reacting if task is not None else None, **out)


def _check_setpoints(period: float, lost: Sequence[tuple[float, float]]) -> None:
    if not (math.isfinite(period) and period > 0.0):
        raise ParameterError(f"setpoint_period={period!r} [s]: must be > 0")
    for a, b in lost:
        if not (math.isfinite(a) and a < b):
            raise ParameterError(f"setpoint_lost ({a!r}, {b!r}) [s]: need a finite start before the end")


def n_samples(t_end: float, dt: float) -> int:
    """Number of samples ``t_k = k dt`` in [0, t_end]."""
    return int(np.floor(t_end / dt + 1e-9)) + 1


def _advance(stepper: Stepper, t: float, u: np.ndarray) -> None:
    """Integrate to ``t`` unless the stepper is there already (to within 1e-12 relative:
    ``t_k + delay`` and ``t_(k+m)`` may differ by rounding only)."""
    if t - stepper.t > 1e-12 * max(1.0, abs(t)):
        stepper.advance_to(t, u)


@dataclass(frozen=True)
class Figures:
    """Closed-loop figures: errors against the shaped reference x_r and the set-point [m]."""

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


_FULL_LOAD, _CLOSED, _FULL_EXHAUST = np.array([1.0, 1.0, 0.0, 0.0]), np.zeros(4), np.array([0.0, 0.0, 1.0, 1.0])


def speed_curves(model: Model, x_top: float = 0.016, dt: float = 1e-3) -> tuple[np.ndarray, ...]:
    """Open-loop speeds of ``model`` (from rest at 0): ``(x_up, v_up, x_down, v_down)`` [m, m/s].

    All load valves open until x_pst reaches ``x_top``; valves closed 0.1 s; all exhaust valves open
    until x_pst is back near 0. Speeds by central differences on the 1 ms samples, sorted by x.
    """
    st = Stepper(model)
    io = list(model.state_names).index("x_pst")
    t, xs = 0.0, [st.x[io]]
    while st.x[io] < x_top and t < 1.0:
        t += dt
        xs.append(st.advance_to(t, _FULL_LOAD)[io])
    x_up = np.array(xs)
    for _ in range(100):
        t += dt
        st.advance_to(t, _CLOSED)
    xs = [st.x[io]]
    while st.x[io] > 2e-4 and t < 4.0:
        t += dt
        xs.append(st.advance_to(t, _FULL_EXHAUST)[io])
    x_down = np.array(xs)
    v_up, v_down = np.gradient(x_up, dt), np.gradient(x_down, dt)
    iu, i_d = np.argsort(x_up), np.argsort(x_down)
    return x_up[iu], v_up[iu], x_down[i_d], v_down[i_d]


def rate_limited_bound(
    model: Model, profile: XRefProfile, t_end: float | None = None, dt: float = 1e-3
) -> tuple[np.ndarray, np.ndarray]:
    """``(t, y)`` [s, m]: the set-point ``profile`` through a rate limiter at the plant's open-loop
    full-valve speeds (:func:`speed_curves`) at y, on ``[0, t_end]`` (default ``profile.t_end``).

    What an actuator that always moves at full flow in the right direction, without delay, friction
    crossing or braking distance, would do: the neighbourhood of the best tracking, not a strict bound.
    """
    x_up, v_up, x_down, v_down = speed_curves(model)
    t_end = profile.t_end if t_end is None else float(t_end)
    t = np.arange(int(round(t_end / dt)) + 1) * dt
    r = np.asarray(profile(t), float)
    y = np.empty_like(r)
    y[0] = r[0]
    for k in range(1, t.size):
        v_hi = max(float(np.interp(y[k - 1], x_up, v_up)), 1e-4)
        v_lo = min(float(np.interp(y[k - 1], x_down, v_down)), -1e-4)
        y[k] = y[k - 1] + min(max(r[k] - y[k - 1], v_lo * dt), v_hi * dt)
    return t, y


def bound_rms(model: Model, profile: XRefProfile, t_end: float | None = None) -> float:
    """RMS [m] of :func:`rate_limited_bound` against the set-point itself (same grid as ``figures``)."""
    t, y = rate_limited_bound(model, profile, t_end)
    return float(np.sqrt(np.mean((y - profile(t)) ** 2)))


def hold_state(model: Model, x_pst: float) -> np.ndarray:
    """``model``'s state at rest at ``x_pst`` [m] with the valves closed and p_ch at M2's load pressure
    (:func:`~epc_ros.models.m2.load_pressure`: the middle of the friction band, where a hold without
    stick, M1's, must sit; the controller's hold pressure p* without trim); M0's chamber at T_amb."""
    p, d = model.p, model.d
    x = model.initial_state().copy()
    names = list(model.state_names)
    p_ch = load_pressure(p, d, x_pst)
    x[names.index("p_ch")], x[names.index("x_pst")], x[names.index("v_pst")] = p_ch, x_pst, 0.0
    if "m_ch" in names:
        x[names.index("m_ch")] = p_ch * chamber_volume(x_pst, p.V_d, p.A_pst) / (p.R * d.T_amb)
    return x


def profile_segments(r: np.ndarray, tol: float = 1e-9) -> list[tuple[int, int, int]]:
    """``(k_start, k_end, direction)`` of the moves of the sampled set-point ``r``: a segment starts at a
    sample from which r moves after having held still or moved the other way, and lasts until the
    next segment starts (or the end); direction +1 up, -1 down."""
    step = np.diff(r)
    direction = np.where(step > tol, 1, np.where(step < -tol, -1, 0))
    starts = [k for k in range(direction.size)
              if direction[k] != 0 and (k == 0 or direction[k - 1] != direction[k])]
    return [(k, starts[i + 1] if i + 1 < len(starts) else r.size - 1, int(direction[k]))
            for i, k in enumerate(starts)]


def causal_bound(
    model: Model, profile: XRefProfile, t_end: float | None = None, dt: float = 1e-3
) -> tuple[np.ndarray, np.ndarray]:
    """``(t, y)`` [s, m]: an estimate of the best x_pst any causal controller reaches on ``profile``.

    Per move of the set-point (:func:`profile_segments`: from the sample where it starts to move to the
    start of the next move), the plant starts at rest at the set-point there in its hold state
    (:func:`hold_state`: p_ch at the load pressure, the middle of the friction band) and gets all valves
    of the move's direction fully open from the move's first sample (a causal controller cannot know
    of the move earlier); ``y`` is that full-valve run ``x_full`` where it is behind the set-point and
    the set-point itself where not (``y = min(x_ref, x_full)`` going up, ``max`` going down). Before the
    first move y is the set-point.

    What it assumes, and so what it is: (1) no input moves the piston toward the set-point faster than
    all valves of that side open (monotone in the valve flow); (2) braking is free: the piston stops
    dead on the set-point once it gets there (a real stop costs braking distance, an overshoot, so
    leaving it out only lowers the figure); (3) each move starts from the hold state at the set-point,
    also when the previous move has not arrived (optimistic); (4) the controller's hold sits in the
    middle of the band, as the default one does (a hold nearer the band's edge in the coming move's
    direction crosses it faster: a controller can beat the estimate that way, at the price of creep
    or hunting at constant set-points). Under (1)-(3) it is a lower bound for a controller with such a
    hold; (4) makes it an estimate, not a bound for every causal controller. Unlike
    :func:`rate_limited_bound` it counts the friction-band crossing and the real fill and exhaust
    dynamics at the start of each move.
    """
    t_end = profile.t_end if t_end is None else float(t_end)
    t = np.arange(int(round(t_end / dt)) + 1) * dt
    r = np.asarray(profile(t), float)
    y = r.copy()
    io = list(model.state_names).index("x_pst")
    for k0, k1, direction in profile_segments(r):
        u = _FULL_LOAD if direction > 0 else _FULL_EXHAUST
        st = Stepper(model, hold_state(model, float(r[k0])))
        target = float(r[k1])
        x = float(r[k0])
        for k in range(k0 + 1, k1 + 1):
            if direction * (x - target) >= 0.0:
                break  # arrived at the move's end: no error from here on (assumption 2)
            x = float(st.advance_to(t[k] - t[k0], u)[io])
            y[k] = min(r[k], x) if direction > 0 else max(r[k], x)
    return t, y


def causal_bound_rms(model: Model, profile: XRefProfile, t_end: float | None = None) -> float:
    """RMS [m] of :func:`causal_bound` against the set-point (same grid as ``figures``)."""
    t, y = causal_bound(model, profile, t_end)
    return float(np.sqrt(np.mean((y - profile(t)) ** 2)))
