"""The ECU's compiled kernels decide as their Python references do: campaign scenarios with every kernel of
:mod:`epc_ros.ecu._kernels` compiled and with each one's ``.py_func`` give the same codes, status bytes and
change times, and the same duty cycles, bit for bit."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from epc_ros.campaign import load_spec
from epc_ros.campaign.run import run_case
from epc_ros.ecu import _kernels, dtc, residuals, supervisor

SPEC = Path(__file__).resolve().parents[2] / "launch_scripts/campaigns/faults.yaml"
CASES = (0, 2, 6, 7, 8, 9, 13, 15)
"""The nominal run, bl stuck closed, be stuck open, bl clogged (its flow moved by its factor), the leak, the
supply lost, x_pst stuck, a p_ch bias (of the standard campaign's faults)."""


def _python_kernels(monkeypatch: pytest.MonkeyPatch) -> None:
    for module in (_kernels, dtc, residuals, supervisor):
        for name, value in vars(module).copy().items():
            if hasattr(value, "py_func") and getattr(value, "__module__", "") == _kernels.__name__:
                monkeypatch.setattr(module, name, value.py_func)


@pytest.mark.parametrize("index", CASES)
def test_compiled_kernels_equal_their_python_references(monkeypatch: pytest.MonkeyPatch, index: int) -> None:
    spec = load_spec(SPEC)
    group, case = spec.groups()[5], spec.case(index)
    compiled = run_case(spec, group, case)
    with monkeypatch.context() as m:
        _python_kernels(m)
        assert not hasattr(supervisor.flow_diagnose, "py_func") and not hasattr(dtc.debounced, "py_func")
        reference = run_case(spec, group, case)
    assert compiled.codes == reference.codes
    if index:
        assert compiled.codes  # the fault raised a code: the flow and signal monitors' verdicts compared
    np.testing.assert_array_equal(compiled.duty, reference.duty)
    np.testing.assert_array_equal(compiled.reacting, reference.reacting)
