"""In-process delivery between nodes composed in one process (``epc_loop``), as rclcpp's
intra-process communication does in a component container.

A message that one composed node publishes on an EPC topic that another composed node
subscribes reaches that subscription's callback directly: a shallow copy taken at
publication, queued in publication order and handed over by one executor task per batch.
The message still goes to DDS for every reader outside the process (the recorder, probes),
unchanged. Such a subscription has no DDS reader of its own: the DDS path within the process
(delivery into the reader, the executor event, take, conversion to Python) costs about as
much again as the publication itself, for every message. The publishers count their local
subscriptions in ``get_subscription_count`` (start conditions such as ``wait_for_subscribers``
hold as with separate processes). Subscriptions created later (a parameter change) are DDS
subscriptions as usual, and so receive the local publishers' messages through DDS.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence
from typing import Any

from rclpy.node import Node
from rclpy.publisher import Publisher

from .. import topics

BATCH = 256
"""Deliveries per executor callback: timers, services and the stop flag are served between batches."""

Copier = Callable[[Any], Any]


def copier(msgtype: Any) -> Copier:
    """A shallow copy of a message of ``msgtype`` (its ``__slots__``): what a subscriber gets,
    whatever the publisher does with its message object afterwards (0.2 us for a Float64)."""
    slots = tuple(msgtype.__slots__)
    new = msgtype.__new__

    def copy(msg: Any) -> Any:
        out = new(msgtype)
        for name in slots:
            object.__setattr__(out, name, getattr(msg, name))
        return out

    return copy


class LocalDelivery:
    """Links the EPC publishers and subscriptions of ``nodes`` (one process) on the same topic:
    see the module docstring. Build it after the nodes, before they spin."""

    def __init__(self, nodes: Sequence[Node], batch: int = BATCH) -> None:
        self.batch = batch
        self.delivered = 0
        self._queue: deque[tuple[Callable[..., None], Any]] = deque()
        self._busy = False
        published = {pub.topic_name for node in nodes for pub in node.publishers}
        callbacks: dict[str, list[Callable[..., None]]] = {}
        for node in nodes:
            for sub in list(node.subscriptions):
                name = sub.topic_name
                if name in published and _is_epc(name, node):
                    callbacks.setdefault(name, []).append(sub.callback)
                    node.destroy_subscription(sub)
        self.links = {name: len(cbs) for name, cbs in callbacks.items()}
        for node in nodes:
            for pub in node.publishers:
                cbs = callbacks.get(pub.topic_name)
                if cbs:
                    self._link(pub, tuple(cbs))
        self._node = nodes[0]  # whose executor runs the deliveries

    def _link(self, pub: Publisher, callbacks: tuple[Callable[..., None], ...]) -> None:
        """``pub`` publishes to DDS and queues a copy for each of ``callbacks``."""
        dds_publish, dds_count = pub.publish, pub.get_subscription_count
        copy, queue, wake = copier(pub.msg_type), self._queue, self._wake

        def publish(msg: Any) -> None:
            dds_publish(msg)
            if not queue:
                wake()
            mine = copy(msg)
            for callback in callbacks:
                queue.append((callback, mine))

        pub.publish = publish  # type: ignore[method-assign]
        pub.get_subscription_count = lambda: dds_count() + len(callbacks)  # type: ignore[method-assign]

    def _wake(self) -> None:
        if not self._busy:
            self._schedule()

    def _deliver(self) -> None:
        """Executor callback: deliver up to ``batch`` queued messages (in order), and those
        their callbacks publish, then leave the rest to the next callback."""
        queue, n = self._queue, 0
        self._busy = True
        try:
            while queue and n < self.batch:
                callback, msg = queue.popleft()
                callback(msg)
                n += 1
        finally:
            self._busy = False
            self.delivered += n
            if queue:
                self._schedule()

    def _schedule(self) -> None:
        executor = self._node.executor
        assert executor is not None  # messages are published from the executor's callbacks
        executor.create_task(self._deliver)


def _is_epc(resolved: str, node: Node) -> bool:
    """Whether ``resolved`` is an EPC topic (``topics.TYPES``) in ``node``'s namespace."""
    ns = node.get_namespace().rstrip("/")
    return any(resolved == (t if t in topics.GLOBAL else ns + t) for t in topics.TYPES)
