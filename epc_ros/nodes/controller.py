"""``epc_controller``: the M2-based position controller as a ROS 2 node.

Subscribes ``/epc/x_ref``, ``/epc/p_ch``, ``/epc/x_pst`` (std_msgs/Float64, m / Pa abs / m);
publishes ``/epc/duty/sl|bl|se|be`` (std_msgs/Float64, [0, 1]). Every ControllerParams field
is a ROS parameter of the same name; a change rebuilds the controller (state reset).

One control step runs on each new x_pst message (the plant publishes p_ch and x_pst
together every step): the controller is then sampled exactly at the plant's rate and with
the freshest measurement, and a stopped plant stops the valves' updates instead of
integrating stale data as a timer would. Time stamps come from the node clock, so
``use_sim_time`` works.
"""

from __future__ import annotations

import dataclasses
import math

import rclpy
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from std_msgs.msg import Float64

from ..control import ControllerParams, PositionController, replace_params
from ..models.parameters import ParameterError

VALVES = ("sl", "bl", "se", "be")


class ControllerNode(Node):
    """See the module docstring."""

    def __init__(self, **kwargs) -> None:
        super().__init__("epc_controller", **kwargs)
        defaults = ControllerParams()
        for f in dataclasses.fields(ControllerParams):
            self.declare_parameter(f.name, getattr(defaults, f.name))
        values = {f.name: self.get_parameter(f.name).value for f in dataclasses.fields(ControllerParams)}
        self.params = replace_params(defaults, values)
        self.controller = PositionController(self.params)
        self._started = False
        self._p_ch: float | None = None
        self._x_ref: float | None = None
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.pub = {v: self.create_publisher(Float64, f"/epc/duty/{v}", 10) for v in VALVES}
        self.create_subscription(Float64, "/epc/x_ref", self._on_x_ref, 10)
        self.create_subscription(Float64, "/epc/p_ch", self._on_p_ch, 10)
        self.create_subscription(Float64, "/epc/x_pst", self._on_x_pst, 10)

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
        if math.isfinite(msg.data):
            self._x_ref = float(msg.data)

    def _on_p_ch(self, msg: Float64) -> None:
        if math.isfinite(msg.data):
            self._p_ch = float(msg.data)

    def _on_x_pst(self, msg: Float64) -> None:
        x_pst = float(msg.data)
        if self._p_ch is None or not math.isfinite(x_pst):
            return
        t = self._now()
        if not self._started:
            self.controller.reset(t, self._p_ch, x_pst)
            self._started = True
        x_ref = x_pst if self._x_ref is None else self._x_ref
        duty = self.controller.update(t, self._p_ch, x_pst, x_ref)
        for v, value in zip(VALVES, duty):
            self.pub[v].publish(Float64(data=float(value)))


def main(args: list[str] | None = None) -> None:
    """Console entry point (``epc-controller``, ``ros2 run epc_ros controller``)."""
    rclpy.init(args=args)
    node = ControllerNode()
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()


if __name__ == "__main__":
    main()
