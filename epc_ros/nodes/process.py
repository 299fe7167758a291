"""Process start and spin of the nodes: ``rclpy.init`` with rcl's argument errors as one
line (exit 2), unique node names on the graph, real-time scheduling, the spin loop and a
signal-safe shutdown (:func:`run`, every node's ``main``)."""

from __future__ import annotations

import gc
import os
import re
import signal
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from rclpy.exceptions import NameValidationException, ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.qos_overriding_options import InvalidQosOverridesError
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future

from ..oneline import fail
from ..timing.realtime import make_realtime
from .base import StoppableNode

UNIQUE_NAME_WAIT = 0.5
"""[s] after the nodes are built before they spin: time for discovery to show a node of the same name."""
UNIQUE_NAME_WINDOW = 4.0
"""[s] after the nodes are built during which a node of the same name makes a node refuse to
run (exit 2); a node older than this keeps running and the newcomer refuses (discovery here: 0-3 s)."""

START_ERRORS = (ParameterException, NameValidationException, InvalidQosOverridesError,
                ValueError, OSError, RuntimeError)
"""What bad user input raises while the nodes are built (ParameterError, BagError and
ProfileError are ValueErrors; rcl's argument errors RuntimeErrors)."""

_RCL_LOCATION = re.compile(r",? at (?:/[^,]*|[\w./-]+\.(?:c|cpp|hpp)):\d+")


def error_line(exc: BaseException) -> str:
    """One line naming the problem: rcl's source locations and prefixes dropped."""
    text = _RCL_LOCATION.sub("", str(exc)).replace("failed to initialize rcl: ", "")
    if type(exc).__name__ == "UnknownROSArgsError":
        text = f"unknown --ros-args flag(s): {text}"
    text = " ".join(text.split()) or type(exc).__name__
    return text


def duplicates(nodes: Sequence[Node]) -> list[str]:
    """Fully qualified names of ``nodes`` that another node on the graph also has."""
    seen = nodes[0].get_node_names_and_namespaces() if nodes else []
    out = []
    for node in nodes:
        me = (node.get_name(), node.get_namespace())
        if sum(1 for entry in seen if tuple(entry) == me) > 1:
            out.append(node.get_fully_qualified_name())
    return out


def _duplicate_message(name: str) -> str:
    return f"another node named {name} is on the graph (rename with -r __node:=NAME or move with -r __ns:=/NS)"


def _init(args: Sequence[str] | None, context: Any) -> Exception | None:
    """rclpy.init; its error, if any. rcl also logs an argument error on fd 2: that copy is
    held back (the caller prints one line), other output passes on."""
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as held:
        os.dup2(held.fileno(), 2)
        try:
            rclpy.init(args=None if args is None else list(args), context=context,
                       signal_handler_options=SignalHandlerOptions.NO)
            error = None
        except (RuntimeError, ValueError) as exc:  # rcl's argument errors; ValueError: a NUL in an argument
            error = exc
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        if error is None:
            held.seek(0)
            sys.stderr.write(held.read().decode(errors="replace"))
    return error


def start(makers: Sequence[type[StoppableNode]], args: Sequence[str] | None,
          prog: str, context: Any = None) -> list[StoppableNode] | int:
    """rclpy.init (``context``, default the global one) and build the nodes; on bad input
    (arguments, parameters, files) one line on stderr and the exit status 2 (the context
    shut down again)."""
    error = _init(args, context)
    if error is not None:
        return fail(prog, error_line(error))
    nodes: list[StoppableNode] = []
    kwargs = {} if context is None else {"context": context}
    try:
        for make in makers:
            node = make.__new__(make)  # kept, so that a constructor that fails can be undone
            try:
                make.__init__(node, **kwargs)
            except BaseException:
                _destroy_half_built(node)
                raise
            nodes.append(node)
    except START_ERRORS as exc:
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=context)
        return fail(prog, error_line(exc))
    return nodes


def _destroy_half_built(node: Node) -> None:
    """Destroy a node whose constructor failed (its rcl node, publishers, rosout logger),
    as far as it got: a later node of the same name in this process then starts clean."""
    try:
        node.destroy_node()
    except Exception:
        pass


def _make_realtime(nodes: Sequence[StoppableNode]) -> None:
    """Apply the nodes' real-time requests to this process (the highest priority asked, memory
    locked if any asks, the first affinity given) and log the outcome in one line."""
    requests = [(node, r) for node in nodes if (r := node.realtime_request()) is not None]
    if not requests:
        return
    priority = max(r.thread_priority for _, r in requests)
    cpus = next((r.cpus for _, r in requests if r.cpus), ())
    status = make_realtime(priority, lock_memory=any(r.lock_memory for _, r in requests), cpu_affinity=cpus)
    log = requests[0][0].get_logger()
    (log.warning if status.notes else log.info)(status.summary())


def _finish(node: StoppableNode) -> None:
    """``node.finish()``, then the count of its refused publishes, if any."""
    node.finish()
    if node.publish_guard.refused:
        node.get_logger().warning(node.publish_guard.summary())


def run(make_node: type[StoppableNode] | Sequence[type[StoppableNode]],
        args: Sequence[str] | None = None, *, drain_s: float = 0.2, prog: str | None = None,
        compose: Callable[[list[StoppableNode]], object] | None = None) -> int:
    """Spin a node (or several in one process, one executor, as a component container
    would) until SIGINT/SIGTERM or a node's ``done``; then drain queued messages for
    ``drain_s`` [s] of quiet, call each ``finish()`` and shut down. Returns the exit status:
    0, 2 for bad input at start-up and for a node whose fully qualified name another node
    on the graph already has (:data:`UNIQUE_NAME_WINDOW`), else a node's ``exit_status``
    (3: its start condition was not met within ``start_timeout``). ``compose``: called with
    the built nodes before they spin (``epc_loop``'s in-process delivery).

    rclpy's own signal handlers are off: a signal only sets a flag, so the nodes' context
    stays valid for the drain and for ``finish`` (e.g. the evaluator publishing /epc/deviation).
    """
    prog = prog or os.path.basename(sys.argv[0]).removesuffix(".py")  # epc-plant, or plant (python -m)
    makers = list(make_node) if isinstance(make_node, Sequence) else [make_node]
    built = start(makers, args, prog)
    if isinstance(built, int):
        return built
    nodes = built
    started_at = time.monotonic()  # the nodes are on the graph (a slow build does not eat the window)
    if compose is not None:
        compose(nodes)
    stop = {"signal": 0}

    def on_signal(signum: int, _frame: object) -> None:
        stop["signal"] = signum

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    status = 0
    executor = EventsExecutor()
    added: list[StoppableNode] = []
    try:
        while time.monotonic() - started_at < UNIQUE_NAME_WAIT and not stop["signal"]:
            if duplicates(nodes):
                break
            time.sleep(0.02)
        if dup := duplicates(nodes):
            return fail(prog, _duplicate_message(dup[0]))
        _make_realtime(nodes)
        gc.collect()
        gc.freeze()  # the start-up's objects (numba, scipy, the nodes) are never traversed again: no long GC pause
        for node in nodes:
            executor.add_node(node)
            added.append(node)
        checked = time.monotonic()
        never: Future[None] = Future()  # spin in C++ for up to 50 ms at a time, not one event per Python call
        while not stop["signal"] and not any(node.done for node in nodes) and rclpy.ok():
            executor.spin_until_future_complete(never, timeout_sec=0.05)
            now = time.monotonic()
            if now - started_at < UNIQUE_NAME_WINDOW and now - checked > 0.1:
                checked = now
                if dup := duplicates(nodes):
                    status = fail(prog, _duplicate_message(dup[0]))
                    break
        quiet_since = give_up = time.monotonic()
        give_up += 10.0 * drain_s
        while rclpy.ok() and time.monotonic() - quiet_since < drain_s and time.monotonic() < give_up:
            before = time.monotonic()
            executor.spin_once(timeout_sec=0.01)
            if time.monotonic() - before < 0.009:  # something was handled: not quiet yet
                quiet_since = time.monotonic()
        for node in nodes:
            _finish(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        for node in added:
            _finish(node)
    finally:
        for node in added:
            executor.remove_node(node)
        for node in nodes:
            node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown()
        for s, h in old.items():
            signal.signal(s, h)
    return status or max(node.exit_status for node in nodes)
