"""Size index (eq. 35): weights, and counts taken from the models' structure."""

from __future__ import annotations

import dataclasses
import math

import pytest

from epc_ros.evaluation.size import PAPER, WEIGHTS, SizeCounts, size_counts, size_index
from epc_ros.models import make_model


def test_weighted_norm_by_hand():
    """xi = sqrt(sum w_k xi_k^2) with weights 4 2 2 1 1 2 1 1."""
    c = SizeCounts(1, 2, 3, 4, 5, 6, 7, 8)
    expected = math.sqrt(4 * 1 + 2 * 4 + 2 * 9 + 16 + 25 + 2 * 36 + 49 + 64)
    assert c.index() == pytest.approx(expected)
    assert WEIGHTS == (4, 2, 2, 1, 1, 2, 1, 1)


def test_counts_come_from_the_model_structure():
    """Changing a model's Structure changes its counts (nothing is hand-typed)."""
    m1 = make_model("M1")
    c = size_counts(m1, 0.5)
    assert (c.balance_volumes, c.states, c.control_inputs, c.disturbances) == (2, 3, 4, 3)
    assert c.parameters == len(m1.structure.parameters) and c.relative_time == 0.5
    fewer = dataclasses.replace(m1.structure, hybrid_terms=(), parameters=("R",))
    c2 = size_counts(dataclasses.replace(m1, structure=fewer), 0.5)
    assert (c2.hybrid_terms, c2.parameters) == (0, 1)


def test_model_counts_match_the_paper_where_it_prints_them():
    """Balance volumes, states, inputs, disturbances and hybrid terms agree with the paper."""
    for name in ("M0", "M1", "M2"):
        ours, paper = size_counts(make_model(name), 0.0), PAPER[name][0]
        for q in ("balance_volumes", "states", "control_inputs", "disturbances", "hybrid_terms"):
            assert getattr(ours, q) == getattr(paper, q), (name, q)


def test_size_index_orders_the_models():
    """M0 > M1 > M2 in size index at equal relative computational time."""
    xi = [size_counts(make_model(n), 0.1).index() for n in ("M0", "M1", "M2")]
    assert xi[0] > xi[1] > xi[2]


def test_unknown_quantities_count_zero():
    """NaN (e.g. the paper's unprinted relative degree) contributes nothing."""
    assert size_index((1, 0, 0, 0, 0, 0, math.nan, 0)) == pytest.approx(2.0)
