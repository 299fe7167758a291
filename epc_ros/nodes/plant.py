"""``epc_plant``: steps the selected EPC model (M0/M1/M2) from the four duty-cycle topics.

Clock modes (parameter ``clock_mode``):

- ``node`` (default): a timer at ``rate_hz`` on the node clock; each tick integrates the
  model up to the clock's now (time since the first tick), so a late tick loses no
  simulated time, it only makes the next step longer; a duty cycle that changes
  between ticks first integrates up to its receipt time with the old value, so inputs
  take effect when they arrive, not at the next tick. The node clock is the wall clock,
  or ``/clock`` of another source (e.g. ``epc_replay`` with ``publish_clock``) under
  ``use_sim_time:=true``.
- ``sim``: the plant is the time source. It steps on the fixed grid
  ``t_k = k / rate_hz`` and publishes ``/clock`` (``SIM_EPOCH_NS + t_k``) before the step's
  outputs. Without ``lockstep`` a steady wall timer paces the steps at
  ``real_time_factor``; with ``lockstep`` the plant, after publishing step k, advances
  only once it has one new message on each topic of ``lockstep_inputs`` (duty topics by
  valve name, ``x_ref``: the answer to step k) or ``lockstep_timeout`` wall seconds have passed.

Bad duty cycles (NaN, infinite, outside [0, 1]) are rejected: the last valid value of
that valve is held (initially 0), a warning is logged at most once per second, the
message still counts as the answer in lockstep.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import Float64, Float64MultiArray

from .. import topics
from ..io.bags import BAG_EPOCH_NS
from ..models import make_model
from ..models.parameters import VALVES, Disturbances, ParameterError, load_parameter_file, replace, split_overrides
from ..simulation import Stepper
from ..simulation.simulate import conditions_of
from ._common import DISTURBANCES, QOS, StoppableNode, describe, multi_array, run

SIM_EPOCH_NS = BAG_EPOCH_NS
"""``/clock`` at t = 0 in ``sim`` mode (2026-01-01T00:00:00Z, as the generated bags)."""

CLOCK_MODES = ("node", "sim")
LOCKSTEP_TOPICS: dict[str, str] = {**topics.DUTY, "x_ref": topics.X_REF}


def valid_duty(value: float) -> bool:
    """A duty cycle the model may see: a finite number in [0, 1]."""
    return math.isfinite(value) and 0.0 <= value <= 1.0


class PlantNode(StoppableNode):
    """The EPC plant: model, stepper, duty subscriptions, output publishers, clock."""

    def __init__(self, **kwargs) -> None:
        super().__init__("epc_plant", **kwargs)
        ro = {"read_only": True}
        self.declare_parameter("model", "M0", describe("model: M0, M1 or M2", **ro))
        self.declare_parameter("rate_hz", 1000.0, describe("step rate [Hz]", **ro))
        self.declare_parameter("model_params_file", "", describe(
            "YAML parameter overrides (epc_ros.models.parameters.load_parameter_file)", **ro))
        self.declare_parameter("clock_mode", "node", describe("node | sim (plant publishes /clock)", **ro))
        self.declare_parameter("lockstep", False, describe("sim mode: wait for the duty answer to each step", **ro))
        self.declare_parameter("lockstep_inputs", list(VALVES), describe(
            "inputs (valves, x_ref) that answer a step in lockstep", **ro))
        self.declare_parameter("lockstep_timeout", 1.0, describe("lockstep: wall time to wait for an answer [s]"))
        self.declare_parameter("real_time_factor", 1.0, describe("sim mode without lockstep: sim s per wall s"))
        self.declare_parameter("wait_for_subscribers", 0, describe(
            "start stepping once /epc/x_pst has this many subscribers", **ro))
        self.declare_parameter("start_delay", 0.0, describe(
            "wall time between start condition and step 0 [s]: lets late readers match (DDS matches the writer side first)", **ro))
        self.declare_parameter("t_end", 0.0, describe("stop stepping at this simulated time [s] (0: never)", **ro))

        name = self.get_parameter("model").value
        self.rate_hz = float(self.get_parameter("rate_hz").value)
        if not (math.isfinite(self.rate_hz) and self.rate_hz > 0.0):
            raise ParameterError(f"rate_hz={self.rate_hz!r}: must be > 0")
        self.clock_mode = self.get_parameter("clock_mode").value
        if self.clock_mode not in CLOCK_MODES:
            raise ParameterError(f"clock_mode={self.clock_mode!r}: expected one of {', '.join(CLOCK_MODES)}")
        self.lockstep = bool(self.get_parameter("lockstep").value) and self.clock_mode == "sim"
        self.lockstep_inputs = tuple(self.get_parameter("lockstep_inputs").value)
        if not set(self.lockstep_inputs) <= set(LOCKSTEP_TOPICS) or not self.lockstep_inputs:
            raise ParameterError(f"lockstep_inputs={list(self.lockstep_inputs)!r}: expected some of {list(LOCKSTEP_TOPICS)}")
        self.t_end = float(self.get_parameter("t_end").value)

        # Parameter file first: its disturbances become the disturbance parameters' defaults.
        path = self.get_parameter("model_params_file").value
        overrides = load_parameter_file(path) if path else {}
        p, d_file = split_overrides(overrides)
        for sym in DISTURBANCES:
            self.declare_parameter(sym, float(getattr(d_file, sym)), describe(f"disturbance {sym} [SI]"))
        d = replace(Disturbances(), {s: self.get_parameter(s).value for s in DISTURBANCES})
        model = make_model(name, p, d)
        self.stepper = Stepper(model)
        self.conditions = conditions_of(model)
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self.u = np.zeros(4)  # held duty cycles [sl, bl, se, be]
        self.n_bad_duty = 0
        self.n_steps = 0  # published steps
        self._k = 0  # grid index in sim mode
        self._dt = 1.0 / self.rate_hz  # [s]
        self._dt_ns = round(1e9 / self.rate_hz)  # /clock step [ns]
        self._t0_ns: int | None = None  # node mode: clock at the first tick
        self._answered: set[str] = set()
        self._published_at = 0.0  # wall (monotonic) time of the last lockstep step
        self._started = False
        self._start_ready_at: float | None = None

        self.pub_state = self.create_publisher(Float64MultiArray, topics.STATE, QOS)
        self.pub_p_ch = self.create_publisher(Float64, topics.P_CH, QOS)
        self.pub_x_pst = self.create_publisher(Float64, topics.X_PST, QOS)
        self.pub_clock = (self.create_publisher(ClockMsg, topics.CLOCK, QOS)
                          if self.clock_mode == "sim" else None)
        self._state_label = ",".join(model.state_names)
        for j, valve in enumerate(VALVES):
            self.create_subscription(Float64, topics.DUTY[valve],
                                     lambda msg, j=j: self._on_duty(j, msg.data), QOS)
        if self.lockstep and "x_ref" in self.lockstep_inputs:  # only counted, as an answer
            self.create_subscription(Float64, topics.X_REF, lambda _msg: self._on_answer("x_ref"), QOS)

        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._start_timer = self.create_timer(0.01, self._try_start, clock=self._steady)
        self._step_timer = None
        self.get_logger().info(
            f"{name} at {self.rate_hz:g} Hz, clock_mode={self.clock_mode}"
            f"{' lockstep' if self.lockstep else ''}, conditions {self.conditions}")

    # ------------------------------------------------------------ parameters
    def _on_set_parameters(self, params: Sequence[Parameter]) -> SetParametersResult:
        updates = {p.name: p.value for p in params if p.name in DISTURBANCES}
        for p in params:
            if p.name == "lockstep_timeout" and not (isinstance(p.value, float) and p.value > 0.0):
                return SetParametersResult(successful=False, reason="lockstep_timeout must be > 0 [s]")
            if p.name == "real_time_factor" and not (isinstance(p.value, float) and p.value > 0.0):
                return SetParametersResult(successful=False, reason="real_time_factor must be > 0")
        if updates:
            try:
                d = replace(self.stepper.model.d, updates)
            except ParameterError as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            self.stepper.model = self.stepper.model.with_disturbances(d)
            self.conditions = conditions_of(self.stepper.model)
            self.get_logger().info(f"disturbances now {updates}")
        return SetParametersResult(successful=True)

    # ------------------------------------------------------------ inputs
    def _on_duty(self, j: int, value: float) -> None:
        if valid_duty(value):
            if value != self.u[j] and self._t0_ns is not None:
                t = self._node_time()  # node clock: the old value holds until receipt
                if t > self.stepper.t:
                    self.stepper.advance_to(t, self.u)
            self.u[j] = value
        else:
            self.n_bad_duty += 1
            self.get_logger().warning(
                f"rejected duty cycle {VALVES[j]}={value!r} (not in [0, 1]); holding {self.u[j]:g}",
                throttle_duration_sec=1.0)
        self._on_answer(VALVES[j])

    def _on_answer(self, name: str) -> None:
        """Lockstep: note an answer to the current step; step once all have answered."""
        if self.lockstep and self._started and name in self.lockstep_inputs:
            self._answered.add(name)
            if self._answered.issuperset(self.lockstep_inputs):
                self._step_sim()

    # ------------------------------------------------------------ stepping
    def _try_start(self) -> None:
        """Wait for the start condition (subscribers, lockstep peers), then start stepping."""
        if self._started:
            return
        n = int(self.get_parameter("wait_for_subscribers").value)
        ready = self.count_subscribers(topics.X_PST) >= n
        if self.lockstep:
            ready = ready and all(self.count_publishers(LOCKSTEP_TOPICS[v]) >= 1 for v in self.lockstep_inputs)
        if not ready:
            self._start_ready_at = None
            return
        now = time.monotonic()
        if self._start_ready_at is None:
            self._start_ready_at = now
        if now - self._start_ready_at < float(self.get_parameter("start_delay").value):
            return
        self._started = True
        if self.clock_mode == "node":
            self._start_timer.cancel()
            self._step_timer = self.create_timer(1.0 / self.rate_hz, self._tick_node)
        elif self.lockstep:
            self._start_timer.cancel()
            self._step_timer = self.create_timer(0.005, self._check_timeout, clock=self._steady)
            self._step_sim()
        else:
            self._start_timer.cancel()
            self._wall0 = now
            self._publish()  # step 0 at t = 0
            self._step_timer = self.create_timer(1.0 / self.rate_hz, self._tick_paced, clock=self._steady)

    def _node_time(self) -> float:
        """Node clock mode: simulated time [s] = node clock since the first tick (<= t_end)."""
        t = (self.get_clock().now().nanoseconds - self._t0_ns) * 1e-9
        return min(t, self.t_end) if self.t_end else t

    def _tick_node(self) -> None:
        """Node clock mode: integrate up to the clock's now."""
        if self._t0_ns is None:
            now_ns = self.get_clock().now().nanoseconds
            if now_ns == 0:  # use_sim_time and no /clock yet
                return
            self._t0_ns = now_ns
        t = self._node_time()
        if t > self.stepper.t or self.n_steps == 0:
            self.stepper.advance_to(t, self.u)
            self._publish()
        if self.t_end and self.stepper.t >= self.t_end:
            self._stop_stepping()

    def _tick_paced(self) -> None:
        """Sim mode without lockstep: catch up with wall time x real_time_factor (<= 10 steps)."""
        rtf = float(self.get_parameter("real_time_factor").value)
        due = int((time.monotonic() - self._wall0) * rtf * self.rate_hz)
        for _ in range(min(10, max(0, due - self._k))):
            if not self._step_sim():
                break

    def _check_timeout(self) -> None:
        if time.monotonic() - self._published_at > float(self.get_parameter("lockstep_timeout").value):
            missing = [v for v in self.lockstep_inputs if v not in self._answered]
            self.get_logger().warning(
                f"lockstep: no answer on {', '.join(missing)} within the timeout; stepping on",
                throttle_duration_sec=1.0)
            self._step_sim()

    def _step_sim(self) -> bool:
        """Sim mode: publish step 0, or advance one grid step and publish it."""
        if self.n_steps > 0:
            t_next = (self._k + 1) * self._dt  # k dt as the offline loops have it (not k dt_ns 1e-9)
            if self.t_end and t_next > self.t_end + 1e-12:
                self._stop_stepping()
                return False
            self.stepper.advance_to(t_next, self.u)
            self._k += 1
        self._answered.clear()
        self._publish()
        self._published_at = time.monotonic()
        return True

    def _stop_stepping(self) -> None:
        if self._step_timer is not None:
            self._step_timer.cancel()
        self._answered.clear()
        if not getattr(self, "_end_logged", False):
            self._end_logged = True
            self.get_logger().info(f"t_end={self.t_end:g} s reached after {self.n_steps} steps")

    def _publish(self) -> None:
        """Publish /clock (sim mode), then state, p_ch, x_pst of the current step."""
        x = self.stepper.x
        if self.pub_clock is not None:
            t_ns = SIM_EPOCH_NS + self._k * self._dt_ns
            msg = ClockMsg()
            msg.clock.sec, msg.clock.nanosec = divmod(t_ns, 10**9)
            self.pub_clock.publish(msg)
        p_ch, x_pst = self.stepper.model.outputs(x)
        self.pub_state.publish(multi_array(x, self._state_label))
        self.pub_p_ch.publish(Float64(data=float(p_ch)))
        self.pub_x_pst.publish(Float64(data=float(x_pst)))
        self.n_steps += 1


def main(args: list[str] | None = None) -> None:
    """Entry point of ``epc-plant`` / ``ros2 run epc_ros plant``."""
    raise SystemExit(run(PlantNode, args))


if __name__ == "__main__":
    main()
