"""Parameters and disturbances: values, overrides, refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from epc_ros.models import make_model
from epc_ros.models.parameters import (
    Disturbances,
    ParameterError,
    Parameters,
    load_parameter_file,
    parse_assignments,
    replace,
    save_parameter_file,
    split_overrides,
    valid_duty,
)


def test_defaults_match_epc_model_md():
    """A few table values and the derived effective area alpha pi d^2/4."""
    p, d = Parameters(), Disturbances()
    assert (d.U_sup, d.p_sup, d.T_sup, d.p_amb, d.T_amb) == (24.0, 9.5e5, 293.0, 1e5, 293.0)
    assert p.c1 == 1e7 and p.c_pst == 1e8 and p.A_pst == 0.0227 and p.mu_pst == 0.135
    assert p.A_eff("bl") == pytest.approx(0.63 * math.pi * 0.0035**2 / 4)
    assert p.F_l(0.0) == pytest.approx(p.s_hsp * p.x_hsp0)  # rests engaged at x = 0


@pytest.mark.parametrize(
    "name, value",
    [("p_sup", -1.0), ("T_amb", 0.0), ("p_amb", float("nan")), ("U_sup", -24.0)],
)
def test_impossible_disturbance_refused_by_name(name, value):
    """Negative/zero/NaN disturbances raise ParameterError naming the symbol."""
    with pytest.raises(ParameterError, match=name):
        replace(Disturbances(), {name: value})


@pytest.mark.parametrize("name, value",
                         [("m_pst", 0.0), ("m_small", -0.01), ("kappa", 1.0), ("alpha", 1.5), ("A_pst", 0.0)])
def test_impossible_parameter_refused_by_name(name, value):
    """Zero mass, kappa <= 1, alpha > 1, zero area are refused with the symbol named."""
    with pytest.raises(ParameterError, match=name):
        replace(Parameters(), {name: value})


def test_unknown_name_and_bad_assignment_refused():
    """Unknown symbols and malformed NAME=VALUE give clear errors."""
    with pytest.raises(ParameterError, match="p_supply"):
        split_overrides({"p_supply": 7e5})
    with pytest.raises(ParameterError, match="NAME=VALUE"):
        parse_assignments(["p_sup"])
    with pytest.raises(ParameterError, match="p_sup"):
        parse_assignments(["p_sup=abc"])


def test_overrides_split_between_parameters_and_disturbances():
    """--set style overrides land in the right dataclass."""
    p, d = split_overrides(parse_assignments(["p_sup=7e5", "mu_pst=0.1"]))
    assert d.p_sup == 7e5 and p.mu_pst == 0.1 and Parameters().mu_pst == 0.135


def test_parameter_file_round_trip(tmp_path):
    """save_parameter_file -> load_parameter_file gives the same overrides; bad files refused."""
    path = tmp_path / "cal.yaml"
    save_parameter_file(path, {"A_eff_sl": 1.1e-6, "p_sup": 8e5}, meta={"chi": 0.05})
    assert load_parameter_file(path) == {"A_eff_sl": 1.1e-6, "p_sup": 8e5}
    path.write_text("A_eff_xx: 1.0\n")
    with pytest.raises(ParameterError, match="A_eff_xx"):
        load_parameter_file(path)


def test_nonpositive_reluctance_at_stroke_limit_refused():
    """M0 refuses a magnetic circuit whose reluctance would vanish inside the stroke."""
    with pytest.raises(ParameterError, match="Rel"):
        make_model("M0", replace(Parameters(), {"Rel": 1e6}))


def test_valid_duty_is_a_finite_number_in_the_unit_interval():
    """valid_duty: 0, 1 and between; not NaN, inf or outside [0, 1]; for numbers and arrays alike."""
    values = [0.0, 1.0, 0.5, -0.0, -1e-300, 1.0000000000000002, math.nan, math.inf, -math.inf]
    want = [True, True, True, True, False, False, False, False, False]
    assert [bool(valid_duty(v)) for v in values] == want
    assert valid_duty(np.array(values)).tolist() == want
