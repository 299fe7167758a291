"""float_text.format_rows writes exactly what Python's ``%`` formatting writes."""

from __future__ import annotations

import numpy as np
import pytest

from epc_ros.io.float_text import format_rows

SPECIAL = [0.0, -0.0, np.nan, np.inf, -np.inf, 1e-4, 9.9999999995e-5, 0.0001, 1e10, 9999999999.5, 9999999999.4,
           1e9, 123456789.0, 0.5, 0.25, 2.5e-5, 1e-5, 5e-324, 2.2250738585072014e-308, 1e-300, 1e300,
           1.7976931348623157e308, 0.1, 0.3, 12345678905.0, 1234567890.5, 0.00048828125, 1e100, 1e-100,
           999999999.95, 0.001, 1.0, 10.0, 100.0, 1e16, 123.456, 0.000123456789012]


def _python(table: np.ndarray, digits: int) -> str:
    row = ",".join([f"%.{digits}g"] * table.shape[1]) + "\n"
    return "".join(row % tuple(r) for r in table.tolist())


def _tables() -> list[np.ndarray]:
    rng = np.random.default_rng(21)
    n = 20_000
    special = np.array(SPECIAL)
    return [
        rng.standard_normal((n, 4)) * 10.0 ** rng.integers(-12, 13, (n, 4)),  # every notation
        rng.integers(0, 2**63, (n, 3), dtype=np.int64).view(np.float64),  # any bit pattern
        rng.integers(-10**6, 10**6, (n, 2)) / 2.0 ** rng.integers(0, 45, (n, 2)),  # short binary fractions: ties
        np.column_stack([special, -special, special[::-1]]),
        (np.arange(n) * 1e-3)[:, None],  # an output grid
        np.repeat(rng.uniform(0, 1, (n // 100, 3)), 100, axis=0),  # runs of equal values (copied text)
    ]


@pytest.mark.parametrize("digits", [10, 1, 6, 15])
def test_format_rows_equals_python_percent_g(digits: int) -> None:
    for table in _tables():
        assert format_rows(table, digits) == _python(table, digits)


def test_format_rows_refuses_what_it_cannot_write() -> None:
    with pytest.raises(ValueError, match="digits"):
        format_rows(np.zeros((1, 1)), 16)
    with pytest.raises(ValueError, match="dimensions"):
        format_rows(np.zeros(3))
    assert format_rows(np.zeros((0, 3))) == ""
