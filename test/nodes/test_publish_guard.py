"""A publish the middleware refuses is counted, logged and survived (no ROS graph needed)."""

from __future__ import annotations

from epc_ros.nodes.base import PublishGuard
from epc_ros.nodes.rclpy_compat import RCLError


class Logger:
    def __init__(self) -> None:
        self.lines: list[str] = []

    def warning(self, text: str) -> None:
        self.lines.append(text)


class Refusing:
    """A publisher whose middleware refuses every other sample, as Fast DDS did under a lagging reader."""

    topic_name = "/epc/state"

    def __init__(self) -> None:
        self.sent: list[int] = []

    def publish(self, msg: int) -> None:
        if msg % 2:
            raise RCLError("Failed to publish: cannot publish data, at /project/src/rmw_publish.cpp:68")
        self.sent.append(msg)


def test_refused_publishes_are_counted_and_the_caller_goes_on():
    log = Logger()
    guard, pub = PublishGuard(log, every=3600.0), Refusing()
    guard.guard(pub)
    for k in range(10):
        pub.publish(k)  # must not raise
    assert pub.sent == [0, 2, 4, 6, 8]
    assert guard.refused == {"/epc/state": 5}
    assert len(log.lines) == 1 and "cannot publish data" in log.lines[0] and "rmw_publish" not in log.lines[0]
    assert guard.summary() == "refused publishes: /epc/state 5"


def test_no_refusal_no_summary():
    guard = PublishGuard(Logger())
    assert guard.summary() == "" and guard.refused == {}
