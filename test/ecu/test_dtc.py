"""Trouble codes: counter debouncing (AUTOSAR DEM) and ISO 14229-1 status bits."""

from __future__ import annotations

import pytest

from epc_ros.ecu import CLEARED, CodeSpec, Debounce, EventMemory, Report, Status, dtc_text

SPEC = CodeSpec(0x080629, "position_range", "x_pst implausible", Debounce(step_failed=32, step_passed=32))


def memory() -> EventMemory:
    return EventMemory([SPEC])


def test_four_prefailed_reports_qualify_and_set_the_status_bits():
    m = memory()
    code = m.codes["position_range"]
    assert code.status == CLEARED == 0x50
    for k in range(3):
        assert not m.report("position_range", k, Report.PREFAILED)
        assert not code.active and code.fdc == 32 * (k + 1)
    assert m.report("position_range", 3, Report.PREFAILED)
    assert code.fdc == 127 and code.active
    expected = (Status.TEST_FAILED | Status.TEST_FAILED_THIS_OPERATION_CYCLE | Status.PENDING_DTC
                | Status.CONFIRMED_DTC | Status.TEST_FAILED_SINCE_LAST_CLEAR | Status.WARNING_INDICATOR_REQUESTED)
    assert code.status == expected and code.occurrences == 1 and code.first_failed == 3
    assert m.take_changed() and not m.take_changed()


def test_passing_keeps_the_history_bits_and_clear_resets_them():
    m = memory()
    m.report("position_range", 0.0, Report.FAILED)
    for k in range(3):  # jump-down: from 127 to 0 - 32, then on
        m.report("position_range", 1.0 + k, Report.PREPASSED)
        assert m.active("position_range")
    m.report("position_range", 4.0, Report.PREPASSED)
    code = m.codes["position_range"]
    assert not code.active and code.fdc == -128
    assert code.status == (Status.TEST_FAILED_THIS_OPERATION_CYCLE | Status.PENDING_DTC | Status.CONFIRMED_DTC
                           | Status.TEST_FAILED_SINCE_LAST_CLEAR)
    assert m.active_codes() == [] and m.stored_codes() == [code]
    assert m.clear() == 1
    assert code.status == CLEARED and code.fdc == 0 and code.occurrences == 0 and m.stored_codes() == []


def test_an_intermittent_fault_does_not_build_up_across_good_samples():
    """Jump-up/down: alternating bad and good samples never reach the threshold."""
    m = memory()
    for k in range(1000):
        m.report("position_range", k, Report.PREFAILED if k % 2 else Report.PREPASSED)
    assert not m.active("position_range") and m.codes["position_range"].status == CLEARED  # never completed


def test_occurrences_count_failures_not_reports():
    m = memory()
    for cycle in range(3):
        for _ in range(10):
            m.report("position_range", cycle, Report.FAILED)
        m.report("position_range", cycle, Report.PASSED)
    assert m.codes["position_range"].occurrences == 3


@pytest.mark.parametrize("number, text", [(0xC10187, "U0101-87"), (0x080531, "P0805-31"), (0x190029, "P1900-29"),
                                          (0x4123FF, "C0123-FF"), (0x9ABC00, "B1ABC-00")])
def test_trouble_code_text_as_a_scan_tool_shows_it(number, text):
    assert dtc_text(number) == text


def test_bad_debounce_and_duplicate_numbers_are_refused():
    with pytest.raises(ValueError, match="step_failed"):
        Debounce(step_failed=0)
    with pytest.raises(ValueError, match="share a number"):
        EventMemory([SPEC, CodeSpec(SPEC.number, "other", "")])
