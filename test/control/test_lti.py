"""The closed-form ZOH discretisation (nilpotent N = A + w I) against scipy's expm."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm, matrix_balance

from epc_ros.control.lti import NotNilpotentError, ZohLti
from epc_ros.control.observer import PistonObserver, PressureObserver
from epc_ros.control.reference import ReferenceShaper
from epc_ros.models import Disturbances, Parameters

P, D = Parameters(), Disturbances()
DTS = [0.0, *np.geomspace(1e-7, 0.05, 25)]


def _parts() -> dict[str, ZohLti]:
    parts = {"reference 120": ReferenceShaper(120.0)._lti, "pressure 300": PressureObserver(P, D, 300.0)._lti,
             "pressure 3000": PressureObserver(P, D, 3000.0)._lti}
    for order in (0, 1, 2):
        for w in (30.0, 300.0, 3000.0):
            parts[f"piston order {order} {w:g}"] = PistonObserver(P, D, w, order)._lti
    return parts


PARTS = _parts()


def _augmented(lti: ZohLti) -> np.ndarray:
    n, m = lti.B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = lti.A, lti.B
    return M


@pytest.mark.parametrize("name", sorted(PARTS))
def test_closed_form_equals_expm_of_augmented_matrix(name: str) -> None:
    """[[Ad, Bd], [0, I]] equals expm([[A, B], [0, 0]] dt) to ~1e-13 for dt in {0} and 1e-7 .. 0.05 s.

    The error is measured in the balanced coordinates of the augmented matrix (a diagonal
    similarity, i.e. each state in its natural unit): in SI units the entries span 10 decades
    and an elementwise error of a near-cancelled entry says nothing about either method.
    """
    lti = PARTS[name]
    n, m = lti.B.shape
    M = _augmented(lti)
    _, (s, _) = matrix_balance(M, permute=False, separate=True)
    scale = (1.0 / s)[:, None] * s[None, :]
    worst = 0.0
    for dt in DTS:
        E = expm(M * dt)
        Ad, Bd = lti.matrices(dt)
        X = np.block([[Ad, Bd], [np.zeros((m, n)), np.eye(m)]])
        worst = max(worst, np.linalg.norm((X - E) * scale, 2) / np.linalg.norm(E * scale, 2))
        # step() is the same map (state and input of unit size in the balanced coordinates)
        q = np.linspace(1.0, 2.0, n) * s[:n]
        w = np.linspace(-1.0, 0.5, m) * s[n:]
        ref = E[:n, :n] @ q + E[:n, n:] @ w
        got = np.array(lti.step(list(q), list(w), dt))
        assert np.linalg.norm((got - ref) / s[:n]) <= 1e-12 * max(1.0, np.linalg.norm(ref / s[:n]))
    assert worst < 1e-12, worst


def test_dt_zero_is_the_identity_exactly() -> None:
    """dt = 0 gives Ad = I, Bd = 0 and step() returns the state unchanged, bit for bit."""
    for lti in PARTS.values():
        Ad, Bd = lti.matrices(0.0)
        assert np.array_equal(Ad, np.eye(lti.n)) and not Bd.any()
        q = list(np.linspace(0.1, 0.9, lti.n))
        assert lti.step(q, [1.0] * lti.m, 0.0) == q


def test_sub_microsecond_steps_are_not_rounded_away() -> None:
    """A 0.1 us step moves the state (the old 1 us cache returned the identity)."""
    lti = PARTS["piston order 2 300"]
    q0 = [0.0, 0.01, 0.0, 0.0]
    assert lti.step(q0, [0.0, 0.0], 1e-7)[0] == pytest.approx(1e-9, rel=1e-3)


def test_integrator_chain_omega_zero() -> None:
    """omega = 0 (double integrator): Ad = [[1, t], [0, 1]], Bd = [t^2/2, t]."""
    lti = ZohLti(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([0.0, 1.0]))
    Ad, Bd = lti.matrices(0.3)
    np.testing.assert_allclose(Ad, [[1.0, 0.3], [0.0, 1.0]], rtol=1e-15)
    np.testing.assert_allclose(Bd[:, 0], [0.045, 0.3], rtol=1e-15)


def test_distinct_eigenvalues_are_refused() -> None:
    """A matrix with two distinct eigenvalues is refused with a clear message."""
    with pytest.raises(NotNilpotentError, match="not nilpotent"):
        ZohLti(np.array([[-1.0, 0.0], [0.0, -2.0]]), np.array([1.0, 1.0]))
    with pytest.raises(NotNilpotentError):
        ZohLti(np.array([[-300.0, 1.0], [-1.0, -300.0]]), np.array([1.0, 0.0]))  # complex pair
