"""What the nodes share: QoS, typed parameters from config dataclasses, message helpers,
start-up (one-line errors, unique node names) and signal-safe shutdown."""

from __future__ import annotations

import contextlib
import dataclasses
import gc
import os
import re
import signal
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import rclpy
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    NameValidationException,
    ParameterException,
    ParameterUninitializedException,
)
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos_overriding_options import InvalidQosOverridesError, QoSOverridingOptions
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription
from rclpy.task import Future
from sensor_msgs.msg import FluidPressure, JointState
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension, MultiArrayLayout

from .. import topics
from ..schema import C, ParameterError, bounds, build, default_of, refusal, setting, validate_settings
from ..timing.realtime import MAX_PRIORITY, make_realtime
from .rclpy_compat import copy_qos, declare_qos_overrides

QOS = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)
"""QoS of every EPC topic: reliable, keep the last 1000 (no loss at 1 kHz for a 1 s stall)."""

LATEST = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.BEST_EFFORT)
"""QoS of a real-time input (the plant's duty cycles, the controller's measurements and
set-point): only the latest value counts, a node that fell behind never works through a
backlog of stale samples, and a lost sample is replaced by the next one. Best effort, since
a reliable reader delivers in order: behind one lost sample it holds every later one until
the writer's next heartbeat repairs the gap (Fast DDS: every 3 s), and the benchmark saw
controllers act on a set-point 1-3 s stale that way. The writers stay reliable (recorders,
lockstep partners)."""

MESSAGES: dict[str, type] = {topics.FLOAT64: Float64, topics.FLOAT64_MULTI_ARRAY: Float64MultiArray,
                              topics.JOINT_STATE: JointState, topics.FLUID_PRESSURE: FluidPressure}
"""The message class of each EPC topic type (:data:`epc_ros.topics.TYPES`)."""

OVERRIDABLE = QoSOverridingOptions.with_default_policies()
"""Every publisher and subscription takes rclpy's QoS override parameters (history, depth,
reliability): ``-p qos_overrides./epc/x_pst.subscription.reliability:=best_effort``."""

MAX_RATE_HZ = 10_000.0
"""Highest step rate [Hz]: beyond it the per-step overhead of a Python node exceeds the period."""

UNIQUE_NAME_WAIT = 0.5
"""[s] after the nodes are built before they spin: time for discovery to show a node of the same name."""
UNIQUE_NAME_WINDOW = 4.0
"""[s] after the nodes are built during which a node of the same name makes a node refuse to
run (exit 2); a node older than this keeps running and the newcomer refuses (discovery here: 0-3 s)."""

# ------------------------------------------------------------------ typed parameters
def descriptor(f: dataclasses.Field, default: Any) -> ParameterDescriptor:
    """The ROS descriptor of a schema field (:mod:`epc_ros.schema`): description with unit,
    range, choices, read-only."""
    meta = f.metadata
    unit = "" if meta["unit"] in ("", "-") else f" [{meta['unit']}]"
    d = ParameterDescriptor(description=f"{meta['doc']}{unit}", read_only=meta["read_only"])
    rng = bounds(f)
    if rng is not None and isinstance(default, float):
        d.floating_point_range = [FloatingPointRange(from_value=float(rng[0]), to_value=float(rng[1]), step=0.0)]
    elif rng is not None and isinstance(default, int) and not isinstance(default, bool):
        d.integer_range = [IntegerRange(from_value=int(rng[0]), to_value=int(rng[1]), step=1)]
    if meta["choices"]:
        d.additional_constraints = f"one of: {', '.join(meta['choices'])}"
    return d


@dataclass(frozen=True)
class RealtimeConfig:
    """Real-time scheduling of a wall-clock node's process, as ros2_control's controller_manager
    (:mod:`epc_ros.timing.realtime`; read-only)."""

    thread_priority: int = setting(50, "SCHED_FIFO priority of the process's threads on the wall clock, where the "
                                   "process may (root, CAP_SYS_NICE or an rtprio limit); 0: the normal scheduler",
                                   lo=0, hi=MAX_PRIORITY)
    lock_memory: bool = setting(True, "on the wall clock: lock the process's memory (mlockall), where permitted")
    cpu_affinity: tuple[int, ...] = setting((-1,), "on the wall clock: CPUs the process runs on ([-1]: all)")

    def __post_init__(self) -> None:
        validate_settings(self)
        if any(c < -1 for c in self.cpu_affinity) or (-1 in self.cpu_affinity and len(self.cpu_affinity) > 1):
            raise ParameterError(f"cpu_affinity={list(self.cpu_affinity)}: CPU numbers >= 0, or [-1] for all")

    @property
    def cpus(self) -> tuple[int, ...]:
        """The CPUs asked for (empty: all)."""
        return () if self.cpu_affinity == (-1,) else self.cpu_affinity


# ------------------------------------------------------------------ nodes
class StoppableNode(Node):
    """A node that can ask :func:`run` to stop (``self.done = True``) and finalise
    (``finish``); declares its parameters from config dataclasses (:meth:`declare_config`),
    validates changes in the set-parameters callback and applies them after it
    (:meth:`apply_config`); creates EPC topics with namespace-relative names and QoS overrides."""

    done: bool = False
    exit_status: int = 0  # what run() returns once this node is done (e.g. 3: start timeout)
    local_delivery: Any = None
    """The in-process delivery of a composed process (:class:`epc_ros.nodes.intra.LocalDelivery`), if any."""

    def declare_config(self, cls: type[C], defaults: C | None = None) -> C:
        """Declare a parameter per field of ``cls`` (defaults from ``defaults`` or ``cls()``);
        the validated values as a ``cls``. Changes to non-read-only fields later pass
        ``cls`` validation in the set-parameters callback, then reach :meth:`apply_config`."""
        if not hasattr(self, "_configs"):
            self._configs: dict[type, Any] = {}
            self.add_on_set_parameters_callback(self._validate_parameters)
            self.add_post_set_parameters_callback(self._apply_parameters)
        values = {}
        for f in dataclasses.fields(cls):
            value = getattr(defaults, f.name) if defaults is not None else default_of(f)
            value = list(value) if isinstance(value, tuple) else value
            try:
                self.declare_parameter(f.name, value, descriptor(f, value))
            except InvalidParameterTypeException as exc:
                got = re.search(r"to '(.*)' of type '(\w+)', expecting type '(\w+)'", str(exc))
                raise ParameterError(f"{f.name}={got[1]}: expected {got[3].lower()}, got {got[2].lower()}" if got
                                     else str(exc)) from None
            except InvalidParameterValueException as exc:
                got = re.search(r"Invalid parameter value \((.*?)\) for", str(exc))
                raise ParameterError(refusal(f, got[1] if got else "?") if bounds(f) else str(exc)) from None
            try:
                values[f.name] = self.get_parameter(f.name).value
            except ParameterUninitializedException:  # ROS gives an empty list no type
                raise ParameterError(f"{f.name}: no value (an empty list?)") from None
        config = build(cls, values)
        self._configs[cls] = config
        return config

    @property
    def configs(self) -> dict[type, Any]:
        """The node's current configs by class (what its parameters hold, validated)."""
        return dict(getattr(self, "_configs", {}))

    def set_parameters_atomically(self, parameter_list: list[Parameter]) -> SetParametersResult:
        """rclpy's, with its reason for a value of the wrong type (what the parameter services
        answer) naming the parameter: ``U_sup='high': expected double, got string``."""
        result = super().set_parameters_atomically(parameter_list)
        if not result.successful and result.reason.startswith("Wrong parameter type"):
            wrong = [(p, self.get_parameter(p.name).type_) for p in parameter_list if self.has_parameter(p.name)]
            result.reason = "; ".join(f"{p.name}={p.value!r}: expected {t.name.lower()}, got {p.type_.name.lower()}"
                                      for p, t in wrong if p.type_ != t) or result.reason
        return result

    def _updates(self, params: Sequence[Parameter]) -> dict[type, dict[str, Any]]:
        out: dict[type, dict[str, Any]] = {}
        for cls in getattr(self, "_configs", {}):
            names = {f.name for f in dataclasses.fields(cls)}
            mine = {p.name: p.value for p in params if p.name in names}
            if mine:
                out[cls] = mine
        return out

    def _validate_parameters(self, params: Sequence[Parameter]) -> SetParametersResult:
        for cls, values in self._updates(params).items():
            try:
                self.check_config(build(cls, values, self._configs[cls]))
            except (ParameterError, ValueError, TypeError, ArithmeticError) as exc:
                return SetParametersResult(successful=False, reason=str(exc) or type(exc).__name__)
        return SetParametersResult(successful=True)

    def check_config(self, config: Any) -> None:
        """Refuse (raise ParameterError) a config whose fields each pass their ranges but that as a
        whole gives nothing that works (override; called before a change is accepted)."""

    def _apply_parameters(self, params: Sequence[Parameter]) -> None:
        for cls, values in self._updates(params).items():
            self._configs[cls] = new = build(cls, values, self._configs[cls])
            self.apply_config(new, set(values))

    def apply_config(self, config: Any, changed: set[str]) -> None:
        """A config whose fields ``changed`` were set while running, validated (override)."""

    def epc_publisher(self, msgtype: type, topic: str, qos: QoSProfile = QOS) -> Any:
        """A publisher of EPC topic ``topic`` (:func:`epc_ros.topics.local` name), QoS overridable."""
        with _checked_overrides(self, topic, "publisher"):
            return self.create_publisher(msgtype, topics.local(topic), copy_qos(qos),
                                         qos_overriding_options=OVERRIDABLE)

    def epc_subscription(self, msgtype: type, topic: str, callback: Callable[[Any], None],
                         qos: QoSProfile = QOS, *, raw: bool = False) -> Any:
        """A subscription of EPC topic ``topic`` (:func:`epc_ros.topics.local` name), QoS overridable;
        ``raw``: the callback gets the serialised bytes (:mod:`epc_ros.io.cdr` reads them)."""
        with _checked_overrides(self, topic, "subscription"):
            return self.create_subscription(msgtype, topics.local(topic), callback, copy_qos(qos),
                                            qos_overriding_options=OVERRIDABLE, raw=raw)

    def create_publisher(self, *args: Any, **kwargs: Any) -> Any:
        """rclpy's; in a composed process also a publisher of its in-process delivery."""
        pub = super().create_publisher(*args, **kwargs)
        if self.local_delivery is not None:
            self.local_delivery.add_publisher(pub)
        return pub

    def create_subscription(self, *args: Any, **kwargs: Any) -> Any:
        """rclpy's; in a composed process also a subscription of its in-process delivery."""
        sub = super().create_subscription(*args, **kwargs)
        if self.local_delivery is not None:
            self.local_delivery.add_subscription(sub)
        return sub

    def destroy_subscription(self, subscription: Subscription) -> bool:
        """rclpy's; in a composed process its in-process delivery stops first."""
        if self.local_delivery is not None:
            self.local_delivery.remove_subscription(subscription)
        return super().destroy_subscription(subscription)

    def finish(self) -> None:
        """Called once after spinning ends, with the context still valid (override)."""

    def realtime_request(self) -> RealtimeConfig | None:
        """The real-time scheduling this node asks of its process (wall-clock nodes), or None."""
        return None


def overridable_qos(node: Node, topic: str, qos: QoSProfile) -> QoSProfile:
    """A copy of ``qos`` with the node's QoS override parameters for a subscription on EPC
    topic ``topic`` applied (declaring them, as ``create_subscription`` does): for raw
    subscriptions that bypass it (the evaluator's recorder)."""
    profile = copy_qos(qos)
    with _checked_overrides(node, topic, "subscription"):
        declare_qos_overrides(node, node.resolve_topic_name(topics.local(topic)), profile, OVERRIDABLE)
        profile.get_c_qos_profile()  # what the raw subscription is given: a depth beyond a C int fails here
    return profile


QOS_DEPTH_MAX = 2**31 - 1
"""Largest QoS depth override: rclpy hands the depth to rmw as a C int."""


@contextlib.contextmanager
def _checked_overrides(node: Node, topic: str, kind: str) -> Iterator[None]:
    """rclpy's QoS override code fails on an override without a type (``depth:=[]``) with an
    AssertionError or AttributeError, and on a depth beyond a C int with a
    TypeError: an InvalidQosOverridesError naming it instead."""
    try:
        yield
    except (AssertionError, AttributeError, TypeError):
        prefix = f"qos_overrides.{node.resolve_topic_name(topics.local(topic))}.{kind}"
        given = node.get_parameters_by_prefix(prefix)
        untyped = [f"{prefix}.{name}" for name, p in given.items() if p.type_ == Parameter.Type.NOT_SET]
        if untyped:
            raise InvalidQosOverridesError(f"{', '.join(untyped)}: no value (an empty list?)") from None
        depth = given.get("depth")
        if depth is not None and depth.type_ == Parameter.Type.INTEGER and not 0 <= depth.value <= QOS_DEPTH_MAX:
            raise InvalidQosOverridesError(f"{prefix}.depth={depth.value}: must be in [0, {QOS_DEPTH_MAX}]") from None
        raise


def multi_array(values: Iterable[float], label: str = "") -> Float64MultiArray:
    """A Float64MultiArray with one dimension named ``label``."""
    data = [float(v) for v in values]
    dim = MultiArrayDimension(label=label, size=len(data), stride=len(data))
    return Float64MultiArray(layout=MultiArrayLayout(dim=[dim], data_offset=0), data=data)


# ------------------------------------------------------------------ start-up and run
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


def fail(prog: str, exc: BaseException | str) -> int:
    """Print ``prog: error: ...`` (one line) on stderr; exit status 2."""
    print(f"{prog}: error: {exc if isinstance(exc, str) else error_line(exc)}", file=sys.stderr)
    return 2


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
        return fail(prog, error)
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
        return fail(prog, exc)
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
            node.finish()
    except (KeyboardInterrupt, ExternalShutdownException):
        for node in added:
            node.finish()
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
