"""The bounded wait of a node for its start condition: readers on its outputs, publishers on
its lockstep inputs. What is missing is named (the nodes seen on each topic), logged every
:data:`LOG_PERIOD`, and after ``start_timeout`` the wait ends with one error line
(``docs/nodes.md``, "Start-up: bounded waits")."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

from rclpy.node import Node

LOG_PERIOD = 5.0
"""[s] between two log lines saying what a node still waits for."""

START_TIMEOUT_STATUS = 3
"""Exit status of a node whose start condition was not met within its ``start_timeout``."""


UNNAMED = "<unnamed>"
"""An endpoint whose node is not known yet (its participant's ros_discovery_info has not arrived)."""


def node_names(infos: Sequence[Any]) -> list[str]:
    """Fully qualified, sorted node names of rclpy ``TopicEndpointInfo``s (:data:`UNNAMED` for
    an endpoint whose node rclpy does not know yet)."""
    return sorted(UNNAMED if i.node_name == "_NODE_NAME_UNKNOWN_" else f"{i.node_namespace.rstrip('/')}/{i.node_name}"
                  for i in infos)


def missing_readers(node: Node, outputs: Sequence[tuple[Any, int]]) -> list[str]:
    """For each (publisher, wanted readers) with fewer matched subscriptions than wanted:
    ``TOPIC: k of n readers matched (on the graph: /a, /b)``; empty when all have enough."""
    out = []
    for pub, want in outputs:
        have = pub.get_subscription_count()
        if have < want:
            seen = ", ".join(node_names(node.get_subscriptions_info_by_topic(pub.topic_name))) or "none"
            out.append(f"{pub.topic_name}: {have} of {want} readers matched (on the graph: {seen})")
    return out


def readers_seen(node: Node, pub: Any) -> str:
    """``TOPIC: k matched, on the graph: /a, /b`` for publisher ``pub`` of ``node``."""
    seen = ", ".join(node_names(node.get_subscriptions_info_by_topic(pub.topic_name))) or "none"
    return f"{pub.topic_name}: {pub.get_subscription_count()} matched, on the graph: {seen}"


def missing_publishers(node: Node, inputs: Sequence[str]) -> list[str]:
    """``TOPIC: no publisher`` for each (resolved) input topic that no node publishes."""
    return [f"{topic}: no publisher" for topic in inputs if node.count_publishers(topic) < 1]


class StartWait:
    """Times a node's wait for its start condition (monotonic seconds, from construction):
    :meth:`waiting` while something is missing, :meth:`met` once all is there."""

    def __init__(self, node: Node, timeout: float, log_period: float | None = None) -> None:
        self._logger = node.get_logger()
        self.timeout = timeout  # [s]
        self.log_period = LOG_PERIOD if log_period is None else log_period  # [s]
        self.since = time.monotonic()
        self._logged_at = self.since
        self.timed_out = False
        self._met_logged = False

    def waiting(self, missing: Sequence[str], now: float | None = None) -> bool:
        """Something is still ``missing``: log it every ``log_period``; True (and one error
        line) once ``timeout`` has passed since the wait began."""
        now = time.monotonic() if now is None else now
        waited = now - self.since
        if waited >= self.timeout:
            self.timed_out = True
            self._logger.error(f"start condition not met within start_timeout={self.timeout:g} s: "
                               f"{'; '.join(missing)}; giving up")
            return True
        if now - self._logged_at >= self.log_period:
            self._logged_at = now
            self._logger.info(f"waiting {waited:.0f} s to start (start_timeout={self.timeout:g} s): "
                              f"{'; '.join(missing)}")
        return False

    def met(self, what: str, now: float | None = None) -> None:
        """The start condition holds (``what`` it was): logged once, with the time waited."""
        if not self._met_logged:
            self._met_logged = True
            now = time.monotonic() if now is None else now
            self._logger.info(f"start condition met after {now - self.since:.1f} s: {what}")
