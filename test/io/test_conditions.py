"""io.conditions: the conditions codec (custom_data strings and back)."""

from __future__ import annotations

import pytest

from epc_ros.io.conditions import condition_text, encode_conditions, overrides_from_conditions
from epc_ros.models import make_model
from epc_ros.models.parameters import DISTURBANCES, ParameterError, Parameters, replace
from epc_ros.simulation import conditions_of


def test_numbers_are_written_to_read_back_exactly():
    """Numbers as repr(float) (ints too, not bools), other values as text; None and '' left out."""
    assert condition_text(0.1 + 0.2) == "0.30000000000000004"
    assert condition_text(950000) == "950000.0"
    assert condition_text(True) == "True" and condition_text("M1") == "M1"
    assert encode_conditions({"model": "M1", "p_sup": 8e5, "x": None, "y": ""}) == {"model": "M1", "p_sup": "800000.0"}


def test_conditions_of_a_model_round_trip():
    """A model's conditions (name, all disturbances, non-default parameters) read back as its overrides."""
    model = make_model("M1", replace(Parameters(), {"k_pst": 123.25}))
    conditions = conditions_of(model)
    assert list(conditions) == ["model", *DISTURBANCES, "k_pst"]
    back = overrides_from_conditions({**conditions, "manoeuvre": "steps"})
    assert back == {**{n: getattr(model.d, n) for n in DISTURBANCES}, "k_pst": 123.25}
    with pytest.raises(ParameterError, match="p_sup"):
        overrides_from_conditions({"p_sup": "lots"})
