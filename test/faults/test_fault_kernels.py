"""The model kernels with physical faults: compiled == their Python source, and the
Jacobians (leak term, scaled and floored valve areas) match differences of the rhs."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from epc_ros.models import m0, m1, make_model
from epc_ros.models.faults import ModelFaults

FAULTS = ModelFaults(area_factor=(0.5, 1.0, 0.3, 1.0), stuck_open=(False, False, False, True),
                     A_leak=2e-7, p_sup=6e5)


def test_faulted_m0_kernels_equal_their_python_source():
    """M0 rhs and jac with faults: compiled == py_func on random states of several modes."""
    model = make_model("M0", faults=FAULTS)
    rng = np.random.default_rng(4)
    for _ in range(100):
        x = model.initial_state()
        for j in range(4):
            x[3 * j], x[3 * j + 2] = rng.uniform(0.0, 2.0), rng.uniform(-1e-6, 1.3e-3)
        x[13], x[15] = rng.uniform(0.9e5, 9e5), rng.uniform(0.0, 0.02)
        x[12] = x[13] * (5.59e-4 + x[15] * 0.0227) / (287.14 * rng.uniform(260.0, 330.0))
        u = rng.choice([0.0, 1.0], size=4)
        q = np.empty(10, np.int64)
        m0.m0_mode(x, u, model.P, q)
        for kernel, shape in ((m0.m0_rhs, 16), (m0.m0_jac, (16, 16))):
            a, b = np.zeros(shape), np.zeros(shape)
            kernel(x, u, q, model.P, a)
            kernel.py_func(x, u, q, model.P, b)
            np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("name", ["M1", "M2"])
def test_faulted_m1_m2_kernels_equal_their_python_source(name):
    """M1/M2 rhs and jac with faults: compiled == py_func."""
    model = make_model(name, faults=FAULTS)
    rng = np.random.default_rng(8)
    for _ in range(100):
        x = np.array([rng.uniform(0.5e5, 1e6), rng.uniform(-0.3, 0.3), rng.uniform(-0.001, 0.03)])
        u = rng.choice([0.0, 1.0, rng.uniform()], size=4)
        for kernel, shape in ((m1.m1_rhs, 3), (m1.m1_jac, (3, 3))):
            a, b = np.zeros(shape), np.zeros(shape)
            kernel(x, u, model.P, a)
            kernel.py_func(x, u, model.P, b)
            np.testing.assert_array_equal(a, b)


def test_faulted_m0_jacobian_matches_differences_of_the_rhs():
    """M0 with a leak, sl at half area and moving inside its area ramp: the Jacobian's
    chamber block and the sl stroke column against central differences."""
    model = make_model("M0", faults=FAULTS)
    x = model.initial_state()
    x[0], x[1], x[2] = 1.2, 0.05, 2e-4  # sl partly open (area ramp x d pi) and moving
    x[13], x[15], x[14] = 4e5, 0.01, 0.02
    x[12] = x[13] * (model.p.V_d + x[15] * model.p.A_pst) / (model.p.R * 293.0)
    u = np.array([1.0, 0.0, 0.0, 0.0])
    q = model.mode(x, u)
    J = model.jac(x, u, q)
    scale = np.array([1e-3, 1e-4, 1e-9] * 4 + [1e-9, 1.0, 1e-6, 1e-7])
    for j in [2, 12, 13, 14, 15]:
        e = np.zeros(16)
        e[j] = scale[j]
        col = (model.rhs(x + e, u, q) - model.rhs(x - e, u, q)) / (2.0 * scale[j])
        np.testing.assert_allclose(J[:, j], col, rtol=2e-3, atol=1e-6 * np.max(np.abs(col)) + 1e-9)
    full = make_model("M0", faults=dataclasses.replace(FAULTS, area_factor=(1.0, 1.0, 0.3, 1.0)))
    assert J[12, 2] == pytest.approx(0.5 * full.jac(x, u, q)[12, 2], rel=1e-6)  # the area factor in the slope


@pytest.mark.parametrize("name", ["M1", "M2"])
def test_faulted_m1_m2_jacobian_matches_differences_of_the_rhs(name):
    """M1/M2 with the leak and clogged/stuck valves: analytic Jacobian against central differences."""
    model = make_model(name, faults=FAULTS)
    u = np.array([0.7, 0.3, 0.2, 0.5])
    for x in (np.array([4e5, 0.02, 0.01]), np.array([2.5e5, -0.05, 0.004]), np.array([5.9e5, 1e-4, 0.016])):
        J = model.jac(x, u)
        scale = np.array([1.0, 1e-7, 1e-8])
        for j in range(3):
            e = np.zeros(3)
            e[j] = scale[j]
            col = (model.rhs(x + e, u) - model.rhs(x - e, u)) / (2.0 * scale[j])
            np.testing.assert_allclose(J[:, j], col, rtol=1e-4, atol=1e-6 * np.max(np.abs(col)) + 1e-9)


def test_nominal_faults_are_the_nominal_constants():
    """ModelFaults() packs exactly the constants of a model without faults (same P values)."""
    for name in ("M0", "M1", "M2"):
        assert np.array_equal(make_model(name, faults=ModelFaults()).P, make_model(name).P)
