"""In-process delivery between the nodes of one process (``epc_loop``), as rclcpp's
intra-process communication in a component container.

DDS in the process ignores its own endpoints (Fast DDS participant property
``fastdds.ignore_local_endpoints``, profile :data:`PROFILE`, set by :func:`use_profile` before
rclpy starts): every publisher and subscription keeps its DDS endpoint, so the graph is what
separate processes would show and messages from other processes arrive as before, but DDS
carries nothing from a publisher of the process to a subscription of the process.
:class:`LocalDelivery` does: a message published in the process goes to DDS (the readers in
other processes: recorder, probes) and to every subscription of the process on that topic, as
a copy taken at publication, queued in publication order and handed over by one executor task
per :data:`BATCH` messages. A publisher without readers in other processes publishes nothing to
DDS (:class:`OutsideReaders`: the main job's recorder reads neither ``/epc/joint_states`` nor
``/epc/chamber_pressure``); a Float64 goes to DDS as its CDR bytes
(:func:`epc_ros.io.cdr.float64`). DDS's own delivery into a reader of the same process costs
about 10 us per message on the publishing thread (measured here: 14 us a publish with one such
reader, 4 us with none), its take and conversion to Python as much again.

A publisher's ``get_subscription_count`` includes the process's subscriptions on its topic
(start conditions count them as with separate processes). Publishers and subscriptions
created or destroyed later are followed (:class:`~epc_ros.nodes.base.StoppableNode` tells).
DDS services between nodes of the process would not connect (the composed nodes call none).
With another RMW, or a profile file of the user's, the check at start-up finds the process's
endpoints matched: then DDS delivers everything, as before, and LocalDelivery stays out.
"""

from __future__ import annotations

import copy
import math
import os
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, MutableMapping, Sequence
from pathlib import Path
from time import monotonic
from typing import Any

from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.serialization import serialize_message
from rclpy.subscription import Subscription
from std_msgs.msg import Empty, Float64

from ..io.cdr import float64
from .base import StoppableNode
from .rclpy_compat import takes_message_info

PROFILE = Path(__file__).with_name("intra_process.xml")
"""Fast DDS profile: the process's endpoints never match each other."""
PROFILE_VARIABLES = ("FASTDDS_DEFAULT_PROFILES_FILE", "FASTRTPS_DEFAULT_PROFILES_FILE")

READERS_PERIOD = 0.01
"""[s] a publisher counts its readers in other processes again after this long (the count costs
about as much as a publish without readers): it publishes to DDS only while there are any, so a
reader that matched is served within this time."""

BATCH = 256
"""Deliveries per executor task: timers, services and the stop flag are served between batches."""

_PRIMITIVES = frozenset({"boolean", "byte", "char", "octet", "float", "double", "int8", "uint8", "int16", "uint16",
                         "int32", "uint32", "int64", "uint64", "string", "wstring"})

Receiver = Callable[[Any], None]


def use_profile(environ: MutableMapping[str, str] = os.environ) -> bool:
    """Before rclpy starts: let Fast DDS load :data:`PROFILE`, unless another RMW is selected or
    a profile file is set already, and publish asynchronously unless ``RMW_FASTRTPS_PUBLICATION_MODE``
    says otherwise (a DDS thread sends to the other processes: the nodes' thread, which runs
    the lockstep loop, only queues; measured: 250-310 instead of 460-475 us of its CPU per
    step); True if the profile will be loaded."""
    if not environ.get("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp").startswith("rmw_fastrtps"):
        return False
    environ.setdefault("RMW_FASTRTPS_PUBLICATION_MODE", "ASYNCHRONOUS")
    if any(environ.get(name) for name in PROFILE_VARIABLES) or not PROFILE.is_file():
        return False
    environ[PROFILE_VARIABLES[0]] = str(PROFILE)
    return True


def local_endpoints_ignored(node: Node) -> bool:
    """Whether DDS leaves the endpoints of ``node``'s process unmatched (it matches them at
    creation: a private publisher and subscription tell at once)."""
    name = f"/_epc_intra_check_{os.getpid()}"
    pub = node.create_publisher(Empty, name, 1)
    sub = node.create_subscription(Empty, name, lambda _msg: None, 1)
    try:
        return pub.get_subscription_count() == 0
    finally:
        node.destroy_subscription(sub)
        node.destroy_publisher(pub)


def copier(msgtype: Any) -> Callable[[Any], Any]:
    """A copy of a message of ``msgtype`` that later changes to the publisher's object do not
    reach: of its slots for a message of primitive fields (0.2 us for a Float64), else deep."""
    if not all(t.partition("<")[0] in _PRIMITIVES for t in msgtype.get_fields_and_field_types().values()):
        return copy.deepcopy
    slots = tuple(msgtype.__slots__)
    new = msgtype.__new__

    def shallow(msg: Any) -> Any:
        out = new(msgtype)
        for name in slots:
            object.__setattr__(out, name, getattr(msg, name))
        return out

    return shallow


class OutsideReaders:
    """Whether a publisher has readers in other processes (``count``: its DDS count, which
    leaves the process's own out), counted again at most every ``period`` [s]."""

    def __init__(self, count: Callable[[], int], period: float = READERS_PERIOD,
                 clock: Callable[[], float] = monotonic) -> None:
        self.count, self.period, self.clock = count, period, clock
        self._n, self._at = 0, -math.inf

    def any(self) -> bool:
        """True while the latest count found a reader."""
        now = self.clock()
        if now - self._at >= self.period:
            self._n, self._at = self.count(), now
        return self._n > 0


def receiver(sub: Subscription) -> tuple[Receiver, bool]:
    """What a local message goes to for ``sub`` and whether as bytes (a raw subscription)."""
    callback: Callable[..., None] = sub.callback
    if sub.raw:
        return callback, True
    if takes_message_info(sub):
        def with_info(msg: Any) -> None:
            now = time.time_ns()
            callback(msg, {"source_timestamp": now, "received_timestamp": now,
                           "publication_sequence_number": None, "reception_sequence_number": None})
        return with_info, False
    return callback, False


class LocalDelivery:
    """Carries the messages between the publishers and subscriptions of ``nodes`` (one process,
    one executor): see the module docstring. Build it after the nodes, before they spin."""

    def __init__(self, nodes: Sequence[StoppableNode], batch: int = BATCH) -> None:
        self.batch = batch
        self.delivered = 0  # messages handed to a subscription
        self._node = nodes[0]  # whose executor runs the deliveries
        self._queue: deque[tuple[Receiver, Any]] = deque()
        self._lock = threading.Lock()  # queue and flag: a stepping thread may publish too
        self._scheduled = False  # a delivery task is pending or running
        self._receivers: dict[str, list[tuple[Subscription, Receiver, bool]]] = {}
        self.active = local_endpoints_ignored(nodes[0])
        if not self.active:
            nodes[0].get_logger().info("DDS matches this process's own endpoints (another RMW or DDS profile): "
                                       "it delivers between the nodes, no in-process delivery")
            return
        for node in nodes:
            for sub in node.subscriptions:
                self.add_subscription(sub)
        for node in nodes:
            for pub in node.publishers:
                self.add_publisher(pub)
            node.local_delivery = self  # told of endpoints created later (StoppableNode)

    # ------------------------------------------------------------ endpoints
    def add_subscription(self, sub: Subscription) -> None:
        """Deliver the process's messages on ``sub``'s topic to it."""
        receive, raw = receiver(sub)
        self._receivers.setdefault(sub.topic_name, []).append((sub, receive, raw))

    def remove_subscription(self, sub: Subscription) -> None:
        """``sub`` is being destroyed: nothing more for it (queued messages included)."""
        entries = self._receivers.get(sub.topic_name, [])
        gone = [receive for s, receive, _ in entries if s is sub]
        entries[:] = [e for e in entries if e[0] is not sub]
        with self._lock:
            kept = [e for e in self._queue if not any(e[0] is receive for receive in gone)]
            self._queue.clear()
            self._queue.extend(kept)

    def add_publisher(self, pub: Publisher) -> None:
        """``pub`` publishes to DDS and queues a copy for each subscription of the process on its topic."""
        entries = self._receivers.setdefault(pub.topic_name, [])
        dds_publish, dds_count = pub.publish, pub.get_subscription_count
        snapshot, queue, lock = copier(pub.msg_type), self._queue, self._lock

        outside = OutsideReaders(dds_count)
        as_bytes = pub.msg_type is Float64 and sys.byteorder == "little"  # the bytes rclpy would send

        def publish(msg: Any) -> None:
            if outside.any():
                dds_publish(float64(msg.data) if as_bytes else msg)
            if not entries:
                return
            mine, cdr = snapshot(msg), None
            with lock:
                for _sub, receive, raw in entries:
                    if raw and cdr is None:
                        cdr = serialize_message(msg)
                    queue.append((receive, cdr if raw else mine))
                start, self._scheduled = not self._scheduled, True
            if start:
                self._schedule()

        pub.publish = publish  # type: ignore[method-assign]
        pub.get_subscription_count = lambda: dds_count() + len(entries)  # type: ignore[method-assign]

    # ------------------------------------------------------------ delivery
    def _schedule(self) -> None:
        executor = self._node.executor
        if executor is None:  # not spinning yet: deliver now
            self._deliver()
        else:
            executor.create_task(self._deliver)

    def _deliver(self) -> None:
        """Executor task: up to ``batch`` queued messages (in order, with those their callbacks
        publish meanwhile); the rest goes to the next task."""
        lock = self._lock
        for _ in range(self.batch):
            with lock:
                if not self._queue:
                    self._scheduled = False
                    return
                receive, msg = self._queue.popleft()
            receive(msg)
            self.delivered += 1
        with lock:
            if not self._queue:
                self._scheduled = False
                return
        self._schedule()
