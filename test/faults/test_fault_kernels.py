"""The faulted model constants (the kernels with faults are held to their Python source and
to differences of the rhs in test/models/test_kernels.py)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from epc_ros.models import make_model
from epc_ros.models.faults import ModelFaults

FAULTS = ModelFaults(area_factor=(0.5, 1.0, 0.3, 1.0), stuck_open=(False, False, False, True),
                     A_leak=2e-7, p_sup=6e5)


def test_the_area_factor_scales_the_m0_area_slope():
    """M0, sl on its area ramp: d dm_ch / d x_sl with factor 0.5 is half that with factor 1."""
    model = make_model("M0", faults=FAULTS)
    full = make_model("M0", faults=dataclasses.replace(FAULTS, area_factor=(1.0, 1.0, 0.3, 1.0)))
    x = model.initial_state()
    x[0], x[1], x[2] = 1.2, 0.05, 2e-4
    x[13], x[15] = 4e5, 0.01
    x[12] = x[13] * (model.p.V_d + x[15] * model.p.A_pst) / (model.p.R * 293.0)
    u = np.array([1.0, 0.0, 0.0, 0.0])
    q = model.mode(x, u)
    assert model.jac(x, u, q)[12, 2] == pytest.approx(0.5 * full.jac(x, u, q)[12, 2], rel=1e-6)


def test_nominal_faults_are_the_nominal_constants():
    """ModelFaults() packs exactly the constants of a model without faults (same P values)."""
    for name in ("M0", "M1", "M2"):
        assert np.array_equal(make_model(name, faults=ModelFaults()).P, make_model(name).P)


def test_model_faults_refuse_impossible_values():
    """An area factor outside [0, 1], a negative leak or delay, a wrong length: ParameterError."""
    from epc_ros.models import ParameterError
    for bad in ({"area_factor": (1.5, 1, 1, 1)}, {"A_leak": -1.0}, {"td_on": (0, 0, -1e-3, 0)},
                {"stuck_open": (True,)}, {"p_sup": 0.0}):
        with pytest.raises(ParameterError):
            ModelFaults(**bad)
