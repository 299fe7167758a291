"""A whole sweep: the grid's scenarios through the engine, rows in grid order, resumable."""

from __future__ import annotations

import functools
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..io.atomic import interrupt_handled
from ..models._jit import FINGERPRINT
from .engine import EngineError, imap_batches, map_batches
from .grid import Grid
from .results import ResultsFile, cell, parse_cell
from .scenario import OK, SweepSpec, Value, evaluate, warm_kernels

FLUSH_INTERVAL = 0.5
"""Least time [s] between two rewrites of the results file while a sweep runs."""


@dataclass
class SweepResult:
    """Rows in grid order (None: not computed, the run was cut or its batch lost) and counts."""

    header: list[str]
    rows: list[dict[str, Value] | None]
    computed: int = 0
    resumed: int = 0
    failed: int = 0
    lost: list[str] = field(default_factory=list)
    interrupted: bool = False
    wall_time: float = 0.0  # [s] of the computation (cluster start-up not included)

    @property
    def done(self) -> int:
        return sum(r is not None for r in self.rows)


def prepare_workers(client: Any, model: str) -> None:
    """Load ``model``'s kernels on every worker of ``client`` (concurrently) and check that
    each runs this epc_ros (same kernel sources); raises :class:`~.engine.EngineError`."""
    try:
        seen = client.run(warm_kernels, model)
    except Exception as exc:
        raise EngineError(f"the Dask workers cannot run epc_ros: {type(exc).__name__}: {exc}") from None
    other = sorted(addr for addr, fp in seen.items() if fp != FINGERPRINT)
    if other:
        raise EngineError(f"{len(other)} of {len(seen)} Dask workers ({', '.join(other[:3])}) run another epc_ros "
                          f"(kernel sources {seen[other[0]]}, here {FINGERPRINT}): install the same on every worker")


def evaluate_many(spec: SweepSpec, parameter_sets: Sequence[Mapping[str, float]], client: Any = None, *,
                  batch_size: int | None = None, progress: bool = False) -> list[dict[str, Value]]:
    """The rows of ``evaluate(spec, s)`` for every parameter set ``s`` (symbol -> value),
    in order, computed in batches on ``client`` (None: here). A failing set is a row with
    its ``status``; raises :class:`~.engine.EngineError` if the cluster lost a batch.

    What calibration calls for its candidates: with
    ``spec = SweepSpec.resimulating(reference, model)`` each row carries chi against the
    reference."""
    if client is not None and parameter_sets:
        prepare_workers(client, spec.model)
    return map_batches(functools.partial(evaluate, spec), [dict(s) for s in parameter_sets], client=client,
                       batch_size=batch_size, progress=progress)


def run_sweep(spec: SweepSpec, grid: Grid, client: Any = None, *, out: str | Path | None = None,
              overwrite: bool = False, batch_size: int | None = None, progress: bool = False,
              info: dict[str, object] | None = None) -> SweepResult:
    """Evaluate every scenario of ``grid`` under ``spec`` on ``client`` (None: here).

    With ``out``: the finished rows are written there as they complete (see
    :mod:`.results`), rows an earlier run of the same sweep left there are taken over, and
    an interrupt (KeyboardInterrupt) ends the run with a valid file and
    ``interrupted=True`` instead of propagating. Raises ResumeError for an ``out`` of
    another sweep, EngineError for workers that cannot run this epc_ros (nothing written then).
    """
    columns = spec.columns
    files = ResultsFile(out, grid, columns, spec.describe()) if out is not None else None
    header = files.header if files else [*grid.columns, *columns, "status"]
    done = files.resume(overwrite) if files else {}
    res = resumed(header, done, len(grid))
    todo = [k for k in range(len(grid)) if k not in done]
    start = time.perf_counter()
    if todo and client is not None:
        prepare_workers(client, spec.model)

    def batches() -> Iterator[tuple[list[tuple[int, dict[str, Value]]] | None, str]]:
        for batch in imap_batches(functools.partial(evaluate, spec), [grid.overrides(k) for k in todo],
                                  client=client, batch_size=batch_size, progress=progress):
            keys = todo[batch.start:batch.start + batch.size]
            if batch.results is None:
                yield None, f"scenarios {keys[0] + 1}-{keys[-1] + 1}: {batch.error}"
            else:
                yield [(k, {**grid.overrides(k), **row}) for k, row in zip(keys, batch.results)], ""

    collect_rows(res, batches(), done, files, dict(info or {}), start)
    return res


def resumed(header: Sequence[str], done: Mapping[int, list[str]], n: int,
            text: Sequence[str] = ("status",)) -> SweepResult:
    """The result of ``n`` rows of which ``done`` (index -> cells under ``header``) were read back
    from an earlier run; the ``text`` columns stay text, the others are figures."""
    res = SweepResult(header=list(header), rows=[None] * n, resumed=len(done),
                      failed=sum(cells[-1] != OK for cells in done.values()))
    for k, cells in done.items():
        res.rows[k] = {name: (value if name in text else parse_cell(value)) for name, value in zip(header, cells)}
    return res


def collect_rows(res: SweepResult, batches: Iterable[tuple[Sequence[tuple[int, dict[str, Any]]] | None, str]],
                 done: dict[int, list[str]], files: ResultsFile | None, meta: dict[str, object],
                 start: float) -> None:
    """Take the batches' rows (index, row with its ``status``; None and why: a lost batch) into
    ``res`` and ``done`` as they come; with ``files`` the results are rewritten at most every
    FLUSH_INTERVAL and at the end with the run's state. An interrupt ends the run with the rows
    written and ``res.interrupted``. ``start``: perf_counter time the computation began."""
    last_flush = start
    state = "running"
    try:
        if files:
            files.write(done, state, meta)
        for rows, lost in batches:
            if rows is None:
                res.lost.append(lost)
                continue
            for k, row in rows:
                res.rows[k] = row
                done[k] = [cell(row.get(name)) for name in res.header]
                res.computed += 1
                res.failed += row["status"] != OK
            now = time.perf_counter()
            if files and now - last_flush >= FLUSH_INTERVAL:
                files.write(done, state, meta)
                last_flush = now
        state = "complete" if len(done) == len(res.rows) else "incomplete"
    except KeyboardInterrupt:
        interrupt_handled()  # caught on purpose: the finished rows are written below
        res.interrupted = True
        state = "interrupted"
    finally:
        res.wall_time = time.perf_counter() - start
        if files:
            files.write(done, state, {**meta, "wall_time": round(res.wall_time, 3)})
