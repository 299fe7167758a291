"""What the nodes share: QoS, message helpers, start-up and signal-safe shutdown."""

from __future__ import annotations

import signal
import sys
import time
from collections.abc import Callable, Iterable, Sequence

import rclpy
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout

from ..models.parameters import ParameterError

QOS = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)
"""QoS of every EPC topic: reliable, keep the last 1000 (no loss at 1 kHz for a 1 s stall)."""

LATEST = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)
"""QoS of a real-time input (controller measurements, set-point): only the latest value
counts, a node that fell behind never works through a backlog of stale samples."""

DISTURBANCES: tuple[str, ...] = ("U_sup", "p_sup", "T_sup", "p_amb", "T_amb")
"""Disturbance symbols that are plant parameters (EPC_MODEL.md)."""


def describe(text: str, *, read_only: bool = False) -> ParameterDescriptor:
    """A parameter descriptor with a description (units in the text)."""
    return ParameterDescriptor(description=text, read_only=read_only)


def multi_array(values: Iterable[float], label: str = "") -> Float64MultiArray:
    """A Float64MultiArray with one dimension named ``label``."""
    data = [float(v) for v in values]
    dim = MultiArrayDimension(label=label, size=len(data), stride=len(data))
    return Float64MultiArray(layout=MultiArrayLayout(dim=[dim], data_offset=0), data=data)


class StoppableNode(Node):
    """A node that can ask :func:`run` to stop (``self.done = True``) and finalise (``finish``)."""

    done: bool = False

    def finish(self) -> None:
        """Called once after spinning ends, with the context still valid (override)."""


def run(make_node: Callable[..., StoppableNode] | Sequence[Callable[..., StoppableNode]],
        args: Sequence[str] | None = None, *, drain_s: float = 0.2) -> int:
    """Spin a node (or several in one process, one executor, as a component container
    would) until SIGINT/SIGTERM or a node's ``done``; then drain queued messages for
    ``drain_s`` [s] of quiet, call each ``finish()`` and shut down. Returns the exit status.

    rclpy's own signal handlers are off: a signal only sets a flag, so the nodes' context
    stays valid for the drain and for ``finish`` (e.g. the evaluator publishing /epc/deviation).
    """
    makers = list(make_node) if isinstance(make_node, Sequence) else [make_node]
    rclpy.init(args=None if args is None else list(args), signal_handler_options=SignalHandlerOptions.NO)
    stop = {"signal": 0}

    def on_signal(signum: int, _frame: object) -> None:
        stop["signal"] = signum

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    status = 0
    nodes: list[StoppableNode] = []
    executor = EventsExecutor()
    try:
        try:
            for make in makers:
                nodes.append(make())
        except (ParameterError, ValueError, InvalidParameterTypeException) as exc:
            print(f"{sys.argv[0]}: error: {exc}", file=sys.stderr)
            return 2
        for node in nodes:
            executor.add_node(node)
        while not stop["signal"] and not any(node.done for node in nodes) and rclpy.ok():
            executor.spin_once(timeout_sec=0.05)
        quiet_since = give_up = time.monotonic()
        give_up += 10.0 * drain_s
        while rclpy.ok() and time.monotonic() - quiet_since < drain_s and time.monotonic() < give_up:
            before = time.monotonic()
            executor.spin_once(timeout_sec=0.01)
            if time.monotonic() - before < 0.009:  # something was handled: not quiet yet
                quiet_since = time.monotonic()
        for node in nodes:
            node.finish()
    except (KeyboardInterrupt, ExternalShutdownException):
        for node in nodes:
            node.finish()
    finally:
        for node in nodes:
            executor.remove_node(node)
            node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown()
        for s, h in old.items():
            signal.signal(s, h)
    return status
