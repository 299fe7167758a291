"""Physical ranges of every parameter and disturbance: bounds, refusals, the documented table."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest

from epc_ros.models import make_model
from epc_ros.models.parameters import (
    Disturbances,
    ParameterError,
    Parameters,
    parse_assignments,
    replace,
    split_overrides,
    symbols,
)
from epc_ros.schema import bounds, field_of
from epc_ros.simulation.manoeuvres import reference_clutch_cycle
from epc_ros.simulation.simulate import simulate

DOC = Path(__file__).resolve().parents[2] / "docs" / "input_validation.md"
CLASSES = (Parameters, Disturbances)
FIELDS = [(cls, name) for cls in CLASSES for name in symbols(cls)]


@pytest.mark.parametrize(
    "item, pattern",
    [
        ("p_sup=1e30", r"p_sup=1e\+30 \[Pa\] is outside its physical range \[100000, 2e\+06\] Pa"),
        ("p_sup=1", r"p_sup=1.0 \[Pa\] is outside its physical range \[100000, 2e\+06\] Pa"),
        ("p_amb=2e6", r"p_amb=2000000.0 \[Pa\] is outside its physical range \[50000, 110000\] Pa"),
        ("p_amb=1e-300", r"p_amb=1e-300 \[Pa\] is outside its physical range \[50000, 110000\] Pa"),
    ],
)
def test_issue_values_refused_naming_symbol_value_and_range(item, pattern):
    """The four values issue 13 found accepted are refused with symbol, value and range."""
    with pytest.raises(ParameterError, match=pattern):
        split_overrides(parse_assignments([item]))


@pytest.mark.parametrize("cls, name", FIELDS)
def test_every_field_has_a_finite_range_around_its_default(cls, name):
    """Each field's range is finite, ordered and holds the EPC_MODEL.md default."""
    lo, hi = bounds(field_of(cls, name))
    assert math.isfinite(lo) and math.isfinite(hi) and lo < hi
    default = getattr(cls(), name)
    assert default is None or lo <= default <= hi


COMPANIONS = {  # values of the other side of a cross-field rule that let each end pass
    "p_sup": {"p_amb": 0.5e5},
    "p_amb": {"p_sup": 2e6},
    "x_lim1": {"x_lim2_small": 5e-3, "x_lim2_big": 5e-3},
    "x_lim2_small": {"x_lim1": -1e-3},
    "x_lim2_big": {"x_lim1": -1e-3},
    "x_pst_lim1": {"x_pst_lim2": 0.2},
    "x_pst_lim2": {"x_pst_lim1": -0.05},
}


@pytest.mark.parametrize("cls, name", FIELDS)
def test_range_is_closed_and_its_outside_refused(cls, name):
    """Both ends are accepted; one ulp outside, inf and NaN are refused naming the symbol."""
    lo, hi = bounds(field_of(cls, name))
    others = COMPANIONS.get(name, {})
    for value in (lo, hi):
        assert getattr(replace(cls(), {**others, name: value}), name) == value
    for value in (np.nextafter(lo, -np.inf), np.nextafter(hi, np.inf), math.inf, math.nan):
        with pytest.raises(ParameterError, match=rf"^{name}\b"):
            replace(cls(), {**others, name: value})


def test_field_of_unknown_name_refused():
    """A name that is no field is a ParameterError naming it."""
    with pytest.raises(ParameterError, match="p_supply"):
        field_of(Disturbances, "p_supply")


@pytest.mark.parametrize("p_sup, p_amb", [(1.0e5, 1.0e5), (1.05e5, 1.1e5), (1.1e5, 1.1e5)])
def test_supply_must_lie_above_ambient(p_sup, p_amb):
    """p_sup <= p_amb (both inside their ranges) is refused by construction and by replace."""
    with pytest.raises(ParameterError, match=r"p_sup=.* must be above p_amb"):
        Disturbances(p_sup=p_sup, p_amb=p_amb)
    with pytest.raises(ParameterError, match="p_sup"):
        replace(Disturbances(), {"p_sup": p_sup, "p_amb": p_amb})
    with pytest.raises(ParameterError, match="p_sup"):
        replace(Disturbances(p_amb=p_amb), {"p_sup": p_sup})


def test_documented_table_matches_the_code():
    """docs/input_validation.md lists every field with exactly the range bounds() gives."""
    rows = {}
    for line in DOC.read_text().splitlines():
        m = re.match(r"\| `([\w, `]+)` \| ([-+.\de]+) \| ([-+.\de]+) \| ([^|]+) \|", line)
        if m:
            for name in re.findall(r"\w+", m.group(1)):
                rows[name] = (float(m.group(2)), float(m.group(3)), m.group(4).strip())
    expected = {name: bounds(field_of(cls, name)) for cls, name in FIELDS}
    assert {k: v[:2] for k, v in rows.items()} == expected
    units = {f.name: f.metadata["unit"] for cls in CLASSES for f in dataclasses.fields(cls)}
    assert all(rows[k][2] == units[k] for k in rows)


EXTREMES = [
    {"p_sup": 2e6, "p_amb": 0.5e5},
    {"p_sup": 1.2e5, "p_amb": 1.1e5},
    {"T_sup": 233.15, "T_amb": 233.15, "U_sup": 6.0},
    {"T_sup": 398.15, "T_amb": 398.15, "U_sup": 48.0},
]


@pytest.mark.parametrize("model", ["M0", "M1", "M2"])
def test_models_stay_physical_at_the_disturbance_extremes(model):
    """At the corners of the disturbance ranges every model runs the reference cycle and
    keeps p_amb <= p_ch <= p_sup (within 0.1 %) and the piston inside its stops."""
    p0 = Parameters()
    for ov in EXTREMES:
        p, d = split_overrides(ov)
        tr = simulate(make_model(model, p, d), reference_clutch_cycle(), 2.0)
        assert np.all(np.isfinite(tr.p_ch)) and np.all(np.isfinite(tr.x_pst)), ov
        assert d.p_amb * 0.999 <= tr.p_ch.min() and tr.p_ch.max() <= d.p_sup * 1.001, ov
        assert tr.x_pst.min() > -1e-6 and tr.x_pst.max() < p0.x_pst_lim2, ov
