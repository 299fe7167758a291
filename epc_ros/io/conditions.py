"""The conditions a run was made under, as a bag's ``custom_data`` strings, and back.

One codec for offline runs (:func:`epc_ros.simulation.simulate.conditions_of`), the plant
and the evaluator's recorder: numbers as ``repr(float)`` (they read back exactly), the
model name and any other value as its text. :func:`overrides_from_conditions` reads the
disturbance and parameter values back, for a re-simulation under the same conditions.
"""

from __future__ import annotations

from collections.abc import Mapping

from ..models.parameters import Disturbances, ParameterError, Parameters, symbols


def condition_text(value: object) -> str:
    """``value`` as a ``custom_data`` string: ``repr(float)`` of a number, ``str`` of anything else."""
    return repr(float(value)) if isinstance(value, (int, float)) and not isinstance(value, bool) else str(value)


def encode_conditions(values: Mapping[str, object]) -> dict[str, str]:
    """``values`` (model name, disturbances, parameter overrides) as ``custom_data``
    strings, in their order; None and empty values left out."""
    return {k: condition_text(v) for k, v in values.items() if v not in (None, "")}


def overrides_from_conditions(conditions: Mapping[str, str]) -> dict[str, float]:
    """The disturbance and parameter values in ``conditions`` (inverse of
    :func:`encode_conditions`); other keys (model, manoeuvre, state_names ...) are skipped."""
    known = set(symbols(Parameters)) | set(symbols(Disturbances))
    out: dict[str, float] = {}
    for k, v in conditions.items():
        if k in known:
            try:
                out[k] = float(v)
            except (TypeError, ValueError):
                raise ParameterError(f"{k}: expected a number in the recorded conditions, got {v!r}") from None
    return out
