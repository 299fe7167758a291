"""Compiled kernels against their uncompiled reference (``.py_func``, the same source).

Each kernel's ``py_func`` is run as plain Python on the same inputs; the callees it reaches
are the plain functions too (``NUMBA_DISABLE_JIT`` in a subprocess runs a whole simulation
that way), so the reference is the scalar Python source itself.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from epc_ros.models import M0, M1, M2, m0, m1, make_model, orifice
from epc_ros.models.clutch import clutch_load, clutch_load_slope, merged_load, merged_load_slope
from epc_ros.models.faults import ModelFaults
from epc_ros.models.parameters import Parameters, replace
from epc_ros.simulation import rosenbrock as rb

N = 300

FAULTS = ModelFaults(area_factor=(0.5, 1.0, 0.3, 1.0), stuck_open=(False, False, False, True),
                     A_leak=2e-7, p_sup=6e5)
"""Physical faults on every faulted term: scaled and floored areas, a leak, another supply."""


def _m0_states(model: M0, rng: np.random.Generator, n: int):
    """Random M0 states and inputs covering every mode (stops, power stages, stick/slip)."""
    base = model.initial_state()
    for _ in range(n):
        x = base.copy()
        for j in range(4):
            x[3 * j] = rng.choice([0.0, rng.uniform(0.0, 2.5)])
            x[3 * j + 1] = rng.choice([0.0, rng.uniform(-0.5, 0.5)])
            x[3 * j + 2] = rng.choice([x[3 * j + 2], rng.uniform(-1e-6, 1.3e-3)])
        x[13] = rng.uniform(0.8e5, 9.6e5)
        x[15] = rng.uniform(-0.006, 0.031)
        x[14] = rng.choice([0.0, rng.uniform(-0.3, 0.3)])
        x[12] = x[13] * (5.59e-4 + x[15] * 0.0227) / (287.14 * rng.uniform(250.0, 350.0))
        yield x, rng.choice([0.0, 1.0, rng.uniform()], size=4)


def _same(compiled, *args, out_shape=None, dtype=float):
    """Run a kernel compiled and as py_func; both results (or out arrays) must be equal."""
    if out_shape is None:
        a, b = compiled(*args), compiled.py_func(*args)
        np.testing.assert_array_equal(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
        return a
    oa, ob = np.zeros(out_shape, dtype), np.zeros(out_shape, dtype)
    compiled(*args, oa)
    compiled.py_func(*args, ob)
    np.testing.assert_array_equal(oa, ob)
    return oa


@pytest.mark.parametrize("faults", [None, FAULTS], ids=["nominal", "faulted"])
def test_m0_kernels_equal_their_python_source(faults):
    """mode, rhs, jac, guards and reset of M0: compiled == py_func, over all modes."""
    model = M0(faults=faults)
    rng = np.random.default_rng(7)
    modes = set()
    for x, u in _m0_states(model, rng, N):
        q = _same(m0.m0_mode, x, u, model.P, out_shape=10, dtype=np.int64)
        modes.add(tuple(q))
        for kernel, shape in ((m0.m0_rhs, 16), (m0.m0_jac, (16, 16)), (m0.m0_guards, 16), (m0.m0_reset, 16)):
            _same(kernel, x, u, q, model.P, out_shape=shape)
    assert len(modes) > 50


@pytest.mark.parametrize("faults", [None, FAULTS], ids=["nominal", "faulted"])
@pytest.mark.parametrize("cls", [M1, M2])
def test_m1_m2_kernels_equal_their_python_source(cls, faults):
    """rhs, jac, the valve flows and friction of M1/M2: compiled == py_func."""
    model = cls(faults=faults)
    rng = np.random.default_rng(3)
    for _ in range(N):
        x = np.array([rng.uniform(0.5e5, 1e6), rng.uniform(-0.3, 0.3), rng.uniform(-0.001, 0.03)])
        u = rng.choice([0.0, 1.0, rng.uniform()], size=4)
        _same(m1.m1_rhs, x, u, model.P, out_shape=3)
        _same(m1.m1_jac, x, u, model.P, out_shape=(3, 3))
        _same(m1.drift, x[0], x[1], x[2], rng.uniform(-0.05, 0.05), model.P)
        _same(m1._friction, x[0], x[1], model.P)


def test_shared_functions_equal_their_python_source():
    """Orifice flow (all regimes, both directions) and the clutch load: compiled == py_func."""
    rng = np.random.default_rng(11)
    for _ in range(N):
        p_a, p_b = rng.uniform(0.5e5, 1e6, 2)
        if rng.uniform() < 0.2:
            p_b = p_a * (1.0 - rng.uniform(0.0, 2e-3))  # the laminar band
        T_a, T_b = rng.uniform(250.0, 350.0, 2)
        A = rng.choice([0.0, rng.uniform(1e-7, 1e-5)])
        _same(orifice.signed_flow, A, p_a, T_a, p_b, T_b, 1.4, 287.14)
        _same(orifice.signed_flow_derivs, A, p_a, T_a, p_b, T_b, 1.4, 287.14)
        _same(orifice.dpsi, p_b / p_a, 1.4)
        x = rng.uniform(-0.005, 0.03)
        _same(clutch_load, x, 600.0, 1.2e6, -9.75e7, 3.15e9)
        _same(clutch_load_slope, x, 1.2e6, -9.75e7, 3.15e9)
        _same(merged_load, x, 600.0, 1.2e6, -9.75e7, 3.15e9, 1e4, 0.06)
        _same(merged_load_slope, x, 1.2e6, -9.75e7, 3.15e9, 1e4)


@pytest.mark.parametrize("faults", [None, FAULTS], ids=["nominal", "faulted"])
@pytest.mark.parametrize("x_sl", [4e-4, 2e-4])
def test_m0_jacobian_matches_differences_of_the_rhs(x_sl, faults):
    """The frozen-mode Jacobian (analytic valves, differenced chamber) against central
    differences of the compiled rhs, at states inside one mode (sl fully open, or on its
    area ramp)."""
    model = M0(faults=faults)
    x = model.initial_state()
    x[0], x[1], x[2] = 1.2, 0.05, x_sl  # sl open and moving, free
    x[13], x[15], x[14] = 4e5, 0.01, 0.02
    x[12] = x[13] * (model.p.V_d + x[15] * model.p.A_pst) / (model.p.R * 293.0)
    u = np.array([1.0, 0.0, 0.0, 0.0])
    q = model.mode(x, u)
    J = model.jac(x, u, q)
    scale = np.array([1e-3, 1e-4, 1e-9] * 4 + [1e-9, 1.0, 1e-6, 1e-7])
    for j in range(16):
        e = np.zeros(16)
        e[j] = scale[j]
        col = (model.rhs(x + e, u, q) - model.rhs(x - e, u, q)) / (2.0 * scale[j])
        np.testing.assert_allclose(J[:, j], col, rtol=2e-3, atol=1e-6 * np.max(np.abs(col)) + 1e-9)


@pytest.mark.parametrize("faults", [None, FAULTS], ids=["nominal", "faulted"])
@pytest.mark.parametrize("n_pol", [1.0, 1.4])
@pytest.mark.parametrize("name", ["M1", "M2"])
def test_m1_m2_jacobian_matches_differences_of_the_rhs(name, n_pol, faults):
    """M1/M2's analytic Jacobian against central differences of the rhs, isothermal and
    polytropic, with valves open on both sides and the piston moving (friction sigmoid steep),
    with and without faults (leak, scaled and floored areas)."""
    model = make_model(name, replace(Parameters(), {"n_pol": n_pol, "u_fr": 1e4}), faults=faults)
    u = np.array([0.7, 0.3, 0.2, 0.5])
    for x in (np.array([4e5, 0.02, 0.01]), np.array([2.5e5, -0.05, 0.004]), np.array([6e5, 1e-4, 0.016])):
        J = model.jac(x, u)
        scale = np.array([1.0, 1e-7, 1e-8])
        for j in range(3):
            e = np.zeros(3)
            e[j] = scale[j]
            col = (model.rhs(x + e, u) - model.rhs(x - e, u)) / (2.0 * scale[j])
            np.testing.assert_allclose(J[:, j], col, rtol=1e-4, atol=1e-6 * np.max(np.abs(col)) + 1e-9)


def test_linear_algebra_kernels():
    """lu_factor/lu_solve solve a random well-conditioned system like numpy does."""
    rng = np.random.default_rng(5)
    for n in (1, 3, 16):
        A = rng.normal(size=(n, n)) + n * np.eye(n)
        b = rng.normal(size=n)
        LU, piv, x = np.empty((n, n)), np.empty(n, np.int64), np.empty(n)
        assert rb.lu_factor(A, LU, piv)
        rb.lu_solve(LU, piv, b, x)
        np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-12, atol=1e-12)
    assert not rb.lu_factor(np.zeros((2, 2)), np.empty((2, 2)), np.empty(2, np.int64))


_SHORT_RUNS = """
import json, sys
import numpy as np
from epc_ros.models import make_model
from epc_ros.simulation import DutySchedule, simulate
sched = DutySchedule.from_rows([(0, 1, 1, 0, 0), (0.004, 0, 0, 0, 0), (0.008, 0, 0, 1, 1), (0.012, 0, 0, 1, 1)])
out = {}
for name in ("M0", "M1"):
    tr = simulate(make_model(name), sched, dt_out=1e-3)
    out[name] = tr.states.tolist()
json.dump(out, sys.stdout)
"""


def _short_runs(**env: str) -> dict:
    proc = subprocess.run([sys.executable, "-c", _SHORT_RUNS], env={**os.environ, **env}, check=True,
                          capture_output=True, text=True, timeout=600)
    return json.loads(proc.stdout)


def test_whole_simulation_compiled_equals_pure_python():
    """A short M0 and M1 run (valves opening and closing, events) with NUMBA_DISABLE_JIT=1,
    i.e. the stepper and the models as plain Python, gives the compiled result to rounding."""
    ref, got = _short_runs(NUMBA_DISABLE_JIT="1"), _short_runs()
    for name in ("M0", "M1"):
        np.testing.assert_allclose(np.array(got[name]), np.array(ref[name]), rtol=1e-9, atol=1e-12)
