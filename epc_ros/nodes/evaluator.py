"""``epc_evaluator``: records the EPC topics into a rosbag2 MCAP bag and scores it; a thin
adapter over :class:`~epc_ros.io.recorder.Recorder` (recording and stamps),
:func:`~epc_ros.evaluation.recording.plant_conditions` and
:func:`~epc_ros.evaluation.recording.score_recording`.

Recording: a thread takes the messages every ``TAKE_PERIOD`` from raw subscriptions of this
node that no executor serves (:class:`~epc_ros.nodes.rclpy_compat.RawSubscription`: no Python
callback per message; at 1 kHz on 8 topics that dispatch alone cost more than the recording)
and the recorder writes each batch in order of reception, the CDR bytes as received.
Crash-safe: a chunk is written once its oldest message is ``FLUSH_PERIOD`` (0.25 s) old and
metadata.yaml (counts, conditions) is rewritten every second, so a SIGKILL loses at most the
last ~0.3 s (bound: 1 s), and ``epc-bag-recover`` makes such a bag readable.

Stamps (:mod:`epc_ros.timing.stamps`): the outputs of plant step k share one stamp, so readers
pair them by timestamp: with ``stamp_outputs:=clock_count`` (default under ``use_sim_time``)
the time of step k's ``/clock`` message (a ``clock_mode:=sim`` plant publishes one per step;
exact even when the recorder lags behind), which the stamped outputs carry in their header
and their Float64 twins take from them, so a sensor dropout shifts nothing; with ``receipt``
the time of receipt of the first of them (made strictly increasing by 1 ns where the clock
stood still; outputs paired by count). Inputs (duty cycles, ``x_ref``) get, with
``stamp_inputs:=step`` (default), the stamp of the latest step received: the plant applies an
input received after step k from t_k on, so the bag says what the model saw, as offline
traces do; with ``count`` the stamp of step n for the n-th message on the topic (lockstep
answers); with ``receipt`` the time of receipt. The time of receipt is the DDS reception
timestamp (the system clock, which is the node clock unless ``use_sim_time``; under
``use_sim_time`` the node clock when taken).

The plant's conditions (``model``, disturbances, overrides from its ``model_params_file``, the
scenario of its ``faults_file`` as ``faults``) are queried from its parameter services and
kept up to date from ``/parameter_events``; they go into the bag's ``custom_data``. The
plant's ``/epc/fault_events`` (transient local: those published before this node started
too) are recorded as a bag topic of their own, stamped with the latest step. On
SIGINT/SIGTERM (or after ``duration``) the queues are drained, the bag is finalised, and,
with ``reference_bag``, the deviation indices are published on ``/epc/deviation``; the JSON
report beside the bag (``<bag>.json``, written atomically) has the message counts,
conditions, fault events, indices and set-point tracking.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import cast

from diagnostic_msgs.msg import DiagnosticStatus
from rcl_interfaces.msg import ParameterEvent
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import QoSProfile
from rclpy.task import Future
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import Float64MultiArray

from .. import topics
from ..evaluation.recording import PLANT_PARAMETERS, plant_conditions, score_recording, write_report
from ..io.bag_meta import BagError
from ..io.recorder import RECEPTION_CUT_NS, RECORDED, TAKE_PERIOD, Recorder
from ..models.parameters import ParameterError
from ..schema import setting, validate_settings
from ..timing.stamps import INPUT_STAMPS, InputStamps
from .base import StoppableNode
from .faults import QOS as FAULT_QOS
from .messages import MESSAGES, multi_array
from .process import run
from .qos import QOS, overridable_qos
from .rclpy_compat import RawSubscription

TOPIC_NAMES: tuple[str, ...] = (*(topics.local(t) for t in topics.TYPES), *topics.TYPES)
"""What ``topics`` may list: relative (in the node's namespace) or absolute EPC topic names."""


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
    """Recorder thread, plant conditions and scoring at the end."""

    def __init__(self, **kwargs) -> None:
        super().__init__("epc_evaluator", **kwargs)
        cfg = self.declare_config(EvaluatorConfig)
        self.path = Path(cfg.bag)
        self.reference = cfg.reference_bag
        self.report_path = Path(cfg.report or f"{self.path}.json")
        self.plant = cfg.plant_node  # as the parameter client resolves it: relative to this namespace
        ns = self.get_namespace().rstrip("/")
        self.plant_fqn = self.plant if self.plant.startswith("/") else f"{ns}/{self.plant}"
        recorded = {topics.canonical(name): name for name in cfg.topics}  # bag name: name subscribed
        use_sim_time = bool(self.get_parameter("use_sim_time").value)
        clock = cfg.stamp_outputs == "clock_count" or (cfg.stamp_outputs == "auto" and use_sim_time)
        self._wall_clock = not use_sim_time  # node clock = system clock: receipt = reception timestamp
        self.add_post_set_parameters_callback(self._on_set_parameters)
        try:
            self.recorder = Recorder(self.path, recorded, clock=clock, inputs=cast(InputStamps, cfg.stamp_inputs),
                                     duration=cfg.duration, overwrite=cfg.overwrite)
        except OSError as exc:
            raise ParameterError(f"bag={str(self.path)!r}: {exc.strerror or exc}") from None
        except BagError as exc:  # exists, or cannot be created
            raise ParameterError(f"bag={str(self.path)!r}: {exc}") from None
        self.conditions: dict[str, str] = {}
        self.deviation: dict[str, float] | None = None
        self._sources: list[tuple[str, RawSubscription]] = [
            (topic, self._raw(name, MESSAGES[topics.TYPES[topic]], QOS)) for topic, name in recorded.items()]
        self._sources.append((topics.FAULT_EVENTS,
                              self._raw(topics.local(topics.FAULT_EVENTS), DiagnosticStatus, FAULT_QOS)))
        if clock:
            self._sources.append((topics.CLOCK, self._raw(topics.CLOCK, ClockMsg, QOS)))
        self._stop_taking = threading.Event()
        self._taking = threading.Thread(target=self._take_loop, name="epc_evaluator_recorder", daemon=True)
        self.pub_deviation = self.epc_publisher(Float64MultiArray, topics.DEVIATION)
        self._params = AsyncParameterClient(self, self.plant)
        self._query: Future | None = None
        self.create_subscription(ParameterEvent, "/parameter_events", self._on_parameter_event, 100)
        self._query_timer = self.create_timer(0.1, self._query_plant)
        self.get_logger().info(f"recording {', '.join(self.recorder.counts)} to {self.path}")
        self._taking.start()

    @property
    def counts(self) -> dict[str, int]:
        """Messages recorded per topic."""
        return self.recorder.counts

    # ------------------------------------------------------------ recording
    def _raw(self, name: str, msgtype: type, qos: QoSProfile) -> RawSubscription:
        """A raw subscription on ``name`` (as given: rcl resolves it; QoS overridable)."""
        return RawSubscription(self, msgtype, name, overridable_qos(self, name, qos))

    def _on_set_parameters(self, params: list[Parameter]) -> None:
        for p in params:
            if p.name == "use_sim_time":
                self._wall_clock = not p.value

    def _receipt_now(self) -> int | None:
        """The receipt stamp: None on the wall clock (the reception times), else the node clock now."""
        return None if self._wall_clock else self.get_clock().now().nanoseconds

    def _take_loop(self) -> None:
        """Recorder thread: take and record every ``TAKE_PERIOD`` until finished."""
        recorder = self.recorder
        try:
            while not self._stop_taking.wait(TAKE_PERIOD):
                recorder.take(self._sources, time.time_ns() - RECEPTION_CUT_NS, self._receipt_now())
                recorder.flush_due()
                if recorder.done:
                    self.done = True
        except Exception as exc:  # a full disk, say: stop the node rather than drop messages silently
            self.get_logger().error(f"recorder thread: {exc!r}")
            self.done = True

    def _end_taking(self) -> None:
        """Stop the recorder thread, finalise the bag, destroy the raw subscriptions."""
        self._stop_taking.set()
        if self._taking.is_alive() and self._taking is not threading.current_thread():
            self._taking.join()
        forced = self.recorder.close(self._sources, self.get_clock().now().nanoseconds, self._receipt_now())
        if forced:
            self.get_logger().warning(f"{forced} messages without their step's /clock: stamped with the node clock")
        for _, source in self._sources:
            source.destroy()
        self._sources = []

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
        conditions, problems = plant_conditions(values)
        for problem in problems:
            self.get_logger().warning(f"conditions: {problem}")
        self.conditions.update(conditions)
        self.recorder.set_custom_data(self.conditions)  # in metadata.yaml while recording: a killed one keeps them

    # ------------------------------------------------------------ end
    def finish(self) -> None:
        """Finalise the bag; score it against ``reference_bag``; write the report."""
        if self.recorder.writer is None:
            return
        self._end_taking()
        counts = self.recorder.counts
        score = score_recording(self.path, self.reference or None, counts)
        log = self.get_logger()
        if score.deviation_error is not None:
            log.error(f"scoring against {self.reference}: {score.deviation_error}")
        dev = score.deviation
        if dev is not None:
            self.deviation = dev.as_dict()
            self.pub_deviation.publish(multi_array([dev.chi_p, dev.chi_x, dev.chi], "chi_p,chi_x,chi"))
            log.info(f"chi_p={dev.chi_p:.4g} chi_x={dev.chi_x:.4g} chi={dev.chi:.4g}")
        if score.tracking_error is not None:
            log.warning(f"tracking: {score.tracking_error}")
        if score.tracking is not None:
            log.info(f"tracking: RMS |x_pst - x_ref| {score.tracking.rms_error * 1e3:.3f} mm, "
                     f"max {score.tracking.max_error * 1e3:.3f} mm")
        write_report(self.report_path, self.path, counts, self.conditions, self.reference or None, score)
        log.info(f"{sum(counts.values())} messages in {self.path}; report {self.report_path}")

    def destroy_node(self) -> None:
        if hasattr(self, "_taking"):  # not if the constructor failed before
            self._end_taking()
        super().destroy_node()


def main(args: Sequence[str] | None = None) -> None:
    """Entry point of ``epc-evaluator`` / ``ros2 run epc_ros evaluator``."""
    raise SystemExit(run(EvaluatorNode, args))


if __name__ == "__main__":
    main()
