"""Compiled kernels of the ECU's per-sample path (numba, see :mod:`epc_ros.models._jit`): counter
debouncing, what the commanded valves must move, the mass-balance Kalman update and the flow
monitors' verdicts. Each function's ``.py_func`` is its readable reference.

The kernels do not change a trouble code: they return the reports (:class:`~epc_ros.ecu.dtc.Report`
values by code index, 0 none) that change one, and :meth:`~epc_ros.ecu.dtc.EventMemory.apply` applies
those. A report that changes nothing (a PREPASSED on a code qualified passed: nearly all of them) so
costs no Python.
"""

from __future__ import annotations

import math

import numpy as np

from ..models._jit import kernel
from ..models.clutch import chamber_volume, friction_bound, merged_load
from ..models.orifice import signed_flow
from ..models.parameters import VALVES, Disturbances, Parameters

FDC_MAX, FDC_MIN = 127, -128
NONE, PREFAILED, PREPASSED, FAILED, PASSED = 0, 1, 2, 3, 4
"""Report values (:class:`~epc_ros.ecu.dtc.Report`), 0: no report."""

P_MAX = 1.0
"""Largest variance of a flow factor (an unexcited one stays unknown, not unbounded)."""
JUMP = 100.0
"""An innovation beyond JUMP of its variances (10 sigma) is an abrupt change, not a random walk:
the variances are reset to P_MAX before the update, so the data that follow decide which
factor changed (else the change goes to the factor the prior happened to trust least)."""
STEADY_ABS, STEADY_REL = 0.05, 0.1
"""A flow factor is steady when it moved by at most STEADY_ABS + STEADY_REL |theta| over the
last ``residual_samples`` updates."""

# the model's constants, by index of model_constants()
V_D, A_PST, N_POL, R_AIR, T_AMB, P_SUP, P_AMB, KAPPA, MU_PST, A0, A1, A2, A3, S_HSP, X_HSP0, X_LIM1, X_LIM2 = \
    range(17)
AREAS = 17
"""Index of the four valves' effective areas (sl, bl, se, be) [m^2]."""


def model_constants(p: Parameters, d: Disturbances) -> np.ndarray:
    """The kernels' model: the constants above, then the valves' effective areas."""
    return np.array((p.V_d, p.A_pst, p.n_pol, p.R, d.T_amb, d.p_sup, d.p_amb, p.kappa, p.mu_pst, p.a0, p.a1,
                     p.a2, p.a3, p.s_hsp, p.x_hsp0, p.x_pst_lim1, p.x_pst_lim2, *(p.A_eff(v) for v in VALVES)),
                    dtype=float)


# -- debouncing
@kernel
def debounced(fdc: int, result: int, step_failed: int, step_passed: int, jump: bool) -> int:
    """The fault detection counter after ``result`` (module :mod:`epc_ros.ecu.dtc`)."""
    if result == PREFAILED:
        return min(FDC_MAX, (0 if jump and fdc < 0 else fdc) + step_failed)
    if result == PREPASSED:
        return max(FDC_MIN, (0 if jump and fdc > 0 else fdc) - step_passed)
    return FDC_MAX if result == FAILED else FDC_MIN


@kernel
def verdict(i: int, result: int, fdc, active, step_failed, step_passed, jump, out) -> bool:
    """Report ``result`` on code ``i`` into ``out`` unless it changes nothing; whether the code is active
    (testFailed) after it. ``fdc``, ``active``, ...: the memory's arrays by code index."""
    if result == NONE:
        return active[i]
    now = fdc[i]
    new = debounced(now, result, step_failed[i], step_passed[i], jump[i])
    if new == now and (new == FDC_MIN or new == FDC_MAX):
        return active[i]
    out[i] = result
    if new >= FDC_MAX:
        return True
    if new <= FDC_MIN:
        return False
    return active[i]


@kernel
def failed_if(failed: bool) -> int:
    """PREFAILED if ``failed``, else PREPASSED."""
    return PREFAILED if failed else PREPASSED


# -- the signal monitors (epc_ros.ecu.monitors)
@kernel
def rate_check(state, i: int, bound: float, dt_min: float, t: float, y: float) -> int:
    """|dy/dt| between two samples against ``bound`` [unit/s]: PREFAILED above, else PREPASSED (NONE: the first
    sample). ``state[i]``, ``state[i + 1]``: the last sample's t [s] (NaN: none) and y, set to this one's. The
    interval counts as at least ``dt_min`` [s]: samples received in a burst (their receipt times close
    together) each still carry a plant step's change."""
    t0, y0 = state[i], state[i + 1]
    state[i], state[i + 1] = t, y
    if math.isnan(t0):
        return NONE
    return PREFAILED if abs(y - y0) > bound * max(t - t0, dt_min) else PREPASSED


@kernel
def frozen_check(state, i: int, band: float, must_move: bool, y: float) -> tuple[int, bool]:
    """A measurement that stays within ``band`` (0: bit-identical) of where it froze while it must move:
    (PREFAILED when it did not leave the band although ``must_move``, PREPASSED when it left the band, NONE
    otherwise: a hold, no evidence either way; whether it stayed within the band: frozen, or at rest, a sample
    cannot tell). ``state[i]``: where the band is (NaN: nowhere yet), moved to ``y`` when it left."""
    still = abs(y - state[i]) <= band  # False while NaN
    if not still:
        state[i] = y
        return PREPASSED, still
    return (PREFAILED if must_move else NONE), still


@kernel
def signal_monitors(state, limits, now: float, p_ch: float, x_pst: float, x_must_move: bool, p_must_move: bool,
                    codes, fdc, active, step_failed, step_passed, jump, out) -> tuple[int, bool, bool]:
    """Range, rate and frozen monitors of one sample at ``now`` [s] into ``out`` (by code index): (their number
    of reports, x_pst still, p_ch still). ``state``: the last sample's t, x_pst, t, p_ch and the frozen bands of
    x_pst, p_ch (NaN: none); ``limits``: x_plausible_min, _max [m], p_plausible_min, _max [Pa], the rate bounds
    [m/s], [Pa/s], rate_dt_min [s], x_frozen_band [m], p_frozen_band [Pa]; ``codes``: the indices of
    position_range, pressure_range, position_rate, pressure_rate, position_frozen, pressure_frozen."""
    verdict(codes[0], failed_if(not (limits[0] <= x_pst <= limits[1])), fdc, active, step_failed, step_passed,
            jump, out)
    verdict(codes[1], failed_if(not (limits[2] <= p_ch <= limits[3])), fdc, active, step_failed, step_passed,
            jump, out)
    verdict(codes[2], rate_check(state, 0, limits[4], limits[6], now, x_pst), fdc, active, step_failed,
            step_passed, jump, out)
    verdict(codes[3], rate_check(state, 2, limits[5], limits[6], now, p_ch), fdc, active, step_failed,
            step_passed, jump, out)
    result, x_still = frozen_check(state, 4, limits[7], x_must_move, x_pst)
    verdict(codes[4], result, fdc, active, step_failed, step_passed, jump, out)
    result, p_still = frozen_check(state, 5, limits[8], p_must_move, p_ch)
    verdict(codes[5], result, fdc, active, step_failed, step_passed, jump, out)
    count = 0
    for k in range(codes.size):
        count += out[codes[k]] != NONE
    return count, x_still, p_still


# -- what the commanded valves must do
@kernel
def position_must_move(m, p_ch: float, x_pst: float, F_margin: float) -> bool:
    """Whether M1's piston at rest at ``x_pst`` [m] with ``p_ch`` [Pa] must accelerate: the pressure force
    beyond the clutch load by more than the friction bound plus ``F_margin`` [N], not into a stop."""
    F = (p_ch - m[P_AMB]) * m[A_PST] - merged_load(x_pst, m[A0], m[A1], m[A2], m[A3], m[S_HSP], m[X_HSP0])
    if abs(F) <= friction_bound(p_ch, m[P_AMB], m[MU_PST], m[A_PST]) + F_margin:
        return False
    return not ((F > 0.0 and x_pst >= m[X_LIM2]) or (F < 0.0 and x_pst <= m[X_LIM1]))


@kernel
def commanded_pressure_rate(m, p_ch: float, v_pst: float, x_pst: float, u0: float, u1: float, u2: float,
                            u3: float) -> float:
    """M2's dp_ch/dt [Pa/s] under the duty cycles (sl, bl, se, be) through M1's valves at ``p_ch`` [Pa],
    the piston at ``v_pst`` [m/s], ``x_pst`` [m]."""
    T, kappa, R = m[T_AMB], m[KAPPA], m[R_AIR]
    load = signed_flow(1.0, m[P_SUP], T, p_ch, T, kappa, R)
    exhaust = -signed_flow(1.0, p_ch, T, m[P_AMB], T, kappa, R)
    a = AREAS
    sigma = (u0 * m[a] + u1 * m[a + 1]) * load + (u2 * m[a + 2] + u3 * m[a + 3]) * exhaust
    V = chamber_volume(x_pst, m[V_D], m[A_PST])
    return m[N_POL] * (R * T * sigma - p_ch * m[A_PST] * v_pst) / V


@kernel
def must_move(m, p_ch: float, x_pst: float, v_hat: float, x_hat: float, u0: float, u1: float, u2: float, u3: float,
              F_margin: float, dp_min: float) -> tuple[bool, bool]:
    """What the frozen monitors expect of the next sample at ``p_ch`` [Pa], ``x_pst`` [m] under the duty cycles
    (sl, bl, se, be), the observer's ``v_hat`` [m/s], ``x_hat`` [m]: (x_pst must move: beyond the friction
    bound by ``F_margin`` [N]; p_ch must move: M2's rate beyond ``dp_min`` [Pa/s])."""
    rate = commanded_pressure_rate(m, p_ch, v_hat, x_hat, u0, u1, u2, u3)
    return position_must_move(m, p_ch, x_pst, F_margin), abs(rate) > dp_min


# -- the mass-balance Kalman filter (epc_ros.ecu.residuals)
@kernel
def dot(a, b) -> float:
    """``sum_i a_i b_i``, in order."""
    s = 0.0
    for i in range(a.size):
        s += a[i] * b[i]
    return s


@kernel
def times(M, v):
    """``M v``, each entry summed in order."""
    n = v.size
    out = np.zeros(n)
    for i in range(n):
        for j in range(n):
            out[i] += M[i, j] * v[j]
    return out


@kernel
def flow_update(theta, P, phi, last, m, t: float, p_ch: float, x_pst: float, u0: float, u1: float, u2: float,
                u3: float, q: float, r: float) -> tuple[int, float]:
    """One interval's update of the factors ``theta`` and their covariance ``P`` in place, ``phi`` its
    regressors [kg]; ``last`` (t [s], p_ch [Pa], x_pst [m], duty sl, bl, se, be; t NaN: none) the interval's
    start, set to this sample. Returns (0 no estimate, 1 updated, 2 updated after a jump; the interval's
    mass balance error with the nominal factors [kg/s])."""
    if not (math.isfinite(p_ch) and math.isfinite(x_pst)):
        return 0, 0.0
    t0, p0, x0 = last[0], last[1], last[2]
    d0, d1, d2, d3 = last[3], last[4], last[5], last[6]
    last[0], last[1], last[2], last[3], last[4], last[5], last[6] = t, p_ch, x_pst, u0, u1, u2, u3
    if math.isnan(t0) or t <= t0:
        return 0, 0.0
    dt = t - t0
    T, R = m[T_AMB], m[R_AIR]
    V0, V1 = chamber_volume(x0, m[V_D], m[A_PST]), chamber_volume(x_pst, m[V_D], m[A_PST])
    p_mid = 0.5 * (p0 + p_ch)
    dm = (0.5 * (V0 + V1) * (p_ch - p0) / m[N_POL] + p_mid * (V1 - V0)) / (R * T)
    # regressors: each factor's mass at p_mid under the interval's duty for dt
    load = signed_flow(1.0, m[P_SUP], T, p_mid, T, m[KAPPA], R) * dt
    exhaust = -signed_flow(1.0, p_mid, T, m[P_AMB], T, m[KAPPA], R) * dt
    a = AREAS
    phi[0], phi[1] = d0 * m[a] * load, d1 * m[a + 1] * load
    phi[2], phi[3] = d2 * m[a + 2] * exhaust, d3 * m[a + 3] * exhaust
    phi[4] = m[a] * (load if theta[4] >= 0.0 else -exhaust)
    residual = (dm - (((0.0 + phi[0]) + phi[1]) + phi[2] + phi[3])) / dt
    n = theta.size
    for i in range(n):
        P[i, i] += q * dt
    e = dm - dot(phi, theta)
    Pphi = times(P, phi)
    s = dot(phi, Pphi) + r
    status = 1
    if e * e > JUMP * s:  # a change no random walk explains (a fault's onset): every factor open again
        for i in range(n):
            for j in range(n):
                P[i, j] = P_MAX if i == j else 0.0
        Pphi = times(P, phi)
        s = dot(phi, Pphi) + r
        status = 2
    k = Pphi / s
    for i in range(n):
        theta[i] = theta[i] + k[i] * e
    for i in range(n):
        for j in range(n):
            P[i, j] = P[i, j] - k[i] * Pphi[j]
    top = 0.0
    for i in range(n):
        for j in range(i + 1, n):
            P[i, j] = P[j, i] = 0.5 * (P[i, j] + P[j, i])
        P[i, i] = 0.5 * (P[i, i] + P[i, i])
        top = max(top, P[i, i])
    if top > P_MAX:
        scale = np.empty(n)
        for i in range(n):
            scale[i] = math.sqrt(min(1.0, P_MAX / max(P[i, i], 1e-300)))
        for i in range(n):
            for j in range(n):
                P[i, j] = P[i, j] * (scale[i] * scale[j])
    return status, residual


@kernel
def lost_supply_factor(m, p_ch: float) -> float:
    """The load valves' flow factor [-] with the supply vented to p_amb at ``p_ch`` [Pa]: their flow
    reversed, chamber to ambient, over the nominal supply's (0 at p_ch = p_amb)."""
    T = m[T_AMB]
    load = signed_flow(1.0, m[P_SUP], T, p_ch, T, m[KAPPA], m[R_AIR])
    return -signed_flow(1.0, p_ch, T, m[P_AMB], T, m[KAPPA], m[R_AIR]) / load if load > 0.0 else -math.inf


@kernel
def flow_diagnose(theta, P, phi, window, n: int, p_ch: float, m, limits, codes, fdc, active, step_failed,
                  step_passed, jump, out) -> int:
    """The flow monitors' reports (docs/ecu.md, which faults can be told apart) at update ``n`` (from 0 after a
    reset) at ``p_ch`` [Pa] into ``out`` (by code index); their number. ``window``: the factors of the last
    updates (row ``n`` mod its length written here; no report until it is full). ``limits``: flow_sigma_known,
    theta_side, theta_closed, theta_clogged, stuck_open_area, leak_area. ``codes``: the flow codes' indices in
    the order of :data:`epc_ros.ecu.supervisor.FLOW_CODES`."""
    N, nf = window.shape
    for j in range(nf):
        window[n % N, j] = theta[j]
    if n + 1 < N:
        return 0
    sigma_known, theta_side, c, lo, open_area, leak_area = limits[0], limits[1], limits[2], limits[3], limits[4], \
        limits[5]
    act = active.copy()  # each code's state after this update's reports

    def report(code: int, result: int) -> None:
        act[code] = verdict(code, result, fdc, active, step_failed, step_passed, jump, out)

    # known: small variance, and steady over the window (a factor on its way elsewhere, and those correlated
    # with it, would pass through the ranges of other faults)
    known = np.empty(nf, dtype=np.bool_)
    for j in range(nf):
        hi = lo_w = window[0, j]
        for i in range(1, N):
            hi, lo_w = max(hi, window[i, j]), min(lo_w, window[i, j])
        known[j] = math.sqrt(max(P[j, j], 0.0)) < sigma_known and hi - lo_w <= STEADY_ABS + STEADY_REL * abs(theta[j])
    a = AREAS
    # the unexplained path: from the supply (a load valve stuck open), to ambient (an exhaust valve, a leak);
    # a side's path is clear when known below a valve's area, or (unknown) estimated below half that
    path = theta[4]
    clear_load = path < open_area if known[4] else abs(path) < 0.5 * open_area
    clear_exhaust = -path < open_area if known[4] else abs(path) < 0.5 * open_area
    if known[4]:
        for side in (0, 2):
            share = path if side == 0 else -path
            split = 0.5 * (1.0 + m[a + side + 1] / m[a + side])  # between the small and the big valve
            report(codes[3 * side + 1], failed_if(open_area <= share < split))
            report(codes[3 * side + 4], failed_if(share >= split))
        report(codes[12], failed_if(leak_area <= -path * m[a] and clear_exhaust))
    # the commanded side as a whole: what the data fix while its valves always open together
    for side in (0, 2):
        nominal = phi[side] + phi[side + 1]
        if nominal == 0.0 or phi[2 - side] + phi[3 - side] != 0.0:
            continue
        if math.sqrt(max(dot(phi, times(P, phi)), 0.0)) / abs(nominal) < sigma_known:
            report(codes[15 if side == 0 else 16], failed_if(dot(phi, theta) / nominal < theta_side))
    # a lost supply reverses the load valves' flow: their factor goes to lost_supply_factor(p_ch) < 0;
    # supply lost (a load factor below half of that, or both below theta_closed) or low (both in
    # [theta_closed, theta_clogged))
    lost = min(lost_supply_factor(m, p_ch), -c)
    reversed_ = ((known[0] and theta[0] < 0.5 * lost) or (known[1] and theta[1] < 0.5 * lost)) and clear_load
    no_load = known[0] and known[1] and theta[0] < c and theta[1] < c and clear_load
    if reversed_ or no_load:
        report(codes[14], PREFAILED)
    elif (known[0] or known[1]) and clear_load:
        report(codes[14], PREPASSED)
    low = known[0] and known[1] and c <= min(theta[0], theta[1]) and max(theta[0], theta[1]) < lo
    if known[0] and known[1] and clear_load:
        report(codes[13], failed_if(low))
    supply = act[codes[14]] or act[codes[13]] or reversed_ or low
    # each valve's own factor: stuck closed, clogged. A valve stuck open passes nothing more when commanded
    # (factor 0), so a low factor counts only once its side's path is clear
    for j in range(4):
        side = 0 if j < 2 else 2
        if not known[j] or (side == 0 and supply):
            continue
        if not (clear_load if side == 0 else clear_exhaust):
            if act[codes[3 * j + 1]]:
                report(codes[3 * j], PREPASSED)
                report(codes[3 * j + 2], PREPASSED)
            continue
        closed = (0.5 * lost if side == 0 else -c) <= theta[j] < c
        if side == 0 and not (known[1 - j] and theta[1 - j] >= lo) and (closed or theta[j] < lo):
            continue  # one load valve low, the other not known to pass its flow: it may be the supply
        report(codes[3 * j], failed_if(closed))
        report(codes[3 * j + 2], failed_if(c <= theta[j] < lo))
    count = 0
    for k in range(codes.size):
        count += out[codes[k]] != NONE
    return count
