"""``epc_controller``: the M2-based position controller as a ROS 2 node.

Subscribes ``/epc/x_ref``, ``/epc/p_ch``, ``/epc/x_pst`` (std_msgs/Float64, m / Pa abs / m);
publishes ``/epc/duty/sl|bl|se|be`` (std_msgs/Float64, [0, 1]). Every ControllerParams field
is a ROS parameter of the same name; a change rebuilds the controller (state reset).

One control step runs on each new x_pst message (the plant publishes p_ch and x_pst
together every step): the controller is then sampled exactly at the plant's rate and with
the freshest measurement, and a stopped plant stops the valves' updates instead of
integrating stale data as a timer would. Time stamps come from the node clock, so
``use_sim_time`` works.

Lockstep closed loops (plant ``clock_mode:=sim lockstep:=true``; ``lockstep:=true`` here):
the time of the n-th plant step is ``n dt``, ``dt = 1 / rate_hz`` (counted, not read from ``/clock``,
whose messages may be taken after the step's outputs), and the n-th ``/epc/p_ch``,
``/epc/x_pst`` and ``/epc/x_ref`` messages belong to step n, the answer waiting for all
three (``epc_replay`` in lockstep
sends one per step, one step ahead). Pairing by count, not by arrival order, makes the
run deterministic.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque

from rcl_interfaces.msg import SetParametersResult
from std_msgs.msg import Float64

from .. import topics
from ..control import ControllerParams, PositionController, replace_params
from ..models.parameters import VALVES, ParameterError
from ._common import QOS, StoppableNode, describe, run


class ControllerNode(StoppableNode):
    """See the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__("epc_controller", **kwargs)
        defaults = ControllerParams()
        for f in dataclasses.fields(ControllerParams):
            self.declare_parameter(f.name, getattr(defaults, f.name))
        self.declare_parameter("lockstep", False, describe(
            "count step times (n / rate_hz) and take the n-th x_ref for step n", read_only=True))
        self.declare_parameter("rate_hz", 1000.0, describe("lockstep: the plant's step rate [Hz]", read_only=True))
        values = {f.name: self.get_parameter(f.name).value for f in dataclasses.fields(ControllerParams)}
        self.params = replace_params(defaults, values)
        self.controller = PositionController(self.params)
        self.lockstep = bool(self.get_parameter("lockstep").value)
        self.rate_hz = float(self.get_parameter("rate_hz").value)
        if not (math.isfinite(self.rate_hz) and self.rate_hz > 0.0):
            raise ParameterError(f"rate_hz={self.rate_hz!r}: must be > 0")
        self._started = False
        self._p_ch: float | None = None
        self._x_ref: float | None = None
        self._x_refs: deque[float] = deque()  # lockstep: set-points of the coming steps
        self._p_chs: deque[float] = deque()  # lockstep: p_ch of steps not yet answered
        self._steps: deque[float] = deque()  # lockstep: x_pst of steps not yet answered
        self.n_steps = 0  # plant steps seen
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.pub = {v: self.create_publisher(Float64, topics.DUTY[v], QOS) for v in VALVES}
        self.create_subscription(Float64, topics.X_REF, self._on_x_ref, QOS)
        self.create_subscription(Float64, topics.P_CH, self._on_p_ch, QOS)
        self.create_subscription(Float64, topics.X_PST, self._on_x_pst, QOS)

    def _on_set_parameters(self, params) -> SetParametersResult:
        known = {f.name for f in dataclasses.fields(ControllerParams)}
        overrides = {p.name: p.value for p in params if p.name in known}
        if not overrides:
            return SetParametersResult(successful=True)
        try:
            new = replace_params(self.params, overrides)
        except ParameterError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.params = new
        self.controller = PositionController(new)
        self._started = False
        return SetParametersResult(successful=True)

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_x_ref(self, msg: Float64) -> None:
        if self.lockstep:
            self._x_refs.append(float(msg.data))
            self._answer_lockstep()
        elif math.isfinite(msg.data):
            self._x_ref = float(msg.data)

    def _on_p_ch(self, msg: Float64) -> None:
        if self.lockstep:
            self._p_chs.append(float(msg.data))
            self._answer_lockstep()
        elif math.isfinite(msg.data):
            self._p_ch = float(msg.data)

    def _on_x_pst(self, msg: Float64) -> None:
        x_pst = float(msg.data)
        if self.lockstep:
            self._steps.append(x_pst)
            self._answer_lockstep()
            return
        if self._p_ch is None or not math.isfinite(x_pst):
            return
        self._control(self._now(), x_pst, self._x_ref)

    def _answer_lockstep(self) -> None:
        """Answer every counted step whose p_ch, x_pst and set-point have all arrived."""
        while self._steps and self._x_refs and self._p_chs:
            x_pst, x_ref, p_ch = self._steps.popleft(), self._x_refs.popleft(), self._p_chs.popleft()
            if math.isfinite(x_ref):
                self._x_ref = x_ref
            if math.isfinite(p_ch):
                self._p_ch = p_ch
            t = self.n_steps * (1.0 / self.rate_hz)  # as the plant's and the offline loop's k dt
            self.n_steps += 1
            if self._p_ch is not None and math.isfinite(x_pst):
                self._control(t, x_pst, self._x_ref)
            else:
                self._publish((0.0, 0.0, 0.0, 0.0))  # an answer is owed even without data

    def _control(self, t: float, x_pst: float, x_ref: float | None) -> None:
        if not self._started:
            self.controller.reset(t, self._p_ch, x_pst)
            self._started = True
        duty = self.controller.update(t, self._p_ch, x_pst, x_pst if x_ref is None else x_ref)
        self._publish(duty)

    def _publish(self, duty) -> None:
        for v, value in zip(VALVES, duty):
            self.pub[v].publish(Float64(data=float(value)))


def main(args: list[str] | None = None) -> None:
    """Console entry point (``epc-controller``, ``ros2 run epc_ros controller``)."""
    raise SystemExit(run(ControllerNode, args))


if __name__ == "__main__":
    main()
