"""The fault campaign's scenarios in closed loop with the ECU, scored against the same run
without the fault, on the sweep engine; rows written (and resumed) as they complete.

A scenario's row (:data:`COLUMNS`; times [s], lengths [m], flags 0/1):

- ``injected``: the fault took effect within the run; ``manifested``: it moved x_pst by more
  than :data:`MANIFEST_X` or p_ch by more than :data:`MANIFEST_P` against the nominal run
  (the same profile and operating point without it), ``t_manifest`` the first such sample;
- ``detected``: a trouble code was raised at or after the fault (nominal runs: at all, a false
  alarm), ``code`` the first one, ``codes`` all raised, ``t_detect`` when;
  ``detection_time`` = t_detect - t_manifest, ``detection_latency`` = t_detect - t_fault;
- ``reaction_time``: from t_detect to the first sample whose output was the ECU's reaction
  (:attr:`~epc_ros.ecu.EcuTask.reacting`; empty for a reaction that changes nothing: ``hold``,
  a code that is only raised); ``safe_state``: at the end the ECU reacts and the piston rests
  (|v_pst| < :data:`REST_V`);
- ``max_error``: the largest |x_pst - x_pst nominal| from the fault on; ``t_error`` the first
  time it exceeds :data:`FTTI_ERROR`; ``ftti_margin`` = (t_error - t_fault) - detection latency
  - reaction time (inf: the error never exceeded it; empty: not detected).
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..control import ControllerParams, PositionController, run_closed_loop
from ..control.closed_loop import ClosedLoopResult
from ..control.profiles import random_profile
from ..ecu.dtc import Status
from ..faults.engine import ACTIVE
from ..models import make_model
from ..models._jit import FINGERPRINT
from ..models.parameters import split_overrides
from ..sweep.engine import imap_batches
from ..sweep.results import ResultsFile
from ..sweep.run import SweepResult, collect_rows, prepare_workers, resumed
from .spec import NOMINAL, CampaignSpec, FaultCase, Group

MANIFEST_X, MANIFEST_P = 0.5e-3, 0.3e5
"""[m], [Pa] a fault has manifested once x_pst or p_ch differ this much from the nominal run."""
FTTI_ERROR = 1e-3
"""[m] the position error that ends the fault tolerant time interval."""
REST_V = 1e-3
"""[m/s] the piston rests below this speed."""
OK = "ok"

TEXT_COLUMNS = ("kind", "target", "severity", "code", "codes", "status")
"""The columns read back as text on a resume."""
KEY_COLUMNS = ("profile", "kind", "target", "severity", "t_fault", "duration")
FIGURE_COLUMNS = ("injected", "manifested", "t_manifest", "detected", "code", "codes", "t_detect",
                  "detection_time", "detection_latency", "reaction_time", "safe_state", "max_error", "t_error",
                  "ftti_margin")

Row = dict[str, Any]


def columns(spec: CampaignSpec) -> tuple[str, ...]:
    """A row's columns after ``scenario`` and before ``status``."""
    return (KEY_COLUMNS[0], *spec.op_columns, *KEY_COLUMNS[1:], *FIGURE_COLUMNS)


@dataclass(frozen=True)
class ScenarioKeys:
    """The rows of a campaign's results file: one per scenario number (for ResultsFile)."""

    n: int
    spec_digest: str
    columns: tuple[str, ...] = ("scenario",)

    @property
    def rows(self) -> list[tuple[float, ...]]:
        return [(float(k),) for k in range(self.n)]

    def __len__(self) -> int:
        return self.n

    def digest(self) -> str:
        return self.spec_digest


def run_case(spec: CampaignSpec, group: Group, case: FaultCase) -> ClosedLoopResult:
    """One scenario in closed loop: the plant on the group's operating point, the ECU, the fault."""
    p, d = split_overrides(dict(group.op))
    return run_closed_loop(make_model(spec.model, p, d), PositionController(ControllerParams()),
                           random_profile(group.profile, spec.duration), spec.duration, spec.dt,
                           faults=case.scenario, ecu=spec.ecu, setpoint_lost=case.setpoint_lost)


def fault_time(case: FaultCase, res: ClosedLoopResult) -> float:
    """The step time [s] the fault took effect (NaN: not within the run)."""
    if case.kind == NOMINAL:
        return math.nan
    if case.scenario is None:  # a set-point loss: from the first sample at or after its start
        k = int(np.searchsorted(res.t, case.at - 1e-9))
        return float(res.t[k]) if k < res.t.size else math.nan
    return next((e.t_step for e in res.events if e.state == ACTIVE), math.nan)


def score(case: FaultCase, nominal: ClosedLoopResult, res: ClosedLoopResult) -> Row:
    """The figures of one scenario (see the module docstring)."""
    t = res.t
    t_fault = fault_time(case, res)
    injected = not math.isnan(t_fault)
    after = t >= t_fault - 1e-9 if injected else np.zeros(t.size, bool)
    dx = np.abs(res.x_pst - nominal.x_pst)
    moved = after & ((dx > MANIFEST_X) | (np.abs(res.p_ch - nominal.p_ch) > MANIFEST_P))
    t_manifest = float(t[np.argmax(moved)]) if moved.any() else math.nan
    since = t_fault - 1e-9 if injected else -math.inf
    raised = [c for c in res.codes if c.status & Status.TEST_FAILED and (c.t >= since or case.kind == NOMINAL)]
    detected = bool(raised)
    t_detect = raised[0].t if detected else math.nan
    reaction = math.nan
    if detected and res.reacting is not None:
        kd = int(np.searchsorted(t, t_detect - 1e-9))
        on = np.flatnonzero(res.reacting[kd:])
        reaction = float(t[kd + on[0]] - t_detect) if on.size else math.nan
    err = after & (dx > FTTI_ERROR)
    t_error = float(t[np.argmax(err)]) if err.any() else math.nan
    latency = t_detect - t_fault
    margin = math.nan
    if detected and injected:
        margin = math.inf if math.isnan(t_error) else (t_error - t_fault) - latency - (
            0.0 if math.isnan(reaction) else reaction)
    resting = res.reacting is not None and bool(res.reacting[-1]) and abs(float(res.v_pst[-1])) < REST_V
    return {
        "injected": int(injected), "manifested": int(moved.any()), "t_manifest": t_manifest,
        "detected": int(detected), "code": raised[0].code if detected else "",
        "codes": " ".join(dict.fromkeys(c.code for c in raised)), "t_detect": t_detect,
        "detection_time": t_detect - t_manifest, "detection_latency": latency, "reaction_time": reaction,
        "safe_state": int(detected and resting), "max_error": float(dx[after].max()) if after.any() else 0.0,
        "t_error": t_error, "ftti_margin": margin,
    }


def _key(spec: CampaignSpec, group: Group, case: FaultCase) -> Row:
    return {"profile": group.profile, **dict(group.op), "kind": case.kind, "target": case.target,
            "severity": case.severity, "t_fault": case.at, "duration": case.duration}


def evaluate_group(spec: CampaignSpec, item: tuple[Group, tuple[int, ...]]) -> list[tuple[int, Row]]:
    """The rows ``(scenario number, row)`` of a group's cases ``item[1]`` (0: the nominal run,
    computed always: every other row is scored against it). An error of a scenario is its
    row's ``status``."""
    group, todo = item
    out = []
    try:
        nominal = run_case(spec, group, spec.case(0))
    except Exception as exc:
        status = f"nominal run: {type(exc).__name__}: {exc}".replace("\n", " ")
        return [(group.first + i, {**_key(spec, group, spec.case(i)), "status": status}) for i in todo]
    for i in todo:
        case = spec.case(i)
        row = _key(spec, group, case)
        try:
            res = nominal if i == 0 else run_case(spec, group, case)
            row.update(score(case, nominal, res), status=OK)
        except Exception as exc:
            row["status"] = f"{type(exc).__name__}: {exc}".replace("\n", " ")
        out.append((group.first + i, row))
    return out


def results_file(spec: CampaignSpec, out: str | Path) -> ResultsFile:
    """The results CSV of ``spec`` at ``out`` (with its manifest)."""
    keys = ScenarioKeys(len(spec), spec.digest())
    return ResultsFile(out, keys, columns(spec), {"campaign": spec.digest(), "kernels": FINGERPRINT},
                       tool="epc-faults")


def run_campaign(spec: CampaignSpec, client: Any = None, *, out: str | Path | None = None,
                 overwrite: bool = False, batch_size: int | None = None, progress: bool = False,
                 info: dict[str, object] | None = None) -> SweepResult:
    """Every scenario of ``spec`` on ``client`` (None: here), as :func:`~epc_ros.sweep.run_sweep`
    runs a sweep: with ``out`` the rows are written as they complete, an earlier run's rows are
    taken over, an interrupt ends the run with a valid file and ``interrupted=True``. Rows by
    scenario number."""
    files = results_file(spec, out) if out is not None else None
    header = files.header if files else ["scenario", *columns(spec), "status"]
    done = files.resume(overwrite) if files else {}
    res = resumed(header, done, len(spec), TEXT_COLUMNS)
    per = 1 + len(spec.faults)
    items = [(g, todo) for g in spec.groups() if (todo := tuple(i for i in range(per) if g.first + i not in done))]
    start = time.perf_counter()
    if items and client is not None:
        prepare_workers(client, spec.model)

    def batches() -> Iterator[tuple[list[tuple[int, Row]] | None, str]]:
        for batch in imap_batches(functools.partial(evaluate_group, spec), items, client=client,
                                  batch_size=batch_size, progress=progress):
            if batch.results is None:
                lost = [g.first + i for g, todo in items[batch.start:batch.start + batch.size] for i in todo]
                yield None, f"scenarios {min(lost)}-{max(lost)}: {batch.error}"
            else:
                yield [(k, {"scenario": k, **row}) for rows in batch.results for k, row in rows], ""

    collect_rows(res, batches(), done, files, dict(info or {}), start)
    return res
