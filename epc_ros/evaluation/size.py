"""Size and complexity index of the paper (eq. 35): ``xi = sqrt( sum_k w_k xi_k^2 )``.

The eight quantities xi_k: balance volumes, states, control inputs, disturbances,
parameters, hybrid terms, relative degree (all counted from a model's ``structure`` and
``state_names``) and the relative computational time (wall-clock time / simulated time,
measured). Weights 4 2 2 1 1 2 1 1 (paper, Sec. 4.1).
"""

from __future__ import annotations

import math
from dataclasses import astuple, dataclass, fields

from ..models.base import Model

WEIGHTS: tuple[float, ...] = (4, 2, 2, 1, 1, 2, 1, 1)
"""w_1..w_8 of eq. 35, in the order of :class:`SizeCounts`' fields."""


@dataclass(frozen=True)
class SizeCounts:
    """The size quantities xi_1..xi_8 of one model (counts [-]; time ratio [s/s])."""

    balance_volumes: float
    states: float
    control_inputs: float
    disturbances: float
    parameters: float
    hybrid_terms: float
    relative_degree: float
    relative_time: float

    def index(self, weights: tuple[float, ...] = WEIGHTS) -> float:
        """The size index xi of eq. 35."""
        return size_index(astuple(self), weights)


LABELS: dict[str, str] = {
    "balance_volumes": "balance volumes",
    "states": "states",
    "control_inputs": "control inputs",
    "disturbances": "disturbances",
    "parameters": "parameters",
    "hybrid_terms": "hybrid terms",
    "relative_degree": "relative degree",
    "relative_time": "relative computational time",
}
"""Row labels, by field name."""

QUANTITIES: tuple[str, ...] = tuple(f.name for f in fields(SizeCounts))

PAPER: dict[str, tuple[SizeCounts, float]] = {
    # counts and relative times as printed; relative degree not printed (nan); the
    # published xi as the second item (it cannot be recomputed from the printed counts).
    "M0": (SizeCounts(10, 16, 4, 5, 83, 12, math.nan, 35.8), 382.9),
    "M1": (SizeCounts(2, 3, 4, 3, 12, 1, math.nan, 12.6), 77.7),
    "M2": (SizeCounts(2, 3, 1, 2, 8, 0, math.nan, 8.6), 52.8),
}
"""The paper's published size quantities (Fig. 9 / Sec. 4) and size indices."""


def size_index(values: tuple[float, ...], weights: tuple[float, ...] = WEIGHTS) -> float:
    """``sqrt(sum w_k xi_k^2)``; NaN entries (quantities not known) count as 0."""
    if len(values) != len(weights):
        raise ValueError(f"expected {len(weights)} quantities, got {len(values)}")
    return math.sqrt(sum(w * v * v for w, v in zip(weights, values) if not math.isnan(v)))


def size_counts(model: Model, relative_time: float) -> SizeCounts:
    """The size quantities of ``model``, counted from its structure and state names;
    ``relative_time`` is measured by the caller (wall-clock s per simulated s)."""
    s = model.structure
    return SizeCounts(
        balance_volumes=len(s.balance_volumes),
        states=len(model.state_names),
        control_inputs=len(s.control_inputs),
        disturbances=len(s.disturbances),
        parameters=len(s.parameters),
        hybrid_terms=len(s.hybrid_terms),
        relative_degree=s.relative_degree,
        relative_time=relative_time,
    )
