"""Helpers for headless integration tests of the EPC nodes (pytest or plain Python).

>>> with EpcGraph() as g:                                  # own context, own domain id
...     plant = g.add(PlantNode, model="M1", clock_mode="sim", lockstep=True)
...     g.add(ReplayNode, file="duty.csv", lockstep=True)    # answers every step
...     probe = g.probe()                                     # records every EPC topic
...     g.wait_for(lambda: probe.count(topics.X_PST) > 500)
...     t, p_ch, x_pst = probe.outputs(rate_hz=1000.0)

Nodes run in-process (``add``: one ``rclpy.Context``, an executor thread) or as
subprocesses (``spawn``: ``python -m epc_ros.nodes.<name> --ros-args -p ...``), all on
an isolated loopback domain (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, a domain id
from :func:`free_domain_id`). Leaving the ``with`` block stops subprocesses (SIGINT, then
SIGKILL) and tears the context down. :func:`epc_graph` is the same as a pytest fixture.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray

from . import topics
from .models.parameters import VALVES
from .nodes._startwait import node_names
from .nodes.base import StoppableNode
from .nodes.messages import MESSAGES
from .nodes.qos import QOS

_used: set[int] = set()


def free_domain_id(low: int | None = None, high: int | None = None) -> int:
    """A domain id in [low, high] not yet used by this process (pid-seeded, random).

    The default range is 100-230, or ``EPC_ROS_TEST_DOMAINS="LOW-HIGH"`` so that test runs
    sharing a machine keep to disjoint domains.
    """
    env_low, _, env_high = os.environ.get("EPC_ROS_TEST_DOMAINS", "100-230").partition("-")
    low = int(env_low) if low is None else low
    high = int(env_high) if high is None else high
    rng = random.Random(os.getpid() * 7919 + time.monotonic_ns())
    while True:
        d = rng.randint(low, high)
        if d not in _used or len(_used) > high - low:
            _used.add(d)
            return d


def ros_args(params: Mapping[str, Any]) -> list[str]:
    """``--ros-args -p name:=value ...`` for ``params`` (bools, numbers, strings, lists)."""
    def text(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float):
            return repr(v)
        if isinstance(v, (list, tuple)):
            return "[" + ",".join(text(x) for x in v) + "]"
        return str(v)
    out = ["--ros-args"]
    for k, v in params.items():
        out += ["-p", f"{k}:={text(v)}"]
    return out


class Probe(Node):
    """Test client: records EPC topics (values in receipt order) and publishes inputs, in
    its ``namespace`` (keys: the contract names, ``topics.X_PST`` ...)."""

    def __init__(self, *, context: Context, name: str = "epc_probe",
                 record: Sequence[str] | None = None, namespace: str = "") -> None:
        super().__init__(name, context=context, namespace=namespace)
        self._lock = threading.Lock()
        self.messages: dict[str, list] = {t: [] for t in topics.TYPES}
        self.received_at: dict[str, list[float]] = {t: [] for t in topics.TYPES}  # monotonic [s]
        self.stamps: dict[str, list[int]] = {t: [] for t in topics.TYPES}  # header.stamp [ns] (stamped types)
        for topic, msgtype in topics.TYPES.items():
            if record is not None and topic not in record:
                continue
            self.create_subscription(MESSAGES[msgtype], topics.local(topic), lambda m, t=topic: self._on(t, m), QOS)
        self.duty_pubs = {v: self.create_publisher(Float64, topics.local(topics.DUTY[v]), QOS) for v in VALVES}
        self.x_ref_pub = self.create_publisher(Float64, topics.local(topics.X_REF), QOS)
        self.sent: dict[str, int] = dict.fromkeys((*topics.DUTY.values(), topics.X_REF), 0)

    def _on(self, topic: str, msg: Any) -> None:
        if isinstance(msg, Float64):
            value = msg.data
        elif isinstance(msg, Float64MultiArray):
            value = np.asarray(msg.data, float)
        else:  # stamped: JointState (x_pst) or FluidPressure (p_ch)
            value = msg.position[0] if isinstance(msg, JointState) else msg.fluid_pressure
            with self._lock:
                self.stamps[topic].append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)
        with self._lock:
            self.messages[topic].append(value)
            self.received_at[topic].append(time.monotonic())

    def count(self, topic: str) -> int:
        """Messages received on ``topic`` so far."""
        with self._lock:
            return len(self.messages[topic])

    def array(self, topic: str) -> np.ndarray:
        """Values received on ``topic`` (1-D for Float64, rows for Float64MultiArray)."""
        with self._lock:
            vals = list(self.messages[topic])
        if not vals:
            return np.zeros(0)
        return np.vstack(vals) if isinstance(vals[0], np.ndarray) else np.asarray(vals, float)

    def series(self, topic: str) -> tuple[np.ndarray, np.ndarray]:
        """(receipt times [s, monotonic], values) of the messages on ``topic``, one snapshot."""
        with self._lock:
            t, vals = list(self.received_at[topic]), list(self.messages[topic])
        return np.asarray(t, float), np.asarray(vals, float)

    def stamped(self, topic: str) -> tuple[np.ndarray, np.ndarray]:
        """(header stamps [ns], values) of a stamped topic (``topics.JOINT_STATES``: x_pst,
        ``topics.CHAMBER_PRESSURE``: p_ch), one snapshot."""
        with self._lock:
            n = len(self.stamps[topic])
            stamps, vals = list(self.stamps[topic]), list(self.messages[topic][:n])
        return np.asarray(stamps, np.int64), np.asarray(vals, float)

    def outputs(self, rate_hz: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, p_ch, x_pst) of a sim-mode plant: step k at ``t = k / rate_hz``."""
        p, x = self.array(topics.P_CH), self.array(topics.X_PST)
        n = min(p.size, x.size)
        return np.arange(n) / rate_hz, p[:n], x[:n]

    def publish_duty(self, sl: float, bl: float, se: float, be: float) -> None:
        """Publish the four duty cycles once."""
        for v, value in zip(VALVES, (sl, bl, se, be)):
            self.duty_pubs[v].publish(Float64(data=float(value)))
            self.sent[topics.DUTY[v]] += 1

    def publish_x_ref(self, x_ref: float) -> None:
        """Publish a position set-point [m] once."""
        self.x_ref_pub.publish(Float64(data=float(x_ref)))
        self.sent[topics.X_REF] += 1


class Recorder:
    """Items received on one topic, thread-safe: ``items`` (a snapshot), ``last``, ``wait_for``."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._items: list[Any] = []

    def extend(self, items: list[Any]) -> None:
        with self._lock:
            self._items.extend(items)

    @property
    def items(self) -> list[Any]:
        with self._lock:
            return list(self._items)

    @property
    def last(self) -> Any:
        """The newest item (None before the first)."""
        with self._lock:
            return self._items[-1] if self._items else None

    def wait_for(self, predicate: Callable[[list[Any]], bool], timeout: float = 10.0) -> bool:
        """Whether ``predicate(items)`` became true within ``timeout`` [s]."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate(self.items):
                return True
            time.sleep(0.01)
        return predicate(self.items)


class EpcGraph:
    """An isolated ROS 2 graph for one test: own context and domain, in-process nodes on an
    executor thread, subprocess nodes with the same environment."""

    def __init__(self, domain_id: int | None = None) -> None:
        self.domain_id = free_domain_id() if domain_id is None else domain_id
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        self.env = {**os.environ, "ROS_DOMAIN_ID": str(self.domain_id),
                    "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "PYTHONUNBUFFERED": "1"}
        self.context = Context()
        rclpy.init(context=self.context, domain_id=self.domain_id,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.executor = EventsExecutor(context=self.context)
        self.nodes: list[Node] = []
        self.processes: list[subprocess.Popen] = []
        self._parameter_clients: dict[str, AsyncParameterClient] = {}
        self._running = True
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        try:
            while self._running and self.context.ok():
                self.executor.spin_once(timeout_sec=0.05)
        except Exception:  # context shut down under us
            pass

    def add(self, node_class: Callable[..., Node], *, namespace: str | None = None, **params: Any) -> Node:
        """Create ``node_class`` in this graph's context (in ``namespace``) with ``params`` as overrides."""
        overrides = [Parameter(k, value=list(v) if isinstance(v, tuple) else v) for k, v in params.items()]
        ns = {} if namespace is None else {"namespace": namespace}
        node = node_class(context=self.context, parameter_overrides=overrides, **ns)
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def probe(self, name: str = "epc_probe", record: Sequence[str] | None = None, namespace: str = "") -> Probe:
        """A :class:`Probe` on this graph recording ``record`` (default: every EPC topic) in ``namespace``."""
        node = Probe(context=self.context, name=name, record=record, namespace=namespace)
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def spawn(self, name: str, params: Mapping[str, Any] | None = None, *, namespace: str | None = None,
              extra_args: Sequence[str] = (), stdout: Any = subprocess.PIPE,
              prefix: Sequence[str] = ()) -> subprocess.Popen:
        """Start node ``name`` (plant, controller, evaluator, replay, loop) as a subprocess
        (``-r __ns:=namespace`` with ``namespace``; stderr joins stdout; ``prefix``: a command
        that runs it, e.g. ``chrt -f 50``)."""
        ns = [] if namespace is None else ["-r", f"__ns:={namespace}"]
        cmd = [*prefix, sys.executable, "-m", f"epc_ros.nodes.{name}", *ros_args(params or {}), *ns, *extra_args]
        proc = subprocess.Popen(cmd, env=self.env, stdout=stdout, stderr=subprocess.STDOUT, text=True)
        self.processes.append(proc)
        return proc

    @staticmethod
    def stop(proc: subprocess.Popen, sig: int = signal.SIGINT, timeout: float = 15.0) -> int:
        """Send ``sig`` to a subprocess and wait for it (SIGKILL after ``timeout`` [s])."""
        if proc.poll() is None:
            proc.send_signal(sig)
            try:
                proc.wait(timeout)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        return proc.returncode

    def wait_for(self, predicate: Callable[[], bool], timeout: float = 10.0, poll: float = 0.01) -> bool:
        """Poll ``predicate`` until true or ``timeout`` [s] (wall) elapsed; returns its last value."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return True
            time.sleep(poll)
        return bool(predicate())

    def wait_matched(self, publishers: Sequence[Any], n: int = 1, timeout: float = 20.0,
                     settle: float = 0.5) -> bool:
        """Wait until each publisher has ``n`` subscriptions, then ``settle`` [s] more: the
        writer side matches before the reader side, and a volatile reader drops what comes
        before it has matched."""
        ok = self.wait_for(lambda: all(p.get_subscription_count() >= n for p in publishers), timeout)
        time.sleep(settle)
        return ok

    def readers(self, topic: str) -> list[str]:
        """Fully qualified names of the nodes subscribing ``topic``, as this process sees the graph."""
        node = self.nodes[0] if self.nodes else self.probe()
        return node_names(node.get_subscriptions_info_by_topic(topic))

    def report(self, procs: Mapping[str, subprocess.Popen], topics_: Sequence[str] = ()) -> str:
        """What a failed start looks like: the nodes on the graph, the readers of ``topics_``, and
        for each of ``procs`` (stopped now, if still running) its exit status and output."""
        node = self.nodes[0] if self.nodes else self.probe()
        lines = [f"domain {self.domain_id}; nodes on the graph: {', '.join(sorted(node.get_node_names())) or 'none'}"]
        lines += [f"readers of {t}: {', '.join(self.readers(t)) or 'none'}" for t in topics_]
        for name, proc in procs.items():
            running = proc.poll() is None
            status = self.stop(proc)
            out = proc.stdout.read() if proc.stdout is not None else ""
            lines.append(f"--- {name} ({'stopped by the report, ' if running else ''}exit {status}):\n{out.rstrip()}")
        return "\n".join(lines)

    def wait_started(self, ready: Callable[[], bool], procs: Mapping[str, subprocess.Popen],
                     what: str, topics_: Sequence[str] = (), timeout: float = 60.0) -> None:
        """Wait until ``ready()`` (e.g. the probe has an x_pst); if a process of ``procs`` exits or
        ``timeout`` [s] passes first, raise an AssertionError saying ``what`` did not happen, with
        :meth:`report` (the graph, the readers of ``topics_``, each process's output)."""
        end = time.monotonic() + timeout
        while not ready():
            exited = [name for name, proc in procs.items() if proc.poll() is not None]
            if exited or time.monotonic() > end:
                why = f"{', '.join(exited)} exited" if exited else f"not within {timeout:g} s"
                raise AssertionError(f"{what}: {why}\n{self.report(procs, topics_)}")
            time.sleep(0.01)

    def count_subscribers(self, topic: str) -> int:
        """Subscribers of ``topic`` in the graph (as seen from this process)."""
        node = self.nodes[0] if self.nodes else self.probe()
        return node.count_subscribers(topic)

    def _parameter_call(self, node_name: str, call: str, arg: Any, timeout: float) -> Any:
        """``AsyncParameterClient.<call>(arg)`` on node ``node_name``; its response. One client per
        node name (rclpy cannot destroy one: a client per call would pile up service clients)."""
        if node_name not in self._parameter_clients:
            self._parameter_clients[node_name] = AsyncParameterClient(self.nodes[0] if self.nodes else self.probe(),
                                                                      node_name)
        client = self._parameter_clients[node_name]
        if not client.wait_for_services(timeout_sec=timeout):
            raise TimeoutError(f"{node_name}: parameter services not available")
        future = getattr(client, call)(arg)
        if not self.wait_for(future.done, timeout):
            raise TimeoutError(f"{node_name}: {call} timed out")
        return future.result()

    def set_parameters(self, node_name: str, timeout: float = 10.0, **values: Any) -> list:
        """Set parameters of node ``node_name`` (``/ns/name`` or ``name``) through its services;
        the SetParametersResults."""
        params = [Parameter(k, value=v) for k, v in values.items()]
        return list(self._parameter_call(node_name, "set_parameters", params, timeout).results)

    def describe_parameters(self, node_name: str, *names: str, timeout: float = 10.0) -> dict[str, Any]:
        """ParameterDescriptors of ``names`` of node ``node_name`` through its services (``ros2 param describe``)."""
        response = self._parameter_call(node_name, "describe_parameters", list(names), timeout)
        return {d.name: d for d in response.descriptors}

    def set_fault(self, fault_id: str, active: bool, plant: str = "epc_plant", timeout: float = 10.0) -> None:
        """Arm (``active``) or clear fault ``fault_id`` of the plant's ``faults_file`` through its
        parameter ``faults.<id>.active``: in effect at the plant's next step. Raises ValueError
        with the plant's reason when it refuses (e.g. no such fault)."""
        result = self.set_parameters(plant, timeout, **{f"faults.{fault_id}.active": bool(active)})[0]
        if not result.successful:
            raise ValueError(f"{plant}: faults.{fault_id}.active refused: {result.reason}")

    def fault_events(self, namespace: str = "") -> Recorder:
        """A recorder of ``/epc/fault_events``: each event as a dict (``id``, ``kind``, ``target``,
        ``state``, ``t_command``, ``t_step`` [s, floats], the fault's parameters as text)."""
        from .nodes.faults import QOS as FAULT_QOS

        def event(msg: Any) -> dict[str, Any]:
            values: dict[str, Any] = {kv.key: kv.value for kv in msg.values}
            for key in ("t_command", "t_step"):
                values[key] = float(values[key])
            return values

        return self._recorder("fault_events", topics.FAULT_EVENTS, DiagnosticStatus, FAULT_QOS, lambda m: [event(m)],
                              namespace)

    def trouble_codes(self, namespace: str = "") -> Recorder:
        """A recorder of ``/epc/dtc`` (the controller's trouble codes): each list as a dict
        code -> {``level`` (0 OK, 1 stored, 2 failing), ``status`` (int), ``values`` (dict)}."""
        from .nodes.dtc import QOS as DTC_QOS

        def codes(msg: Any) -> list[dict[str, Any]]:
            return [{s.name: {"level": s.level[0], "status": int({kv.key: kv.value for kv in s.values}["status"], 16),
                              "values": {kv.key: kv.value for kv in s.values}} for s in msg.status}]

        return self._recorder("dtc", topics.DTC, DiagnosticArray, DTC_QOS, codes, namespace)

    def _recorder(self, name: str, topic: str, msgtype: type, qos: Any, convert: Callable[[Any], list],
                  namespace: str) -> Recorder:
        recorder = Recorder()
        node = self.probe(name=f"epc_{name}_probe_{len(self.nodes)}", record=(), namespace=namespace)
        node.create_subscription(msgtype, topics.local(topic), lambda m: recorder.extend(convert(m)), qos)
        return recorder

    def close(self) -> None:
        """Stop subprocesses, destroy in-process nodes, shut the context down."""
        for proc in self.processes:
            self.stop(proc)
        self._running = False
        self._thread.join(timeout=5.0)
        for node in self.nodes:
            if isinstance(node, StoppableNode):
                node.finish()
            self.executor.remove_node(node)
            node.destroy_node()
        self.executor.shutdown(timeout_sec=2.0)
        rclpy.try_shutdown(context=self.context)

    def __enter__(self) -> EpcGraph:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def epc_graph() -> Iterator[EpcGraph]:
    """Pytest fixture body; installed, the package registers it as the ``epc_graph`` fixture
    (:mod:`epc_ros.pytest_plugin`)."""
    with EpcGraph() as graph:
        yield graph
