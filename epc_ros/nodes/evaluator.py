"""``epc_evaluator``: records the EPC topics into a rosbag2 MCAP bag and scores it.

Recording: each message is written as received, its CDR bytes never decoded or re-encoded
(``BagWriter.write_raw``). A recorder thread takes the messages every ``TAKE_PERIOD`` from
raw subscriptions of this node that no executor serves (no Python callback per message:
at 1 kHz on 8 topics that dispatch alone cost more than the recording) and records each
batch in order of reception (the DDS reception timestamps; those received within
``RECEPTION_CUT_NS`` of the take wait for the next one, so a batch is complete up to its
cut across all topics). Crash-safe: a chunk is written once its oldest message is
``FLUSH_PERIOD`` (0.25 s) old and metadata.yaml (counts, conditions) is rewritten every
second, so a SIGKILL loses at most the last ~0.3 s (bound: 1 s), and ``epc-bag-recover``
makes such a bag readable.

Stamps (:class:`epc_ros.timing.stamps.StepStamper`, unchanged semantics): the outputs of
plant step k (the k-th message on each of ``/epc/state``, ``/epc/p_ch``, ``/epc/x_pst``)
share one stamp, so readers pair them by timestamp: with ``stamp_outputs:=clock_count``
(default under ``use_sim_time``) the time of the k-th ``/clock`` message (a
``clock_mode:=sim`` plant publishes one per step; exact even when the recorder lags
behind), with ``receipt`` the time of receipt of the first of them (made strictly
increasing by 1 ns where the clock stood still). Inputs (duty cycles, ``x_ref``) get, with
``stamp_inputs:=step`` (default), the stamp of the latest step received: the plant applies
an input received after step k from t_k on, so the bag says what the model saw, as offline
traces do; with ``count`` the stamp of step n for the n-th message on the topic (lockstep
answers: deterministic however the messages interleave); with ``receipt`` the time of
receipt. The time of receipt is the DDS reception timestamp (the system clock, which is
the node clock unless ``use_sim_time``; under ``use_sim_time`` the node clock when taken).

The plant's conditions (``model``, disturbances, overrides from its
``model_params_file``) are queried from its parameter services and kept up to date from
``/parameter_events``; they go into the bag's ``custom_data``, the scenario of its
``faults_file`` as ``faults`` (:func:`~epc_ros.faults.run.scenario_condition`). The events on
``/epc/fault_events`` are not recorded in the bag: they go, as received, to the report
(``fault_events``). On SIGINT/SIGTERM (or after
``duration``) the queues are drained, the bag is finalised, and, with ``reference_bag``,
the deviation indices are published on ``/epc/deviation`` and written with the message
counts to the JSON report beside the bag (``<bag>.json``).
"""

from __future__ import annotations

import json
import struct
import threading
import time
from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import dataclass
from operator import itemgetter
from pathlib import Path
from typing import Any, cast

from diagnostic_msgs.msg import DiagnosticStatus
from rcl_interfaces.msg import ParameterEvent
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.serialization import deserialize_message
from rclpy.task import Future
from rclpy.type_support import check_is_valid_msg_type
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import Float64MultiArray

from .. import topics
from ..evaluation import DeviationError, deviation_of, tracking
from ..faults import FaultError, load_scenario
from ..faults.run import FAULTS_KEY, scenario_condition
from ..io.bags import FLUSH_PERIOD, BagError, BagWriter, read_bag, trace_from_bag
from ..io.conditions import condition_text as _fmt
from ..io.formats import load_trace
from ..models.parameters import DISTURBANCES, ParameterError, Parameters, load_parameter_file, symbols
from ..timing.stamps import INPUT_STAMPS, InputStamps, Stamped, StepStamper
from ._common import (
    MESSAGES,
    QOS,
    StoppableNode,
    multi_array,
    overridable_qos,
    run,
    setting,
    validate_settings,
)
from .faults import QOS as FAULT_QOS

OUTPUTS: tuple[str, ...] = (topics.STATE, topics.P_CH, topics.X_PST, topics.JOINT_STATES, topics.CHAMBER_PRESSURE)
RECORDED: tuple[str, ...] = (*topics.DUTY.values(), topics.X_REF, *OUTPUTS)
"""Topics recorded by default."""
"""The plant's per-step outputs, stamped alike."""
TOPIC_NAMES: tuple[str, ...] = (*(topics.local(t) for t in topics.TYPES), *topics.TYPES)
"""What ``topics`` may list: relative (in the node's namespace) or absolute EPC topic names."""
PLANT_PARAMETERS: tuple[str, ...] = ("model", *DISTURBANCES, "model_params_file", "faults_file")


_CLOCK_CDR = {0: struct.Struct(">iI"), 1: struct.Struct("<iI")}
"""rosgraph_msgs/Clock in CDR: sec (int32), nanosec (uint32) after the 4-byte encapsulation
header, whose second byte's low bit says little-endian."""
TAKE_PERIOD = 0.02
"""[s] between the recorder thread's takes (a reader keeps ``QOS.depth`` messages per topic)."""
RECEPTION_CUT_NS = 2_000_000
"""A take records the messages received up to this long before it (the later ones wait for
the next take), so that every topic's messages of that span are in: reception order."""
_RECEIVED = itemgetter(0)


@dataclass(frozen=True)
class EvaluatorConfig:
    """Parameters of the evaluator node (read-only)."""

    bag: str = setting(doc="bag directory to write", factory=lambda: f"epc_{time.strftime('%Y%m%d_%H%M%S')}")
    overwrite: bool = setting(False, "replace an existing bag directory")
    topics: tuple[str, ...] = setting(tuple(topics.local(t) for t in RECORDED),
                                      "topics to record (relative names: in the node's namespace)", choices=TOPIC_NAMES)
    reference_bag: str = setting("", "bag (or trace CSV, as epc-sim / epc-closed-loop write) to score against "
                                 "(empty: no scoring)")
    report: str = setting("", "JSON report path (default <bag>.json)")
    plant_node: str = setting("epc_plant", "node whose parameters are the conditions (relative: in this namespace)")
    stamp_outputs: str = setting("auto", "outputs stamped with: clock_count (k-th /clock, for a clock_mode:=sim "
                                 "plant) | receipt | auto (clock_count under use_sim_time)",
                                 choices=("auto", "clock_count", "receipt"))
    stamp_inputs: str = setting("step", "inputs stamped with: step (latest step) | count (n-th message: step n) | "
                                "receipt", choices=INPUT_STAMPS)
    duration: float = setting(0.0, "stop after this node-clock time since the first message (0: at SIGINT/SIGTERM)",
                              unit="s", lo=0.0, hi=1e9)

    def __post_init__(self) -> None:
        validate_settings(self)
        if not self.bag:
            raise ParameterError("bag: a directory to write is required")
        if not self.plant_node.strip("/"):
            raise ParameterError("plant_node: a node name is required")


class EvaluatorNode(StoppableNode):
    """Recorder (one BagWriter) and scorer (trace_from_bag + deviation_of)."""

    def __init__(self, **kwargs) -> None:
        super().__init__("epc_evaluator", **kwargs)
        cfg = self.declare_config(EvaluatorConfig)
        self.path = Path(cfg.bag)
        self.reference = cfg.reference_bag
        self.report_path = Path(cfg.report or f"{self.path}.json")
        self.duration = cfg.duration
        self.stamp_inputs = cfg.stamp_inputs
        self.plant = cfg.plant_node  # as the parameter client resolves it: relative to this namespace
        ns = self.get_namespace().rstrip("/")
        self.plant_fqn = self.plant if self.plant.startswith("/") else f"{ns}/{self.plant}"
        mode = cfg.stamp_outputs
        recorded = {topics.canonical(name): name for name in cfg.topics}  # bag name: name subscribed
        use_sim_time = bool(self.get_parameter("use_sim_time").value)
        self.sim_time = mode == "clock_count" or (mode == "auto" and use_sim_time)
        self.stamper: StepStamper[bytes] = StepStamper(OUTPUTS, clock=self.sim_time,
                                                       inputs=cast(InputStamps, self.stamp_inputs))
        self._wall_clock = not use_sim_time  # node clock = system clock: receipt = reception timestamp
        self.add_post_set_parameters_callback(self._on_set_parameters)
        try:
            writer = BagWriter(self.path, overwrite=cfg.overwrite, flush_period=FLUSH_PERIOD)
        except OSError as exc:
            raise ParameterError(f"bag={str(self.path)!r}: {exc.strerror or exc}") from None
        except BagError as exc:  # exists, or cannot be created
            raise ParameterError(f"bag={str(self.path)!r}: {exc}") from None
        self.writer: BagWriter | None = writer  # None once finished
        self.counts: dict[str, int] = {}
        self.conditions: dict[str, str] = {}
        self.deviation: dict[str, float] | None = None
        self._first_ns: int | None = None
        self.state_label: str | None = None

        # raw subscriptions, taken by the recorder thread: the CDR bytes are what the bag stores
        self._takers: list[tuple[str, Any, type]] = []
        for topic, name in recorded.items():
            writer.add_topic(topic)
            self.counts[topic] = 0
            self._add_taker(topic, name, MESSAGES[topics.TYPES[topic]])
        if self.sim_time:
            self._add_taker(topics.CLOCK, topics.CLOCK, ClockMsg)
        writer.write_metadata(durable=True)  # the topics, before the first message
        self._held: list[tuple[int, str, bytes]] = []  # taken, received after the last take's cut
        self._last_received: dict[str, int] = {}  # per topic [ns]: reception times made monotonic
        self._stop_taking = threading.Event()
        self._taking = threading.Thread(target=self._take_loop, name="epc_evaluator_recorder", daemon=True)
        self.pub_deviation = self.epc_publisher(Float64MultiArray, topics.DEVIATION)
        self._params = AsyncParameterClient(self, self.plant)
        self._query: Future | None = None
        self.create_subscription(ParameterEvent, "/parameter_events", self._on_parameter_event, 100)
        self.fault_events: list[dict[str, str]] = []  # /epc/fault_events as received: their values
        self.epc_subscription(DiagnosticStatus, topics.FAULT_EVENTS,
                              lambda m: self.fault_events.append({kv.key: kv.value for kv in m.values}), FAULT_QOS)
        self._query_timer = self.create_timer(0.1, self._query_plant)
        self.get_logger().info(f"recording {', '.join(self.counts)} to {self.path}")
        self._taking.start()

    # ------------------------------------------------------------ recording
    def _add_taker(self, topic: str, name: str, msgtype: type) -> None:
        """A raw subscription of this node that no executor serves (the recorder thread
        takes from it) on ``name`` (rcl resolves it with the node's namespace and remappings;
        QoS overridable), recorded as ``topic``."""
        check_is_valid_msg_type(msgtype)
        qos = overridable_qos(self, name, QOS)
        with self.handle:
            # the 4 arguments of Jazzy's rclpy; Kilted's adds an optional content filter
            sub: Any = _rclpy.Subscription(self.handle, msgtype, name, qos.get_c_qos_profile())
        self._takers.append((topic, sub, msgtype))

    def _on_set_parameters(self, params: list[Parameter]) -> None:
        for p in params:
            if p.name == "use_sim_time":
                self._wall_clock = not p.value

    def _take_loop(self) -> None:
        """Recorder thread: take and record every ``TAKE_PERIOD`` until finished."""
        try:
            while not self._stop_taking.wait(TAKE_PERIOD):
                self._take(time.time_ns() - RECEPTION_CUT_NS)
                if self.writer is not None:
                    self.writer.flush_due()
        except Exception as exc:  # a full disk, say: stop the node rather than drop messages silently
            self.get_logger().error(f"recorder thread: {exc!r}")
            self.done = True

    def _take(self, cut_ns: int | None) -> None:
        """Take every message that has come, record those received up to ``cut_ns`` (None:
        all) in reception order, hold the others for the next take. Within a topic the order
        is DDS's (its reception times made non-decreasing; the sort is stable)."""
        batch, last = self._held, self._last_received
        for topic, sub, msgtype in self._takers:
            take = sub.take_message
            latest = last.get(topic, 0)
            got = take(msgtype, True)
            while got is not None:
                data, info = got
                # a topic's order is DDS's; its reception times only place it among the others
                # (a sample repaired by a retransmission arrives after its successors)
                latest = max(info["received_timestamp"] or time.time_ns(), latest)
                batch.append((latest, topic, data))
                got = take(msgtype, True)
            last[topic] = latest
        if not batch:
            return
        batch.sort(key=_RECEIVED)
        if cut_ns is None or batch[-1][0] <= cut_ns:
            self._held = []
        else:
            i = bisect_right(batch, cut_ns, key=_RECEIVED)
            batch, self._held = batch[:i], batch[i:]
        if batch:
            self._record(batch)

    def _record(self, batch: list[tuple[int, str, bytes]]) -> None:
        """Stamp and write messages in reception order: (received [ns, system clock], topic, CDR)."""
        stamper, out = self.stamper, []
        now_ns = None if self._wall_clock else self.get_clock().now().nanoseconds
        for received, topic, data in batch:
            if topic == topics.CLOCK:
                sec, nanosec = _CLOCK_CDR[data[1] & 1].unpack_from(data, 4)
                out += stamper.clock(sec * 1_000_000_000 + nanosec)
                continue
            if topic == topics.STATE and self.state_label is None:  # the label, from the first message
                msg = deserialize_message(data, Float64MultiArray)
                self.state_label = msg.layout.dim[0].label if msg.layout.dim else ""
                if self.state_label and self.writer is not None:
                    self.writer.set_custom_data("state_names", self.state_label)
            out += stamper.message(topic, data, received if now_ns is None else now_ns)
        if out:
            self._write(out)

    def _end_taking(self) -> None:
        """Stop the recorder thread, record what is left, destroy the raw subscriptions."""
        self._stop_taking.set()
        if self._taking.is_alive() and self._taking is not threading.current_thread():
            self._taking.join()
        if self._takers and self.writer is not None:
            self._take(None)
        for _, sub, _ in self._takers:
            sub.destroy_when_not_in_use()
        self._takers = []

    def _write(self, stamped: list[Stamped]) -> None:
        """Write stamped messages (in order); stop once ``duration`` is covered."""
        if self.writer is None:  # finished
            return
        write, counts = self.writer.write_raw, self.counts
        for topic, t_ns, data in stamped:
            write(topic, t_ns, data)
            counts[topic] += 1
        if self._first_ns is None:
            self._first_ns = stamped[0][1]
        if self.duration and max(s[1] for s in stamped) - self._first_ns >= self.duration * 1e9:
            self.done = True

    # ------------------------------------------------------------ conditions
    def _query_plant(self) -> None:
        if self._query is not None or not self._params.services_are_ready():
            return
        self._query = self._params.get_parameters(list(PLANT_PARAMETERS))
        self._query.add_done_callback(self._on_plant_parameters)
        self._query_timer.cancel()

    def _on_plant_parameters(self, future) -> None:
        result = future.result()
        if result is None:
            return
        self._set_conditions({n: parameter_value_to_python(v) for n, v in zip(PLANT_PARAMETERS, result.values)})

    def _on_parameter_event(self, event: ParameterEvent) -> None:
        if event.node != self.plant_fqn:
            return
        params = (*event.new_parameters, *event.changed_parameters)
        changed = {p.name: parameter_value_to_python(p.value) for p in params}
        self._set_conditions({k: v for k, v in changed.items() if k in PLANT_PARAMETERS})

    def _set_conditions(self, values: dict[str, object]) -> None:
        faults_file = values.pop("faults_file", None)
        if faults_file:
            try:
                self.conditions[FAULTS_KEY] = scenario_condition(load_scenario(str(faults_file)))
            except FaultError as exc:
                self.get_logger().warning(f"conditions: {exc}")
        path = values.pop("model_params_file", None)
        if path:
            p_names = set(symbols(Parameters))
            try:
                overrides = load_parameter_file(str(path))
            except ParameterError as exc:
                self.get_logger().warning(f"conditions: {exc}")
            else:
                self.conditions.update({k: _fmt(v) for k, v in overrides.items() if k in p_names})
        self.conditions.update({k: _fmt(v) for k, v in values.items() if v not in (None, "")})
        writer = self.writer
        if writer is not None:  # into metadata.yaml while recording: a killed recorder's bag has them
            for key, value in self.conditions.items():
                writer.set_custom_data(key, value)

    # ------------------------------------------------------------ end
    def finish(self) -> None:
        """Finalise the bag; score it against ``reference_bag``; write the report."""
        writer = self.writer
        if writer is None:
            return
        self._end_taking()
        if self.stamper.pending:
            self.get_logger().warning(f"{self.stamper.pending} messages without their step's /clock: "
                                      "stamped with the node clock")
            self._write(self.stamper.flush(force_ns=self.get_clock().now().nanoseconds))
        for key, value in self.conditions.items():
            writer.set_custom_data(key, value)
        if self.state_label:
            writer.set_custom_data("state_names", self.state_label)
        writer.close()
        self.writer = None
        report: dict[str, object] = {"bag": str(self.path), "messages": self.counts,
                                     "conditions": self.conditions, "reference_bag": self.reference or None,
                                     "fault_events": self.fault_events}
        if self.reference:
            try:
                dev = deviation_of(load_trace(self.reference), trace_from_bag(self.path))
            except (BagError, DeviationError, OSError, ValueError) as exc:
                report["error"] = str(exc)
                self.get_logger().error(f"scoring against {self.reference}: {exc}")
            else:
                self.deviation = dev.as_dict()
                report["deviation"] = self.deviation
                self.pub_deviation.publish(multi_array([dev.chi_p, dev.chi_x, dev.chi], "chi_p,chi_x,chi"))
                self.get_logger().info(f"chi_p={dev.chi_p:.4g} chi_x={dev.chi_x:.4g} chi={dev.chi:.4g}")
        if self.counts.get(topics.X_REF) and self.counts.get(topics.X_PST):
            bag = read_bag(self.path, only=(topics.X_REF, topics.X_PST))
            try:
                tr = tracking(bag.times[topics.X_REF] * 1e-9, bag.values[topics.X_REF],
                              bag.times[topics.X_PST] * 1e-9, bag.values[topics.X_PST])
            except DeviationError as exc:  # e.g. no x_pst after the first x_ref
                report["tracking_error"] = str(exc)
                self.get_logger().warning(f"tracking: {exc}")
            else:
                report["tracking"] = tr.as_dict()
                self.get_logger().info(f"tracking: RMS |x_pst - x_ref| {tr.rms_error * 1e3:.3f} mm, "
                                       f"max {tr.max_error * 1e3:.3f} mm")
        self.report_path.write_text(json.dumps(report, indent=2) + "\n")
        self.get_logger().info(f"{sum(self.counts.values())} messages in {self.path}; report {self.report_path}")


    def destroy_node(self) -> None:
        if hasattr(self, "_taking"):  # not if the constructor failed before
            self._end_taking()
        super().destroy_node()


def main(args: Sequence[str] | None = None) -> None:
    """Entry point of ``epc-evaluator`` / ``ros2 run epc_ros evaluator``."""
    raise SystemExit(run(EvaluatorNode, args))


if __name__ == "__main__":
    main()
