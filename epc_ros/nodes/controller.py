"""``epc_controller``: the M2-based position controller as a ROS 2 node.

Subscribes ``/epc/x_ref`` (std_msgs/Float64, m) and the plant's measurements; publishes
``/epc/duty/sl|bl|se|be`` (std_msgs/Float64, [0, 1]). Every ControllerParams field is a ROS
parameter of the same name; a change rebuilds the controller (state reset).

Real time (default): one control step per plant sample, on the latest set-point. With
``measurements:=stamped`` (default) the samples are ``/epc/chamber_pressure``
(sensor_msgs/FluidPressure) and ``/epc/joint_states`` (sensor_msgs/JointState), paired by
their common stamp, the plant's step time t_k, and the update runs at that time: exact
step lengths however late or bunched the samples arrive
(:class:`~epc_ros.timing.samples.StampPairing`; a sample that a newer one replaced before it
was taken is counted as superseded, from the stamps). With ``measurements:=float64``
(a plant that publishes only the contract's Float64 topics) the samples are ``/epc/p_ch`` and
``/epc/x_pst``, at their receipt time on the node clock. Per sample rather than on a timer of
its own: the decision goes out as soon as the measurement is in, and a stopped plant stops the
valves' updates instead of integrating stale data. The measurement subscriptions keep only the
latest value, so a controller that fell behind takes the newest sample, never a backlog. A
valve's duty cycle is published when it changes, and all four every ``republish_period`` (the
plant holds them). The process runs SCHED_FIFO ``thread_priority`` where permitted
(:mod:`epc_ros.timing.realtime`). The update cost (p50/p99/max) and the sample counts are
logged at shutdown; the cost, the measurement age and ignored non-finite inputs go to
``/diagnostics`` at 1 Hz (:mod:`epc_ros.nodes.diagnostics`).

Lockstep (``lockstep:=true``, plant ``clock_mode:=sim lockstep:=true``): the n-th
``/epc/p_ch``, ``/epc/x_pst`` and ``/epc/x_ref`` belong to plant step n, answered at
``t_n = n / rate_hz`` with all four duty cycles (:class:`~epc_ros.timing.lockstep.StepPairing`).

Set-point preview (``t_preview`` > 0): the node also subscribes ``/epc/x_ref_preview``
(std_msgs/Float64, m: the set-point ``t_preview`` ahead, e.g. from ``epc_replay -p preview:=T`` or
the user's own trajectory planner) and passes the latest one with each update; in lockstep, when
``t_preview`` > 0 at start-up, the n-th preview belongs to step n like the n-th x_ref. With
``t_preview`` = 0 (default) the topic is not subscribed. Until a preview arrives the set-point
itself stands in.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

from rclpy.clock import Clock, ClockType
from sensor_msgs.msg import FluidPressure, JointState
from std_msgs.msg import Float64

from .. import topics
from ..control import ControllerParams, PositionController
from ..ecu import EcuParams, EcuSupervisor, EcuTask
from ..io.cdr import fluid_pressure, joint_position
from ..models.parameters import VALVES, ParameterError
from ..schema import setting, validate_settings
from ..timing.deadlines import LatenessLog
from ..timing.lockstep import StepPairing
from ..timing.samples import StampPairing
from .base import StoppableNode
from .config import MAX_RATE_HZ, RealtimeConfig
from .diagnostics import attach_controller
from .dtc import DtcPublisher
from .process import run
from .qos import LATEST, QOS
from .rclpy_compat import copy_qos

MEASUREMENTS = ("stamped", "float64")
CHECK_PERIOD = 0.005
"""[s] the ECU's timeout check between samples (steady clock)."""


@dataclass(frozen=True)
class ControllerNodeConfig:
    """The node's own parameters (read-only); the control law's are ControllerParams'."""

    lockstep: bool = setting(False, "count step times (n / rate_hz) and take the n-th x_ref for step n")
    rate_hz: float = setting(1000.0, "the plant's step rate (lockstep: the step times; real time: counting "
                             "superseded samples)", unit="Hz", lo=1.0, hi=MAX_RATE_HZ)
    measurements: str = setting("stamped", "real time: stamped (epc/chamber_pressure + epc/joint_states, updates "
                                "on the plant's step stamps) | float64 (epc/p_ch + epc/x_pst, at receipt)",
                                choices=MEASUREMENTS)
    republish_period: float = setting(0.1, "real time: all four duty cycles again after this long "
                                      "(changes go out at once)", unit="s", lo=1e-3, hi=3600.0)

    def __post_init__(self) -> None:
        validate_settings(self)


class ControllerNode(StoppableNode):
    """See the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__("epc_controller", **kwargs)
        cfg = self.declare_config(ControllerNodeConfig)
        self.realtime = self.declare_config(RealtimeConfig)
        self.params = self.declare_config(ControllerParams)
        self.task = EcuTask(PositionController(self.params),
                            EcuSupervisor(self.declare_config(EcuParams), timeouts=not cfg.lockstep))
        # first calls load compiled code (the law's, every ECU monitor's): not on the first sample
        warm = EcuTask(PositionController(self.params), EcuSupervisor(EcuParams(flow_monitors="on"), timeouts=False))
        warm.setpoint(0.0, 8e-3)
        for k in (0, 1, 2):
            warm.step(k * 1e-3, k * 1e-3, 1e5 + 1e5 * k, 1e-4 * k)
        self.lockstep = cfg.lockstep
        self.rate_hz = cfg.rate_hz
        self.republish_period = cfg.republish_period
        self._p_ch: float | None = None
        self._x_ahead = math.nan  # the latest set-point preview [m]
        self._preview_sub: Any = None
        names = ("p_ch", "x_pst", "x_ref") + (("x_ref_preview",) if self.params.t_preview > 0.0 else ())
        self.pairing = StepPairing(names, 1.0 / self.rate_hz)
        self.n_steps = 0  # samples answered
        self.cost = LatenessLog(1.0 / self.rate_hz)  # update wall cost [s]
        self.n_rejected = 0  # non-finite measurements and set-points ignored
        self.measured_at: float | None = None  # wall time [s, monotonic] of the latest plant sample
        self._sent = [math.nan] * 4
        self._sent_at = -math.inf
        self._msgs = [Float64() for _ in VALVES]
        self.pub = [self.epc_publisher(Float64, topics.DUTY[v]) for v in VALVES]
        qos = QOS if self.lockstep else LATEST
        self.stamped = not self.lockstep and cfg.measurements == "stamped"
        self.samples = StampPairing(round(1e9 / self.rate_hz))
        self.epc_subscription(Float64, topics.X_REF, self._on_x_ref, qos)
        if self.stamped:
            # raw bytes: two fields read with struct (1-2 us) instead of a Python message (17-22 us)
            self.epc_subscription(FluidPressure, topics.CHAMBER_PRESSURE, self._on_pressure, qos, raw=True)
            self.epc_subscription(JointState, topics.JOINT_STATES, self._on_joints, qos, raw=True)
        else:
            self.epc_subscription(Float64, topics.P_CH, self._on_p_ch, qos)
            self.epc_subscription(Float64, topics.X_PST, self._on_x_pst, qos)
        self._qos = qos
        self._subscribe_preview(at_start=True)
        self.diagnostics = attach_controller(self)
        self.dtc = DtcPublisher(self, self.ecu.memory)
        if not self.lockstep:  # the timeouts also when no sample comes to check them on
            self.create_timer(CHECK_PERIOD, self._check_ecu, clock=Clock(clock_type=ClockType.STEADY_TIME))

    @property
    def controller(self) -> PositionController:
        """The position law (the ECU task's)."""
        return self.task.controller

    @property
    def ecu(self) -> EcuSupervisor:
        """The monitors, codes and reactions (the ECU task's)."""
        return self.task.supervisor

    def realtime_request(self) -> RealtimeConfig | None:
        """Real-time scheduling on the wall clock (not in lockstep)."""
        return None if self.lockstep else self.realtime

    def check_config(self, config: object) -> None:
        """ControllerParams whose law cannot be built, or whose first update at rest is not a duty
        cycle vector in [0, 1] (each field in range, the set not: ``omega_ref`` 1e103 overflows)."""
        if not isinstance(config, ControllerParams):
            return
        try:
            trial = PositionController(config)
            trial.reset(0.0, 1e5, 0.0)
            duty = trial.update(1e-3, 1e5, 0.0, 0.0)
        except (ValueError, ArithmeticError) as exc:
            raise ParameterError(f"these controller parameters give no working law: {exc}") from None
        if not all(math.isfinite(d) and 0.0 <= d <= 1.0 for d in duty):
            raise ParameterError(f"these controller parameters give duty cycles {list(duty)} at rest")

    def apply_config(self, config: object, changed: set[str]) -> None:
        """Validated ControllerParams: a new controller (state reset at the next sample);
        EcuParams: the new limits and reactions, the codes' states kept."""
        if isinstance(config, EcuParams):
            self.ecu.reconfigure(config)
        if isinstance(config, ControllerParams):
            self.params = config
            self.task.replace_controller(PositionController(config))
            self._subscribe_preview()

    def _subscribe_preview(self, at_start: bool = False) -> None:
        """Subscribe ``/epc/x_ref_preview`` once ``t_preview`` > 0 (never before: the default graph is
        unchanged). At start-up with the QoS override parameters; later (a parameter change) without
        (parameters are not declared from inside a parameter callback)."""
        if self.params.t_preview <= 0.0 or self._preview_sub is not None:
            return
        if at_start:
            self._preview_sub = self.epc_subscription(Float64, topics.X_REF_PREVIEW, self._on_x_ref_preview,
                                                      self._qos)
        else:
            self._preview_sub = self.create_subscription(
                Float64, topics.local(topics.X_REF_PREVIEW), self._on_x_ref_preview, copy_qos(self._qos))

    def _on_x_ref_preview(self, msg: Float64) -> None:
        if self.lockstep and "x_ref_preview" in self.pairing.names:
            self._answer_lockstep("x_ref_preview", msg.data)
        elif self._finite(msg.data):
            self._x_ahead = float(msg.data)

    def _finite(self, value: float) -> bool:
        """A usable input; a non-finite one is counted (diagnostics) and ignored."""
        if math.isfinite(value):
            return True
        self.n_rejected += 1
        return False

    def _on_x_ref(self, msg: Float64) -> None:
        if self.lockstep:
            self._answer_lockstep("x_ref", msg.data)
        elif self._finite(msg.data):
            self.task.setpoint(time.monotonic(), float(msg.data))

    def _on_p_ch(self, msg: Float64) -> None:
        if self.lockstep:
            self._answer_lockstep("p_ch", msg.data)
        elif self._finite(msg.data):
            self._p_ch = float(msg.data)

    def _on_pressure(self, raw: bytes) -> None:
        stamp_ns, p_ch = fluid_pressure(raw)
        if self._finite(p_ch):
            done = self.samples.pressure(stamp_ns, p_ch)
            if done is not None:
                self._control_sample(done.stamp_ns, done.p_ch, done.x_pst)

    def _on_joints(self, raw: bytes) -> None:
        self.measured_at = time.monotonic()
        stamp_ns, x_pst = joint_position(raw, topics.PISTON_JOINT)
        if self._finite(x_pst):
            done = self.samples.position(stamp_ns, x_pst)
            if done is not None:
                self._control_sample(done.stamp_ns, done.p_ch, done.x_pst)

    def _control_sample(self, stamp_ns: int, p_ch: float, x_pst: float) -> None:
        """A complete stamped step: an update at its own time (since the first sample, exact)."""
        assert self.samples.first_ns is not None  # set by the first complete step
        self._p_ch = p_ch
        self._control((stamp_ns - self.samples.first_ns) * 1e-9, p_ch, x_pst)

    def _on_x_pst(self, msg: Float64) -> None:
        self.measured_at = time.monotonic()
        if self.lockstep:
            self._answer_lockstep("x_pst", msg.data)
        elif self._finite(msg.data) and self._p_ch is not None:
            self._control(self.get_clock().now().nanoseconds * 1e-9, self._p_ch, float(msg.data))

    def _answer_lockstep(self, name: str, value: float) -> None:
        """Answer every counted step whose p_ch, x_pst and set-point have all arrived."""
        for t, (p_ch, x_pst, x_ref, *ahead) in self.pairing.push(name, float(value)):
            if self._finite(x_ref):
                self.task.setpoint(t, x_ref)
            if ahead and self._finite(ahead[0]):
                self._x_ahead = ahead[0]
            if self._finite(p_ch):
                self._p_ch = p_ch
            if self._finite(x_pst) and self._p_ch is not None:
                self._control(t, self._p_ch, x_pst)
            else:
                self._publish((0.0, 0.0, 0.0, 0.0))  # an answer is owed even without data

    def _control(self, t: float, p_ch: float, x_pst: float) -> None:
        """One sample at ``t`` [s]: the ECU task (monitors, then the law or the reaction that overrides it)."""
        now = t if self.lockstep else time.monotonic()
        start = time.perf_counter()
        duty = self.task.step(now, t, p_ch, x_pst, self._x_ahead if self.params.t_preview > 0.0 else None)
        if self.task.law_ran:
            self.cost.add(time.perf_counter() - start)
        self._publish(duty)
        self.dtc.update()

    def _check_ecu(self) -> None:
        """Timer: the timeouts; a reaction that overrides the law goes out at once."""
        override = self.task.check(time.monotonic())
        if override is not None and tuple(self._sent) != override:
            self._publish(override)
        self.dtc.update()

    def _publish(self, duty) -> None:
        """Lockstep: all four (the answer); real time: the changed ones, all four now and then."""
        self.n_steps += 1
        now = time.monotonic()
        every = self.lockstep or now - self._sent_at >= self.republish_period
        if every:
            self._sent_at = now
        for j, value in enumerate(duty):
            value = float(value)
            if every or value != self._sent[j]:
                self._msgs[j].data = value
                self.pub[j].publish(self._msgs[j])
                self._sent[j] = value

    def finish(self) -> None:
        """Log the update cost."""
        if self.cost.steps:
            counts = f"; {self.samples.summary()}" if self.stamped else ""
            self.get_logger().info(f"controller: {self.cost.figures().summary('update cost')}{counts}; "
                                   f"{self.ecu.stalls} ECU stalls (activations > stall_limit apart)")


def main(args: list[str] | None = None) -> None:
    """Console entry point (``epc-controller``, ``ros2 run epc_ros controller``)."""
    raise SystemExit(run(ControllerNode, args))


if __name__ == "__main__":
    main()
