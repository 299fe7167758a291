"""Helpers of the fault tests: scenarios from Python mappings, held-duty runs."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pytest

from epc_ros.faults import Scenario, parse_scenario
from epc_ros.faults.run import FaultRun, simulate_faulted
from epc_ros.models import make_model
from epc_ros.simulation import DutySchedule


def make_scenario(*faults: dict, **top) -> Scenario:
    """A scenario of ``faults`` (entries as in a file; trigger default: at 0)."""
    entries = [{"trigger": {"at": 0.0}, **f} for f in faults]
    return parse_scenario({"faults": entries, **top}, "test.yaml")


def run_held(model: str, duty: Sequence[float], sc: Scenario, t_end: float, *, x0: np.ndarray | None = None,
         dt: float = 1e-3, t_on: float = 0.0) -> FaultRun:
    """``model`` with ``duty`` held from ``t_on`` (closed before) under ``sc``, stepped every ``dt``."""
    rows = [(0.0, 0, 0, 0, 0)] if t_on > 0 else []
    rows.append((t_on, *duty))
    return simulate_faulted(make_model(model), DutySchedule.from_rows(rows), sc, t_end, dt_out=dt, x0=x0)


@pytest.fixture(params=["M0", "M1", "M2"])
def model_name(request) -> str:
    """Each of the three models."""
    return request.param


@pytest.fixture
def scenario():
    """:func:`make_scenario`: a scenario from entries as in a file (trigger default: at 0)."""
    return make_scenario


@pytest.fixture
def held():
    """:func:`run_held`: a model with one duty vector held, under a scenario."""
    return run_held
