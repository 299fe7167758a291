"""The emulated ECU's trouble codes on the graph: ``/epc/dtc`` (diagnostic_msgs/DiagnosticArray,
on change and at 1 Hz) and the ``~/clear_dtc`` service (std_srvs/Trigger).

One DiagnosticStatus per code the ECU knows: ``name`` the code as a scan tool shows it
(``U0101-87``), ``message`` its meaning, ``level`` ERROR while testFailed, WARN while only
stored (confirmed since the last clear), OK otherwise; ``values``: ``status`` (the ISO 14229-1
status byte, hex), the set status bits by name, ``fdc`` (fault detection counter),
``occurrences``, ``first_failed`` / ``last_failed`` [s, monotonic wall clock of the ECU].
"""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_srvs.srv import Trigger

from .. import topics
from ..ecu import EventMemory, Status, TroubleCode, dtc_text
from .base import StoppableNode

QOS = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
"""Reliable, and the latest list kept for a late-joining reader (a scan tool plugged in later)."""
PERIOD = 1.0
"""[s] the list again (J1939 DM1's rate), besides on every change."""

OK, WARN, ERROR = b"\x00", b"\x01", b"\x02"


def code_status(code: TroubleCode, hardware_id: str) -> DiagnosticStatus:
    """One code as a DiagnosticStatus."""
    level = ERROR if code.active else WARN if code.status & Status.CONFIRMED_DTC else OK
    bits = [str(b.name).lower() for b in Status if code.status & b]
    values = [("status", f"0x{int(code.status):02X}"), ("bits", " ".join(bits)), ("fdc", str(code.fdc)),
              ("occurrences", str(code.occurrences)),
              ("first_failed", "" if code.first_failed is None else f"{code.first_failed:.6f}"),
              ("last_failed", "" if code.last_failed is None else f"{code.last_failed:.6f}")]
    return DiagnosticStatus(level=level, name=dtc_text(code.spec.number), message=code.spec.meaning,
                            hardware_id=hardware_id, values=[KeyValue(key=k, value=v) for k, v in values])


class DtcPublisher:
    """``/epc/dtc`` of ``memory`` on :meth:`update` when something changed and every PERIOD;
    the clear service (a fault still present qualifies again at its monitor's next check)."""

    def __init__(self, node: StoppableNode, memory: EventMemory) -> None:
        self.node, self.memory = node, memory
        self._hardware_id = node.get_fully_qualified_name()
        self._pub = node.epc_publisher(DiagnosticArray, topics.DTC, QOS)
        self._srv = node.create_service(Trigger, "~/clear_dtc", self._clear)
        self._timer = node.create_timer(PERIOD, self.publish, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.n_published = 0

    def update(self) -> None:
        """Publish now if any code's status changed since the last call."""
        if self.memory.take_changed():
            self.publish()

    def publish(self) -> None:
        msg = DiagnosticArray(status=[code_status(c, self._hardware_id)
                                      for c in sorted(self.memory.codes.values(), key=lambda c: c.spec.number)])
        msg.header.stamp = self.node.get_clock().now().to_msg()
        self._pub.publish(msg)
        self.n_published += 1

    def _clear(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        n = self.memory.clear()
        self.node.get_logger().info(f"trouble codes cleared ({n} confirmed)")
        self.update()
        response.success, response.message = True, f"cleared {n} confirmed trouble codes"
        return response
