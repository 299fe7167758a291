"""``epc_plant``: steps the selected EPC model (M0/M1/M2) from the four duty-cycle topics.

Clock modes (parameter ``clock_mode``; the timing itself lives in :mod:`epc_ros.timing`):

- ``node`` (default) on the wall clock: a stepping thread computes the grid
  ``t_k = k / rate_hz`` on absolute deadlines (:class:`~epc_ros.timing.deadlines.DeadlineLoop`);
  a late step is still computed and published (catch-up, up to ``max_catch_up`` steps;
  a longer stall is integrated in one step, so simulated time keeps pace with the wall
  clock). A duty cycle received before step k's deadline holds from t_k on.
- ``node`` under ``use_sim_time`` (``/clock`` of another source, e.g. ``epc_replay`` with
  ``publish_clock``): a timer on that clock; each tick integrates up to the clock's now, a
  duty cycle that changes between ticks first integrates up to its receipt time.
- ``sim``: the plant is the time source and publishes ``/clock`` (``SIM_EPOCH_NS + t_k``)
  before each step's outputs. Without ``lockstep`` the stepping thread paces the grid at
  ``real_time_factor``; with ``lockstep`` step k+1 follows once each topic of
  ``lockstep_inputs`` has answered step k (:class:`~epc_ros.timing.lockstep.LockstepGate`)
  or ``lockstep_timeout`` wall seconds have passed.

Every step is published stamped with its time t_k (``/epc/chamber_pressure``,
``/epc/joint_states``: ``epoch + k dt``, the epoch being the node clock at the start on the wall
clock, ``SIM_EPOCH_NS`` in sim mode), then as the contract's Float64 topics. On the wall clock
the process runs SCHED_FIFO ``thread_priority`` where permitted (:mod:`epc_ros.timing.realtime`).

Bad duty cycles (NaN, infinite, outside [0, 1]) are rejected: the last valid value of
that valve is held (initially 0), a warning is logged at most once per second, the
message still counts as the answer in lockstep. At shutdown the step timing (lateness
p50/p99/max, overruns, dropped steps) is logged.

A solver failure (step size underflow, or more than ``max_solver_steps`` solver steps per
step period) does not stop the plant: it holds the last valid state over the span it could
not integrate (publishing it on the grid as usual), logs once per fault, and integrates on
from that state at the next step; the first step that integrates ends the fault. Health
(timing, rejected duty cycles, solver) goes to ``/diagnostics`` at 1 Hz
(:mod:`epc_ros.nodes.diagnostics`).

Faults (``faults_file``, docs/faults.md): the stepper is a
:class:`~epc_ros.faults.FaultedPlant`; each step applies the fault changes due at t_k, then
publishes through the sensor stage (a dropped sample: no ``/epc/p_ch`` and
``/epc/chamber_pressure``, or no ``/epc/x_pst`` and ``/epc/joint_states``, that step;
``/epc/state`` and the joint velocity stay true), then integrates on with the physical
faults in effect. ``faults.<id>.active`` and ``/epc/fault_events``: :mod:`epc_ros.nodes.faults`.
Without ``faults_file`` none of this runs: the outputs are bit-identical to a plant without it.
"""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass

import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.timer import Timer
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import FluidPressure, JointState
from std_msgs.msg import Float64, Float64MultiArray

from .. import topics
from ..faults import FaultedPlant, load_scenario
from ..io.trace_bag import BAG_EPOCH_NS
from ..models import MODELS, Model, make_model
from ..models.parameters import VALVES, Disturbances, ParameterError, load_parameter_file, split_overrides, valid_duty
from ..schema import setting, validate_settings
from ..simulation import SolverError, Stepper
from ..simulation.simulate import conditions_of
from ..timing.deadlines import DeadlineGrid, DeadlineLoop, InputLatch, Lateness
from ..timing.lockstep import LockstepGate
from ._startwait import START_TIMEOUT_STATUS, StartWait, missing_publishers, node_names, readers_seen
from .base import StoppableNode
from .config import MAX_RATE_HZ, RealtimeConfig
from .diagnostics import SolverHealth, attach_plant
from .faults import FaultInjection, check_overrides
from .messages import multi_array
from .process import run
from .qos import LATEST, QOS

SIM_EPOCH_NS = BAG_EPOCH_NS
"""``/clock`` at t = 0 in ``sim`` mode (2026-01-01T00:00:00Z, as the generated bags)."""

CLOCK_MODES = ("node", "sim")
LOCKSTEP_TOPICS: dict[str, str] = {**topics.DUTY, "x_ref": topics.X_REF}


@dataclass(frozen=True)
class PlantConfig:
    """Start parameters of the plant node (all read-only but ``lockstep_timeout``)."""

    model: str = setting("M0", "model", choices=tuple(MODELS))
    rate_hz: float = setting(1000.0, "step rate", unit="Hz", lo=1.0, hi=MAX_RATE_HZ)
    model_params_file: str = setting("", "YAML parameter overrides (epc_ros.models.parameters.load_parameter_file); "
                                     "its disturbances become the disturbance parameters' defaults")
    clock_mode: str = setting("node", "node (wall clock or /clock of another source) | sim (plant publishes /clock)",
                              choices=CLOCK_MODES)
    lockstep: bool = setting(False, "sim mode: wait for the answer to each step")
    lockstep_inputs: tuple[str, ...] = setting(VALVES, "inputs (valves, x_ref) that answer a step in lockstep",
                                               choices=tuple(LOCKSTEP_TOPICS))
    lockstep_timeout: float = setting(1.0, "lockstep: wall time to wait for an answer", unit="s",
                                      lo=1e-3, hi=3600.0, read_only=False)
    real_time_factor: float = setting(1.0, "sim mode without lockstep: sim s per wall s", lo=1e-3, hi=1e3)
    max_catch_up: int = setting(20, "real time: most late steps computed and published after a stall; a longer "
                                "backlog is integrated in one step (counted as dropped)",
                                unit="steps", lo=1, hi=100_000)
    wait_for_subscribers: int = setting(0, "start stepping once this many nodes read the piston position "
                                        "(epc/x_pst or epc/joint_states), each matched", lo=0, hi=1000)
    start_delay: float = setting(0.0, "wall time between start condition and step 0: lets late readers match "
                                 "(DDS matches the writer side first)", unit="s", lo=0.0, hi=3600.0)
    start_timeout: float = setting(60.0, "most wall time to wait for the start condition (wait_for_subscribers, "
                                   "lockstep peers); then one error line naming what is missing and exit status 3",
                                   unit="s", lo=0.1, hi=86400.0)
    t_end: float = setting(0.0, "stop stepping at this simulated time (0: never)", unit="s", lo=0.0, hi=1e9)
    max_solver_steps: int = setting(1000, "solver steps allowed per step period; beyond, the step fails and the "
                                    "state is held", unit="steps", lo=1, hi=10_000_000)
    faults_file: str = setting("", "fault scenario YAML (docs/faults.md; empty: no faults); its faults get the "
                               "parameters faults.<id>.active")

    def __post_init__(self) -> None:
        validate_settings(self)


class PlantNode(StoppableNode):
    """The EPC plant: model, stepper, duty subscriptions, output publishers, clock."""

    _warm_up_dt = 2e-3  # [s] a throwaway run at start-up: the first call loads the kernels (~0.4 s for M0)

    def __init__(self, **kwargs) -> None:
        super().__init__("epc_plant", **kwargs)
        self.config = cfg = self.declare_config(PlantConfig)
        self.realtime = self.declare_config(RealtimeConfig)
        self.rate_hz = cfg.rate_hz
        self.clock_mode = cfg.clock_mode
        self.lockstep = cfg.lockstep and self.clock_mode == "sim"
        self.gate = LockstepGate(cfg.lockstep_inputs)
        self.t_end = cfg.t_end
        self.rtf = cfg.real_time_factor
        self.max_catch_up = cfg.max_catch_up
        self.max_solver_steps = cfg.max_solver_steps
        self.follows_clock = self.clock_mode == "node" and bool(self.get_parameter("use_sim_time").value)

        # Parameter file first: its disturbances become the disturbance parameters' defaults.
        try:
            overrides = load_parameter_file(cfg.model_params_file) if cfg.model_params_file else {}
        except ValueError as exc:  # ParameterError, or bytes that are not text
            raise ParameterError(f"model_params_file={cfg.model_params_file!r}: {exc}") from None
        p, d_file = split_overrides(overrides)
        d = self.declare_config(Disturbances, d_file)
        model = make_model(cfg.model, p, d)
        scenario = load_scenario(cfg.faults_file) if cfg.faults_file else None  # FaultError: exit 2
        self.faulted = None if scenario is None else FaultedPlant(model, scenario, 1.0 / self.rate_hz)  # its engine
        self.stepper = Stepper(model) if self.faulted is None else self.faulted.stepper
        Stepper(model).advance_to(self._warm_up_dt, np.full(4, 0.5))  # load the compiled kernels now, not at step 1
        self.conditions = conditions_of(model)
        self._pending_model: Model | None = None  # a disturbance change for the stepping thread

        self.u = np.zeros(4)  # held duty cycles [sl, bl, se, be]
        self.latch = InputLatch(self.u)  # real time: duty cycles by receipt time, for the next grid point
        self.n_bad_duty = 0
        self.n_steps = 0  # published steps
        self._k = 0  # grid index in sim mode
        self._dt = 1.0 / self.rate_hz  # [s]
        self._dt_ns = round(1e9 / self.rate_hz)  # /clock step [ns]
        self._t0_ns: int | None = None  # following /clock: clock at the first tick
        self._published_at = 0.0  # wall (monotonic) time of the last lockstep step
        self._started = False
        self._stopped = False
        self._start_ready_at: float | None = None
        self.health = SolverHealth()  # solver record: steps per period, failures, holding
        self.loop: DeadlineLoop | None = None

        self._i_v = model.state_names.index("v_pst")
        self._epoch_ns = SIM_EPOCH_NS  # stamp of step 0 [ns]: /clock's in sim mode, the node clock at the start else
        self.pub_pressure = self.epc_publisher(FluidPressure, topics.CHAMBER_PRESSURE)
        self.pub_joints = self.epc_publisher(JointState, topics.JOINT_STATES)
        self._msg_pressure = FluidPressure()
        self._msg_joints = JointState(name=[topics.PISTON_JOINT], position=[0.0], velocity=[0.0])
        self.pub_state = self.epc_publisher(Float64MultiArray, topics.STATE)
        self.pub_p_ch = self.epc_publisher(Float64, topics.P_CH)
        self.pub_x_pst = self.epc_publisher(Float64, topics.X_PST)
        self.pub_clock = self.epc_publisher(ClockMsg, topics.CLOCK) if self.clock_mode == "sim" else None
        self._msg_state = multi_array(self.stepper.x, ",".join(model.state_names))
        self._msg_p_ch, self._msg_x_pst, self._msg_clock = Float64(), Float64(), ClockMsg()
        qos_in = QOS if self.lockstep else LATEST
        for j, valve in enumerate(VALVES):
            self.epc_subscription(Float64, topics.DUTY[valve], lambda msg, j=j: self._on_duty(j, msg.data), qos_in)  # type: ignore[misc]
        if self.lockstep and "x_ref" in cfg.lockstep_inputs:  # only counted, as an answer
            self.epc_subscription(Float64, topics.X_REF, lambda _msg: self._on_answer("x_ref"))

        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._start_wait = StartWait(self, cfg.start_timeout)
        self._start_timer = self.create_timer(0.01, self._try_start, clock=self._steady)
        self._step_timer: Timer | None = None
        # the fault parameters and events on the graph (None without faults_file)
        self.faults = None if self.faulted is None else FaultInjection(self, self.faulted, self.sim_time)
        check_overrides(self, scenario)
        self.diagnostics = attach_plant(self)
        self.get_logger().info(
            f"{cfg.model} at {self.rate_hz:g} Hz, clock_mode={self.clock_mode}"
            f"{' lockstep' if self.lockstep else ''}, conditions {self.conditions}"
            f"{f', faults {cfg.faults_file} ({len(scenario.faults)})' if scenario else ''}")

    def realtime_request(self) -> RealtimeConfig | None:
        """Real-time scheduling when a thread of ours paces the steps (not lockstep, not /clock)."""
        return None if self.lockstep or self.follows_clock else self.realtime

    # ------------------------------------------------------------ parameters
    def apply_config(self, config: object, changed: set[str]) -> None:
        """Validated changes: a lockstep timeout, or disturbances (the stepping thread swaps
        the model between steps)."""
        if isinstance(config, PlantConfig):
            self.config = config
            return
        assert isinstance(config, Disturbances)
        base = self.stepper.model if self.faulted is None else self.faulted.base
        model = base.with_disturbances(config)
        if self.loop is not None and self.loop.running:
            self._pending_model = model
        else:
            self._set_model(model)
        self.conditions = conditions_of(model)
        self.get_logger().info(f"disturbances now {({k: getattr(config, k) for k in sorted(changed)})}")

    def _set_model(self, model: Model) -> None:
        """A new nominal model for the stepper (with faults: those in effect stay)."""
        if self.faulted is None:
            self.stepper.model = model
        else:
            self.faulted.set_model(model)

    def sim_time(self) -> float:
        """The plant's simulated time now [s]: on the wall-clock grid the time of this wall
        instant, else (lockstep, following /clock, not started) the last step's."""
        if self.loop is not None:
            return (time.monotonic() - self.loop.grid.wall0) * self.loop.grid.rtf
        return self.stepper.t

    # ------------------------------------------------------------ inputs
    def _on_duty(self, j: int, value: float) -> None:
        if valid_duty(value):
            if self.loop is not None:
                self.latch.put(time.monotonic(), j, value)
            else:
                if value != self.u[j] and self._t0_ns is not None:
                    t = self._node_time()  # following /clock: the old value holds until receipt
                    if t > self.stepper.t:
                        self._advance(t)
                self.u[j] = value
        else:
            self.n_bad_duty += 1
            self.get_logger().warning(
                f"rejected duty cycle {VALVES[j]}={value!r} (not in [0, 1]); holding its last valid value",
                throttle_duration_sec=1.0)
        self._on_answer(VALVES[j])

    def _on_answer(self, name: str) -> None:
        """Lockstep: note an answer to the current step; step once all have answered."""
        if self.lockstep and self._started and self.gate.answer(name):
            self._step_sim()

    # ------------------------------------------------------------ stepping
    def start_missing(self) -> list[str]:
        """What the start condition still lacks: ``wait_for_subscribers`` nodes reading the piston
        position, each matched (:meth:`_position_readers`), in lockstep a publisher on each input
        (``lockstep_inputs``); empty once it holds."""
        missing = []
        want = self.config.wait_for_subscribers
        if want and (have := self._position_readers()) < want:
            seen = "; ".join(readers_seen(self, pub) for pub in (self.pub_x_pst, self.pub_joints))
            missing.append(f"piston position: {have} of {want} readers matched ({seen})")
        if self.lockstep:
            missing += missing_publishers(
                self, [self.resolve_topic_name(topics.local(LOCKSTEP_TOPICS[v])) for v in sorted(self.gate.required)])
        return missing

    def _try_start(self) -> None:
        """Wait for the start condition (subscribers, lockstep peers; logged, at most
        ``start_timeout``: then exit status 3), then start stepping."""
        if self._started or self.done:
            return
        now = time.monotonic()
        if missing := self.start_missing():
            self._start_ready_at = None
            if self._start_wait.waiting(missing, now):
                self._start_timer.cancel()
                self.exit_status = START_TIMEOUT_STATUS
                self.done = True
            return
        if self._start_ready_at is None:
            self._start_ready_at = now
            readers = sorted({name for pub in (self.pub_x_pst, self.pub_joints)
                              for name in node_names(self.get_subscriptions_info_by_topic(pub.topic_name))})
            self._start_wait.met(f"piston position read by {', '.join(readers) or 'none'}; "
                                 f"step 0 in {self.config.start_delay:g} s", now)
        if now - self._start_ready_at < self.config.start_delay:
            return
        self._started = True
        self._wall_start = now
        self._start_timer.cancel()
        if self.follows_clock:
            self._step_timer = self.create_timer(1.0 / self.rate_hz, self._tick_clock)
        elif self.lockstep:
            self._step_timer = self.create_timer(0.005, self._check_timeout, clock=self._steady)
            self._step_sim()
        else:
            sys.setswitchinterval(2e-4)  # the stepping thread gets the GIL soon after its deadline
            self.latch = InputLatch(self.u)  # what came before the start holds from step 0
            if self.clock_mode == "node":  # step k is stamped with its deadline on the node clock
                self._epoch_ns = self.get_clock().now().nanoseconds - round((time.monotonic() - now) * 1e9)
            grid = DeadlineGrid(self._dt, now, rtf=self.rtf, max_catch_up=self.max_catch_up)
            self.loop = DeadlineLoop(grid, self._step_realtime, now=time.monotonic, sleep=time.sleep,
                                     on_error=self._stepping_failed)
            self.loop.start("epc_plant_steps")

    def _stepping_failed(self, exc: Exception) -> None:
        """Stepping thread: an unexpected error ended it; the node ends with status 1 (a plant
        that no longer steps must not stay on the graph looking alive)."""
        self.get_logger().fatal(f"stepping thread failed at t={self.stepper.t:.6f} s: {type(exc).__name__}: {exc}")
        self.exit_status = 1
        self.done = True

    def _position_readers(self) -> int:
        """Nodes reading the piston position (epc/x_pst or epc/joint_states), each counted once,
        less the readers the graph shows that have not matched yet (data would not reach them;
        one that never matches, e.g. with an incompatible QoS, is never counted)."""
        nodes: set[tuple[str, str]] = set()
        unmatched = 0
        for pub in (self.pub_x_pst, self.pub_joints):
            seen = self.get_subscriptions_info_by_topic(pub.topic_name)
            unmatched += max(0, len(seen) - pub.get_subscription_count())
            nodes.update((info.node_namespace, info.node_name) for info in seen)
        return max(0, len(nodes) - unmatched)

    def _node_time(self) -> float:
        """Following /clock: simulated time [s] = node clock since the first tick (<= t_end)."""
        assert self._t0_ns is not None  # set on the first tick
        t = (self.get_clock().now().nanoseconds - self._t0_ns) * 1e-9
        return min(t, self.t_end) if self.t_end else t

    def _tick_clock(self) -> None:
        """Following /clock: integrate up to the clock's now."""
        if self._t0_ns is None:
            now_ns = self.get_clock().now().nanoseconds
            if now_ns == 0:  # use_sim_time and no /clock yet
                return
            self._t0_ns = self._epoch_ns = now_ns
        t = self._node_time()
        if t > self.stepper.t or self.n_steps == 0:
            self._advance(t)
            self._publish(self._epoch_ns + round(t * 1e9))
        if self.t_end and self.stepper.t >= self.t_end:
            self._stop_stepping()

    def _step_realtime(self, k: int, t_k: float, _late: float) -> bool:
        """Stepping thread: step k on its deadline (or late, catching up); False to stop."""
        if self.t_end and t_k > self.t_end + 1e-12:
            self._stop_stepping()
            return False
        if self._pending_model is not None:
            self._set_model(self._pending_model)
            self._pending_model = None
        if k > 0:
            self._advance(t_k)  # u: latched at the previous grid point
        self._k = k
        self._publish(self._epoch_ns + k * self._dt_ns)
        assert self.loop is not None  # this runs in its thread
        self.u = self.latch.take_until(self.loop.grid.deadline(k)).copy()
        return True

    def _check_timeout(self) -> None:
        if time.monotonic() - self._published_at > self.config.lockstep_timeout:
            self.get_logger().warning(
                f"lockstep: no answer on {', '.join(self.gate.missing())} within the timeout; stepping on",
                throttle_duration_sec=1.0)
            self._step_sim()

    def _step_sim(self) -> bool:
        """Lockstep: publish step 0, or advance one grid step and publish it."""
        if self.n_steps > 0:
            t_next = (self._k + 1) * self._dt  # k dt as the offline loops have it (not k dt_ns 1e-9)
            if self.t_end and t_next > self.t_end + 1e-12:
                self._stop_stepping()
                return False
            self._advance(t_next)
            self._k += 1
        self.gate.open()
        self._publish(SIM_EPOCH_NS + self._k * self._dt_ns)
        self._published_at = time.monotonic()
        return True

    def _advance(self, t: float) -> None:
        """Integrate to ``t`` [s] with the held duty cycles, within the solver step budget;
        on a solver failure hold the last valid state up to ``t`` (logged once per fault)."""
        t0, n0 = self.stepper.t, self.stepper.n_steps
        periods = max(1, math.ceil((t - t0) * self.rate_hz - 1e-6))
        stepper = self.stepper if self.faulted is None else self.faulted  # the latter: through the input stage
        try:
            stepper.advance_to(t, self.u, max_steps=self.max_solver_steps * periods)
        except SolverError as exc:
            self.stepper.hold_to(t)
            if self.health.fail(str(exc)):
                self.get_logger().error(
                    f"solver failure: {exc}; holding the last valid state (t={self.stepper.t:.6f} s, "
                    f"duty {self.u.tolist()}) until a step integrates again", throttle_duration_sec=1.0)
        else:
            if self.health.ok(self.stepper.n_steps - n0, periods):
                self.get_logger().info(
                    f"solver recovered at t={t:.6f} s ({self.health.failures} failed steps in total)",
                    throttle_duration_sec=1.0)

    @property
    def state(self) -> str:
        """``waiting`` (for the start condition), ``stepping`` or ``stopped`` (t_end)."""
        return "stopped" if self._stopped else "stepping" if self._started else "waiting"

    def _stop_stepping(self) -> None:
        self._stopped = True
        if self._step_timer is not None:
            self._step_timer.cancel()
        self.gate.open()
        if not getattr(self, "_end_logged", False):
            self._end_logged = True
            wall = time.monotonic() - self._wall_start
            self.get_logger().info(f"t_end={self.t_end:g} s reached after {self.n_steps} steps in {wall:.3f} s wall "
                                   f"({self.t_end / wall:.2f}x real time)")

    def _publish(self, stamp_ns: int) -> None:
        """Publish step ``stamp_ns`` [ns]: the stamped p_ch and joint state first (what the
        controller waits for), then the Float64 p_ch and x_pst, /clock (sim mode) and the state
        (the recorder pairs the unstamped ones by count). With faults: the changes due at this
        step first, then the published values (None: that signal's topics skip this step)."""
        p_ch: float | None
        x_pst: float | None
        if self.faults is None:
            x = self.stepper.x
            p_ch, x_pst = self.stepper.model.outputs(x)
        else:
            self.faults.begin_step(self.stepper.t)
            x = self.stepper.x  # after the changes: an M0 coil opened at this step has no current
            p_ch, x_pst = self.faults.plant.publish()
        sec, nanosec = divmod(stamp_ns, 10**9)
        m = self._msg_pressure
        j = self._msg_joints
        if p_ch is not None:
            m.header.stamp.sec, m.header.stamp.nanosec = sec, nanosec
            m.fluid_pressure = float(p_ch)
            self.pub_pressure.publish(m)
        if x_pst is not None:
            j.header.stamp.sec, j.header.stamp.nanosec = sec, nanosec
            j.position[0], j.velocity[0] = x_pst, x[self._i_v]
            self.pub_joints.publish(j)
        if p_ch is not None:
            self._msg_p_ch.data = float(p_ch)
            self.pub_p_ch.publish(self._msg_p_ch)
        if x_pst is not None:
            self._msg_x_pst.data = float(x_pst)
            self.pub_x_pst.publish(self._msg_x_pst)
        if self.pub_clock is not None:
            self._msg_clock.clock.sec, self._msg_clock.clock.nanosec = sec, nanosec
            self.pub_clock.publish(self._msg_clock)
        self._msg_state.data = x.tolist()
        self.pub_state.publish(self._msg_state)
        self.n_steps += 1

    def timing(self) -> Lateness | None:
        """Step timing of the real-time stepping thread (None in the other modes)."""
        return self.loop.log.figures() if self.loop is not None else None

    def finish(self) -> None:
        """Stop the stepping thread; log its timing."""
        if self.loop is not None:
            self.loop.stop()
            self.get_logger().info(f"step timing: {self.loop.log.figures().summary()}, "
                                   f"{self.stepper.n_steps} solver steps, {self.health.failures} failed solver steps; "
                                   f"published {self.n_steps} steps")


def main(args: list[str] | None = None) -> None:
    """Entry point of ``epc-plant`` / ``ros2 run epc_ros plant``."""
    raise SystemExit(run(PlantNode, args))


if __name__ == "__main__":
    main()
