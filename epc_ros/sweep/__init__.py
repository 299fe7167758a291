"""Parameter sweeps on Dask (no ROS): a grid of scenarios, one row of figures each.

Public API:

- :func:`load_grid` / :class:`Grid`: the scenario grid (EPC_MODEL.md symbols as columns);
- :class:`SweepSpec` and :func:`evaluate`: what the scenarios share, and one scenario's row;
- :func:`run_sweep`: all rows in grid order, written (and resumed) as they complete;
- :func:`evaluate_many`: the rows of a list of parameter sets (what calibration calls,
  with :meth:`SweepSpec.resimulating` for chi against a reference);
  :func:`prepare_workers`: kernels loaded and the epc_ros version checked on every worker;
- :func:`map_batches` / :func:`imap_batches`: any function over many items, batched on a
  ``distributed.Client``; :func:`local_client`, :func:`remote_client`: the embedded
  loopback cluster or an existing scheduler.
"""

from __future__ import annotations

from .engine import Batch, EngineError, cores, imap_batches, local_client, map_batches, remote_client
from .grid import Grid, GridError, load_grid
from .results import ResultsFile, ResumeError
from .run import SweepResult, evaluate_many, prepare_workers, run_sweep
from .scenario import OK, SweepSpec, evaluate, warm_kernels

__all__ = [
    "OK", "Batch", "EngineError", "Grid", "GridError", "ResultsFile", "ResumeError", "SweepResult", "SweepSpec",
    "cores", "evaluate", "evaluate_many", "imap_batches", "load_grid", "local_client", "map_batches",
    "prepare_workers", "remote_client", "run_sweep", "warm_kernels",
]
