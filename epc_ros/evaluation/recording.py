"""What the evaluator makes of a recording, without ROS: the conditions it was made under,
its score against a reference, and its JSON report.

Conditions (:func:`plant_conditions`): the plant's ``model`` and disturbances as they are,
the overrides of its ``model_params_file`` read from that file, the scenario of its
``faults_file`` as ``faults`` (:func:`~epc_ros.faults.run.scenario_condition`), all in the
codec of :mod:`epc_ros.io.conditions`.

Score (:func:`score_recording`): the deviation indices (eq. 33-34) against a reference bag or
trace CSV, and set-point tracking of ``/epc/x_pst`` against ``/epc/x_ref``, each with its
error (a text) instead when it cannot be computed; and the recorded fault events.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from .. import topics
from ..faults import FaultError, load_scenario
from ..faults.run import FAULTS_KEY, scenario_condition
from ..io.bag_meta import BagError
from ..io.bag_read import fault_events, read_bag
from ..io.conditions import encode_conditions
from ..io.formats import load_trace
from ..io.table import write_json
from ..io.trace_bag import trace_from_bag
from ..models.parameters import DISTURBANCES, ParameterError, Parameters, load_parameter_file, symbols
from .indices import Deviation, DeviationError, Tracking, deviation_of, tracking

PLANT_PARAMETERS: tuple[str, ...] = ("model", *DISTURBANCES, "model_params_file", "faults_file")
"""The plant parameters that make the conditions."""


def plant_conditions(values: Mapping[str, object]) -> tuple[dict[str, str], list[str]]:
    """The ``custom_data`` entries of plant parameter ``values`` (some of
    :data:`PLANT_PARAMETERS`), and a line per file that could not be read (left out)."""
    values = dict(values)
    out: dict[str, str] = {}
    problems: list[str] = []
    faults_file = values.pop("faults_file", None)
    if faults_file:
        try:
            out[FAULTS_KEY] = scenario_condition(load_scenario(str(faults_file)))
        except FaultError as exc:
            problems.append(str(exc))
    params_file = values.pop("model_params_file", None)
    if params_file:
        try:
            overrides = load_parameter_file(str(params_file))
        except ParameterError as exc:
            problems.append(str(exc))
        else:
            p_names = set(symbols(Parameters))
            out.update(encode_conditions({k: v for k, v in overrides.items() if k in p_names}))
    out.update(encode_conditions(values))
    return out, problems


@dataclass(frozen=True)
class Score:
    """A recording's score: each part, or the reason it has none."""

    deviation: Deviation | None = None
    deviation_error: str | None = None
    tracking: Tracking | None = None
    tracking_error: str | None = None
    fault_events: tuple[dict[str, str], ...] = ()


def score_recording(bag: str | Path, reference: str | Path | None, counts: Mapping[str, int]) -> Score:
    """The score of the finished bag at ``bag`` (``counts``: its messages per topic) against
    ``reference`` (None: no deviation indices)."""
    dev = dev_error = track = track_error = None
    if reference:
        try:
            dev = deviation_of(load_trace(reference), trace_from_bag(bag))
        except (BagError, DeviationError, OSError, ValueError) as exc:
            dev_error = str(exc)
    if counts.get(topics.X_REF) and counts.get(topics.X_PST):
        recorded = read_bag(bag, only=(topics.X_REF, topics.X_PST))
        try:
            track = tracking(recorded.times[topics.X_REF] * 1e-9, recorded.values[topics.X_REF],
                             recorded.times[topics.X_PST] * 1e-9, recorded.values[topics.X_PST])
        except DeviationError as exc:  # e.g. no x_pst after the first x_ref
            track_error = str(exc)
    events = tuple(fault_events(bag)) if counts.get(topics.FAULT_EVENTS) else ()
    return Score(dev, dev_error, track, track_error, events)


def write_report(path: str | Path, bag: str | Path, counts: Mapping[str, int], conditions: Mapping[str, str],
                 reference: str | Path | None, score: Score) -> None:
    """The JSON report of a recording (bag, messages, conditions, reference_bag, fault_events,
    deviation or error, tracking or tracking_error), written atomically."""
    report: dict[str, object] = {"bag": str(bag), "messages": dict(counts), "conditions": dict(conditions),
                                 "reference_bag": str(reference) if reference else None,
                                 "fault_events": list(score.fault_events)}
    if score.deviation_error is not None:
        report["error"] = score.deviation_error
    if score.deviation is not None:
        report["deviation"] = score.deviation.as_dict()
    if score.tracking_error is not None:
        report["tracking_error"] = score.tracking_error
    if score.tracking is not None:
        report["tracking"] = score.tracking.as_dict()
    write_json(path, report)
