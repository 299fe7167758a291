"""Health of the plant and the controller on ``/diagnostics`` (diagnostic_msgs/DiagnosticArray, 1 Hz).

Two parts:

- pure Python, no ROS: counters the nodes keep while running (:class:`SolverHealth`), a
  snapshot of a node's counters once a second (:class:`PlantSample`,
  :class:`ControllerSample`), and :func:`plant_status` / :func:`controller_status`, which
  turn two consecutive snapshots into a :class:`Status` (level, message, key/values) by the
  documented :class:`Thresholds` (docs/nodes.md, "Diagnostics");
- :class:`DiagnosticsPublisher`: a 1 Hz timer on the steady clock (it reports also while a
  simulated clock stands still) that publishes the status on the global ``/diagnostics``;
  it reads a node only through the typed protocols :class:`PlantReadings` and
  :class:`ControllerReadings` (what :class:`~epc_ros.nodes.plant.PlantNode` and
  :class:`~epc_ros.nodes.controller.ControllerNode` offer).

Everything is computed from counters in the executor thread: the plant's stepping thread
only increments them (one subtraction and comparison per step).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from ..ecu import EcuSupervisor, dtc_text
from ..simulation import Stepper
from ..timing.deadlines import DeadlineLoop, Lateness, LatenessLog
from .faults import FaultInjection

TOPIC = "/diagnostics"
"""Global (not namespaced): where ROS 2 tools (rqt_robot_monitor, the aggregator) look."""
QOS = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)
PERIOD = 1.0
"""Report period [s] (wall)."""

OK, WARN, ERROR = 0, 1, 2
"""Levels, as diagnostic_msgs/DiagnosticStatus OK, WARN, ERROR."""
LEVEL_NAMES = ("OK", "WARN", "ERROR")


@dataclass(frozen=True)
class Thresholds:
    """When a report is WARN or ERROR (documented in docs/nodes.md, "Diagnostics").

    rate_warn, rate_error: achieved step rate below this fraction of the expected rate
    (real-time stepping only); overrun_warn: fraction of the window's steps computed more
    than one period late; dropped_warn: steps dropped in the window (a stall beyond
    ``max_catch_up``); rejected_warn: rejected duty cycles in the window; solver_warn:
    most solver steps in one step period as a fraction of the budget ``max_solver_steps``;
    cost_warn: controller update cost p99 as a fraction of the sample period;
    age_warn [s]: a controller measurement older than this is stale.
    """

    rate_warn: float = 0.9
    rate_error: float = 0.5
    overrun_warn: float = 0.05
    dropped_warn: int = 1
    rejected_warn: int = 1
    solver_warn: float = 0.5
    cost_warn: float = 0.5
    age_warn: float = 0.1


THRESHOLDS = Thresholds()


@dataclass(frozen=True)
class Status:
    """One report: level (OK/WARN/ERROR), a one-line message, (key, value) pairs."""

    level: int
    message: str
    values: tuple[tuple[str, str], ...]

    def value(self, key: str) -> str:
        return dict(self.values)[key]


class _Levels:
    """Collects (level, reason) pairs; the worst level wins, reasons of it are the message."""

    def __init__(self) -> None:
        self.level = OK
        self.reasons: dict[int, list[str]] = {OK: [], WARN: [], ERROR: []}

    def add(self, level: int, reason: str) -> None:
        self.level = max(self.level, level)
        self.reasons[level].append(reason)

    def message(self, ok: str) -> str:
        return "; ".join(self.reasons[self.level]) if self.level > OK else ok


def _ms(value: float) -> str:
    return "n/a" if not math.isfinite(value) else f"{value * 1e3:.3f}"


# ---------------------------------------------------------------------- plant
@dataclass
class SolverHealth:
    """The plant's solver record, written by the stepping thread.

    ticks: integrations done; max_steps: most solver steps one integration took since the
    last :meth:`take_max`; failures: integrations that failed (state held); holding: the last
    one failed; reason: the last failure's message.
    """

    ticks: int = 0
    max_steps: int = 0
    failures: int = 0
    holding: bool = False
    reason: str = ""

    def ok(self, steps: int, periods: int) -> bool:
        """An integration of ``periods`` step periods took ``steps`` solver steps; True if it
        ended a fault (the plant recovered)."""
        self.ticks += 1
        per = steps / max(1, periods)
        if per > self.max_steps:
            self.max_steps = math.ceil(per)
        recovered, self.holding = self.holding, False
        return recovered

    def fail(self, reason: str) -> bool:
        """An integration failed with ``reason``; True if this starts a fault."""
        self.ticks += 1
        self.failures += 1
        self.reason = reason
        started, self.holding = not self.holding, True
        return started

    def take_max(self) -> int:
        """Most solver steps per step period since the last call (then reset)."""
        m, self.max_steps = self.max_steps, 0
        return m


@dataclass(frozen=True)
class PlantSample:
    """The plant's counters at wall time ``wall`` [s, monotonic].

    published: steps published; solver_steps: solver steps in total; max_solver_steps:
    most solver steps in one step period since the previous sample; rejected_duty: duty
    cycles rejected (NaN, inf, outside [0, 1]); failures/holding/reason: :class:`SolverHealth`;
    timing: the deadline loop's lateness over the steps since the previous sample (None
    when the plant does not step on deadlines); state: "waiting", "stepping" or "stopped";
    faults: the fault ids in effect (None: the plant has no fault scenario).
    """

    wall: float
    published: int
    solver_steps: int
    max_solver_steps: int
    rejected_duty: int
    failures: int
    holding: bool
    reason: str
    timing: Lateness | None = None
    state: str = "stepping"
    faults: tuple[str, ...] | None = None


def plant_status(prev: PlantSample, cur: PlantSample, *, expected_rate: float | None, budget: int,
                 th: Thresholds = THRESHOLDS) -> Status:
    """The plant's report over the window ``prev.wall .. cur.wall``.

    expected_rate [Hz]: the real-time step rate (None in lockstep or following /clock: no
    rate check); budget: ``max_solver_steps`` (solver steps per step period).
    """
    span = max(cur.wall - prev.wall, 1e-9)
    n = cur.published - prev.published
    rate = n / span
    rejected = cur.rejected_duty - prev.rejected_duty
    failures = cur.failures - prev.failures
    solver_per_step = (cur.solver_steps - prev.solver_steps) / n if n else math.nan
    lv = _Levels()
    if cur.holding:
        lv.add(ERROR, f"solver failure, holding the last valid state: {cur.reason}")
    elif failures:
        lv.add(ERROR, f"{failures} solver failures in the last {span:.1f} s (recovered): {cur.reason}")
    if expected_rate and cur.state == "stepping" and prev.state == "stepping":
        if rate < th.rate_error * expected_rate:
            lv.add(ERROR, f"step rate {rate:.0f} Hz, expected {expected_rate:g} Hz")
        elif rate < th.rate_warn * expected_rate:
            lv.add(WARN, f"step rate {rate:.0f} Hz, expected {expected_rate:g} Hz")
    if rejected >= th.rejected_warn:
        lv.add(WARN, f"{rejected} duty cycles rejected (NaN, inf or outside [0, 1])")
    if cur.max_solver_steps > th.solver_warn * budget:
        lv.add(WARN, f"{cur.max_solver_steps} solver steps in one step period (budget {budget})")
    values: list[tuple[str, str]] = [
        ("state", cur.state),
        ("rate achieved [Hz]", f"{rate:.1f}"),
        ("rate expected [Hz]", f"{expected_rate:g}" if expected_rate else "n/a"),
        ("steps published", str(cur.published)),
    ]
    if cur.faults is not None:
        values.append(("faults active", " ".join(cur.faults) or "none"))
    timing = cur.timing
    if timing is not None:
        prev_timing = prev.timing or Lateness(0, math.nan, math.nan, math.nan, 0, 0)
        overruns = timing.overruns - prev_timing.overruns
        dropped = timing.dropped - prev_timing.dropped
        computed = timing.steps - prev_timing.steps
        if computed and overruns > th.overrun_warn * computed:
            lv.add(WARN, f"{overruns} of {computed} steps more than one period late")
        if dropped >= th.dropped_warn:
            lv.add(WARN, f"{dropped} steps dropped (stall beyond max_catch_up)")
        values += [
            ("lateness p50 [ms]", _ms(timing.late_p50)),
            ("lateness p99 [ms]", _ms(timing.late_p99)),
            ("lateness max [ms]", _ms(timing.late_max)),
            ("overruns", str(overruns)),
            ("overruns total", str(timing.overruns)),
            ("dropped steps", str(dropped)),
            ("dropped steps total", str(timing.dropped)),
        ]
    values += [
        ("rejected duty cycles", str(rejected)),
        ("rejected duty cycles total", str(cur.rejected_duty)),
        ("solver steps per step", "n/a" if math.isnan(solver_per_step) else f"{solver_per_step:.2f}"),
        ("solver steps per step max", str(cur.max_solver_steps)),
        ("solver step budget", str(budget)),
        ("solver failures", str(failures)),
        ("solver failures total", str(cur.failures)),
        ("holding state", "true" if cur.holding else "false"),
        ("last solver failure", cur.reason or "none"),
    ]
    ok = {"waiting": "waiting to start", "stopped": "t_end reached, stopped"}.get(cur.state, "stepping")
    return Status(lv.level, lv.message(ok), tuple(values))


# ---------------------------------------------------------------------- controller
@dataclass(frozen=True)
class ControllerSample:
    """The controller's counters at wall time ``wall`` [s, monotonic].

    updates: control updates (samples answered); cost: update wall cost [s] over the
    updates since the previous sample (``Lateness`` of the cost log); rejected: non-finite
    measurements or set-points ignored; measured_at: wall time [s, monotonic] of the latest
    plant sample (None: none yet); active_dtcs: the testFailed trouble codes (``U0101-87``, ...).
    """

    wall: float
    updates: int
    cost: Lateness
    rejected: int
    measured_at: float | None
    active_dtcs: tuple[str, ...] = ()


def controller_status(prev: ControllerSample, cur: ControllerSample, *, period: float,
                      th: Thresholds = THRESHOLDS) -> Status:
    """The controller's report over ``prev.wall .. cur.wall``; period [s]: the plant's step."""
    span = max(cur.wall - prev.wall, 1e-9)
    n = cur.updates - prev.updates
    rejected = cur.rejected - prev.rejected
    age = math.inf if cur.measured_at is None else cur.wall - cur.measured_at
    lv = _Levels()
    if cur.measured_at is None:
        lv.add(WARN, "no plant measurement yet")
    elif age > th.age_warn:
        lv.add(WARN, f"latest plant measurement {age:.3f} s old (plant stopped or stalled?)")
    if n and cur.cost.late_p99 > th.cost_warn * period:
        lv.add(WARN, f"update cost p99 {cur.cost.late_p99 * 1e3:.3f} ms, over {th.cost_warn:g} of the "
                     f"{period * 1e3:g} ms period")
    if rejected:
        lv.add(WARN, f"{rejected} non-finite measurements or set-points ignored")
    if cur.active_dtcs:
        lv.add(ERROR, f"active trouble codes: {' '.join(cur.active_dtcs)}")
    values = (
        ("rate achieved [Hz]", f"{n / span:.1f}"),
        ("updates total", str(cur.updates)),
        ("update cost p50 [ms]", _ms(cur.cost.late_p50) if n else "n/a"),
        ("update cost p99 [ms]", _ms(cur.cost.late_p99) if n else "n/a"),
        ("update cost max [ms]", _ms(cur.cost.late_max) if n else "n/a"),
        ("measurement age [ms]", _ms(age)),
        ("rejected inputs", str(rejected)),
        ("rejected inputs total", str(cur.rejected)),
        ("active trouble codes (DM1)", " ".join(cur.active_dtcs) or "none"),
    )
    return Status(lv.level, lv.message("controlling"), values)


# ---------------------------------------------------------------------- ROS
def to_message(status: Status, name: str, hardware_id: str) -> DiagnosticStatus:
    """A diagnostic_msgs/DiagnosticStatus of ``status``."""
    return DiagnosticStatus(level=bytes([status.level]), name=name, message=status.message,
                            hardware_id=hardware_id,
                            values=[KeyValue(key=k, value=v) for k, v in status.values])


class ReportingNode(Protocol):
    """What a :class:`DiagnosticsPublisher` uses of its node (every
    :class:`~epc_ros.nodes.base.StoppableNode` has it)."""

    def get_fully_qualified_name(self) -> str: ...

    def get_clock(self) -> Clock: ...

    def epc_publisher(self, msgtype: type, topic: str, qos: QoSProfile = ...) -> Any: ...

    def create_timer(self, timer_period_sec: float, callback: Callable[[], None], callback_group: None = None,
                     clock: Clock | None = None) -> Any: ...


class PlantReadings(ReportingNode, Protocol):
    """What the plant's report reads of its node: the step configuration (rate_hz [Hz],
    clock_mode, rtf, lockstep, follows_clock, max_solver_steps) and the running counters
    (n_steps published, n_bad_duty rejected, the solver record, the deadline loop, the faults)."""

    rate_hz: float
    clock_mode: str
    rtf: float
    lockstep: bool
    follows_clock: bool
    max_solver_steps: int
    n_steps: int
    n_bad_duty: int
    health: SolverHealth
    stepper: Stepper
    loop: DeadlineLoop | None
    faults: FaultInjection | None

    @property
    def state(self) -> str: ...


class ControllerReadings(ReportingNode, Protocol):
    """What the controller's report reads of its node: rate_hz [Hz], updates answered
    (n_steps), their wall cost, rejected inputs, the latest measurement's wall time [s,
    monotonic] and the ECU's fault memory."""

    rate_hz: float
    n_steps: int
    cost: LatenessLog
    n_rejected: int
    measured_at: float | None

    @property
    def ecu(self) -> EcuSupervisor: ...


@dataclass
class DiagnosticsPublisher:
    """Publishes ``report(prev_sample, sample)`` on ``/diagnostics`` every ``period`` wall s.

    ``sample(prev)`` snapshots the node's counters (``prev``: the last snapshot, None at
    first); the first report compares with the snapshot taken at construction. The status
    is named ``<node's full name>: <task>``; ``last`` is the last one published.
    """

    node: ReportingNode
    task: str
    hardware_id: str
    sample: Callable[[Any], Any]
    report: Callable[[Any, Any], Status]
    period: float = PERIOD
    last: Status | None = field(default=None, init=False)

    def __post_init__(self) -> None:
        self._name = f"{self.node.get_fully_qualified_name()}: {self.task}"
        self._pub = self.node.epc_publisher(DiagnosticArray, TOPIC, QOS)  # global name, QoS overridable
        self._prev = self.sample(None)
        self._timer = self.node.create_timer(self.period, self._publish,
                                             clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _publish(self) -> None:
        cur = self.sample(self._prev)
        self.last = self.report(self._prev, cur)
        self._prev = cur
        msg = DiagnosticArray(status=[to_message(self.last, self._name, self.hardware_id)])
        msg.header.stamp = self.node.get_clock().now().to_msg()
        self._pub.publish(msg)


def plant_sample(plant: PlantReadings, prev: PlantSample | None) -> PlantSample:
    """Snapshot of the plant's counters."""
    loop = plant.loop
    since = prev.timing.steps if prev is not None and prev.timing is not None else 0
    health = plant.health
    return PlantSample(time.monotonic(), plant.n_steps, plant.stepper.n_steps, health.take_max(),
                       plant.n_bad_duty, health.failures, health.holding, health.reason,
                       loop.log.figures(since) if loop is not None else None, plant.state,
                       plant.faults.active_ids() if plant.faults is not None else None)


def attach_plant(plant: PlantReadings) -> DiagnosticsPublisher:
    """The plant's 1 Hz report ("<node>: plant", hardware id ``epc_ros/<model>``)."""
    rtf = plant.rtf if plant.clock_mode == "sim" else 1.0
    expected = None if plant.lockstep or plant.follows_clock else plant.rate_hz * rtf
    return DiagnosticsPublisher(
        plant, "plant", f"epc_ros/{plant.stepper.model.name}", lambda prev: plant_sample(plant, prev),
        lambda prev, cur: plant_status(prev, cur, expected_rate=expected, budget=plant.max_solver_steps))


def controller_sample(ctrl: ControllerReadings, prev: ControllerSample | None) -> ControllerSample:
    """Snapshot of the controller's counters."""
    since = prev.cost.steps if prev is not None else 0
    return ControllerSample(time.monotonic(), ctrl.n_steps, ctrl.cost.figures(since), ctrl.n_rejected,
                            ctrl.measured_at, tuple(dtc_text(c.spec.number) for c in ctrl.ecu.memory.active_codes()))


def attach_controller(ctrl: ControllerReadings) -> DiagnosticsPublisher:
    """The controller's 1 Hz report ("<node>: controller", hardware id ``epc_ros``)."""
    return DiagnosticsPublisher(
        ctrl, "controller", "epc_ros", lambda prev: controller_sample(ctrl, prev),
        lambda prev, cur: controller_status(prev, cur, period=1.0 / ctrl.rate_hz))
