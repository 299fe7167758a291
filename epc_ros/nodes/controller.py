"""``epc_controller`` (first version, stand-in for the M2-based controller of issue 5).

A PI law on the piston position with valve selection: the command
``c = K_p e + K_i int e dt`` (e = x_ref - x_pst [m]) loads the chamber for c > 0 and
exhausts it for c < 0; ``|c|`` up to 1 opens the small valve (duty ``|c|``), beyond it
the big valve too (duty ``|c| - 1``, both clipped to 1). Inside ``deadband`` all valves
close and the integrator holds.

Timing: the controller answers every plant step, i.e. every pair of new ``/epc/p_ch``
and ``/epc/x_pst`` messages, by publishing all four duty cycles once; the integrator
uses the plant's step ``1 / rate_hz``. So it works in wall-clock runs and as a lockstep
partner of a ``clock_mode:=sim lockstep:=true`` plant, where runs are deterministic.
With ``x_ref_per_step:=true`` (lockstep closed loops) the n-th ``/epc/x_ref`` message is
the set-point of the n-th plant step and the answer waits for it: the pairing is by
count, not by arrival order, so the run is deterministic (``epc_replay`` in lockstep
sends one set-point per step, one step ahead). Otherwise the latest set-point is used.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.parameter import Parameter
from std_msgs.msg import Float64

from .. import topics
from ..models.parameters import VALVES
from ._common import QOS, StoppableNode, describe, run

GAINS = ("K_p", "K_i", "deadband")


class PositionPI:
    """PI position law with small/big valve selection; ``update`` returns [sl, bl, se, be]."""

    def __init__(self, K_p: float, K_i: float, deadband: float) -> None:
        self.K_p, self.K_i, self.deadband = K_p, K_i, deadband
        self.e_int = 0.0  # [m s]

    def update(self, x_ref: float, x_pst: float, dt: float) -> np.ndarray:
        """Duty cycles for set-point ``x_ref`` [m], measured ``x_pst`` [m], step ``dt`` [s]."""
        e = x_ref - x_pst
        if abs(e) <= self.deadband:
            return np.zeros(4)
        self.e_int = float(np.clip(self.e_int + e * dt, -1.0 / max(self.K_i, 1e-12), 1.0 / max(self.K_i, 1e-12)))
        c = self.K_p * e + self.K_i * self.e_int
        small, big = min(1.0, abs(c)), float(np.clip(abs(c) - 1.0, 0.0, 1.0))
        return np.array([small, big, 0.0, 0.0]) if c > 0.0 else np.array([0.0, 0.0, small, big])


class ControllerNode(StoppableNode):
    """Answers each plant step with four duty cycles from the PI law."""

    def __init__(self, **kwargs) -> None:
        super().__init__("epc_controller", **kwargs)
        self.declare_parameter("rate_hz", 1000.0, describe("the plant's step rate [Hz]", read_only=True))
        self.declare_parameter("x_ref", 0.0, describe("set-point until /epc/x_ref arrives [m]"))
        self.declare_parameter("K_p", 3000.0, describe("proportional gain [1/m]"))
        self.declare_parameter("K_i", 10000.0, describe("integral gain [1/(m s)]"))
        self.declare_parameter("deadband", 5e-5, describe("position error with all valves closed [m]"))
        self.declare_parameter("x_ref_per_step", False, describe(
            "lockstep: the n-th /epc/x_ref message is the set-point of the n-th plant step", read_only=True))
        self.dt = 1.0 / float(self.get_parameter("rate_hz").value)
        self.law = PositionPI(*(float(self.get_parameter(g).value) for g in GAINS))
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.x_ref = float(self.get_parameter("x_ref").value)
        self.p_ch = math.nan
        self.x_pst = math.nan
        self._new = {topics.P_CH: False, topics.X_PST: False}
        self.per_step = bool(self.get_parameter("x_ref_per_step").value)
        self._x_refs: deque[float] = deque()  # per-step set-points not yet used
        self._steps_due = 0  # plant steps waiting for their set-point
        self.n_answers = 0
        self.create_subscription(Float64, topics.X_REF, self._on_x_ref, QOS)
        self.create_subscription(Float64, topics.P_CH, lambda m: self._on_output(topics.P_CH, m.data), QOS)
        self.create_subscription(Float64, topics.X_PST, lambda m: self._on_output(topics.X_PST, m.data), QOS)
        self.pubs = [self.create_publisher(Float64, topics.DUTY[v], QOS) for v in VALVES]

    def _on_set_parameters(self, params: Sequence[Parameter]) -> SetParametersResult:
        for p in params:
            if p.name in GAINS:
                if not (isinstance(p.value, float) and math.isfinite(p.value) and p.value >= 0.0):
                    return SetParametersResult(successful=False, reason=f"{p.name} must be a number >= 0")
                setattr(self.law, p.name, p.value)
            elif p.name == "x_ref" and isinstance(p.value, float) and math.isfinite(p.value):
                self.x_ref = p.value
        return SetParametersResult(successful=True)

    def _on_x_ref(self, msg: Float64) -> None:
        if self.per_step:
            self._x_refs.append(msg.data)
            self._answer()
        elif math.isfinite(msg.data):
            self.x_ref = msg.data

    def _on_output(self, topic: str, value: float) -> None:
        if topic == topics.P_CH:
            self.p_ch = value
        else:
            self.x_pst = value
        self._new[topic] = True
        if all(self._new.values()):
            self._new = dict.fromkeys(self._new, False)
            self._steps_due += 1
            self._answer()

    def _answer(self) -> None:
        """Publish the duty cycles of every plant step whose inputs are complete."""
        while self._steps_due and (self._x_refs or not self.per_step):
            if self.per_step:
                x_ref = self._x_refs.popleft()
                self.x_ref = x_ref if math.isfinite(x_ref) else self.x_ref
            self._steps_due -= 1
            duty = self.law.update(self.x_ref, self.x_pst, self.dt) if math.isfinite(self.x_pst) else np.zeros(4)
            for pub, value in zip(self.pubs, duty):
                pub.publish(Float64(data=float(value)))
            self.n_answers += 1


def main(args: list[str] | None = None) -> None:
    """Entry point of ``epc-controller`` / ``ros2 run epc_ros controller``."""
    raise SystemExit(run(ControllerNode, args))


if __name__ == "__main__":
    main()
