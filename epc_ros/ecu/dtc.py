"""Diagnostic trouble codes: counter-based debouncing as AUTOSAR's DEM does it, and the
ISO 14229-1 status byte of each code. No ROS.

A monitor reports one of :class:`Report` per check. ``PREFAILED`` / ``PREPASSED`` move the
code's fault detection counter (FDC, -128..127) by ``step_failed`` / ``step_passed``; reaching
127 qualifies the test as failed, -128 as passed. ``FAILED`` / ``PASSED`` qualify at once (for
monitors that debounce in time themselves, e.g. a timeout). ``jump``: a report against the
counter's sign restarts it from 0 (AUTOSAR's jump-up and jump-down), so a failed code passes
after ceil(128 / step_passed) good reports and an intermittent fault does not build up
across good samples.

Status bits (ISO 14229-1 D.2) are kept per code: testFailed follows the last qualified
result; pendingDTC and confirmedDTC are set on the first failed qualification (a
confirmation threshold of one: an emulated ECU on a bench wants the code at once) and stay
until :meth:`EventMemory.clear`; testFailedSinceLastClear likewise;
testNotCompletedSinceLastClear and ...ThisOperationCycle are cleared by any qualified result.
"""

from __future__ import annotations

import enum
from collections.abc import Iterable
from dataclasses import dataclass, field, replace

import numpy as np

from . import _kernels
from ._kernels import FDC_MAX, FDC_MIN, debounced


class Report(enum.Enum):
    """A monitor's result of one check."""

    PREFAILED = _kernels.PREFAILED
    PREPASSED = _kernels.PREPASSED
    FAILED = _kernels.FAILED
    PASSED = _kernels.PASSED


class Status(enum.IntFlag):
    """ISO 14229-1 DTC status bits."""

    TEST_FAILED = 0x01
    TEST_FAILED_THIS_OPERATION_CYCLE = 0x02
    PENDING_DTC = 0x04
    CONFIRMED_DTC = 0x08
    TEST_NOT_COMPLETED_SINCE_LAST_CLEAR = 0x10
    TEST_FAILED_SINCE_LAST_CLEAR = 0x20
    TEST_NOT_COMPLETED_THIS_OPERATION_CYCLE = 0x40
    WARNING_INDICATOR_REQUESTED = 0x80


_REPORTS = (None, Report.PREFAILED, Report.PREPASSED, Report.FAILED, Report.PASSED)
"""Report by value (the kernels' form)."""

CLEARED = Status.TEST_NOT_COMPLETED_SINCE_LAST_CLEAR | Status.TEST_NOT_COMPLETED_THIS_OPERATION_CYCLE
"""The status of a code after a clear (and at power-up): 0x50."""


@dataclass(frozen=True)
class Debounce:
    """Counter debouncing of one code: FDC steps per PREFAILED / PREPASSED report (1..255)."""

    step_failed: int = 32
    step_passed: int = 32
    jump: bool = True

    def __post_init__(self) -> None:
        for name in ("step_failed", "step_passed"):
            value = getattr(self, name)
            if not 1 <= value <= 255:
                raise ValueError(f"{name}={value}: an FDC step is 1..255")


@dataclass(frozen=True)
class CodeSpec:
    """A trouble code: its number (3 bytes, as UDS reports it), name, meaning, debouncing and
    whether it lights the warning indicator."""

    number: int
    name: str
    meaning: str
    debounce: Debounce = Debounce()
    warning_indicator: bool = True


@dataclass
class TroubleCode:
    """One code's live record: status byte, FDC, occurrences, first and last failure [s]."""

    spec: CodeSpec
    status: Status = CLEARED
    fdc: int = 0
    occurrences: int = 0
    first_failed: float | None = None
    last_failed: float | None = None
    last_change: float | None = field(default=None)

    active: bool = False
    """testFailed: the monitor's last qualified result was failed (the status bit, kept as a
    bool: the monitors ask on every sample)."""
    mirror: tuple[np.ndarray, np.ndarray, int] | None = field(default=None, repr=False, compare=False)
    """(fdc, active, index): where an :class:`EventMemory` keeps this code's counter and testFailed for the
    compiled monitors (updated on every change)."""

    def report(self, t: float, result: Report) -> bool:
        """Apply one report at time ``t`` [s]; True if the status byte changed."""
        if self.fdc == FDC_MIN and result is not Report.PREFAILED and result is not Report.FAILED:
            return False  # qualified passed already: nothing changes (the per-sample path)
        if self.fdc == FDC_MAX and (result is Report.PREFAILED or result is Report.FAILED):
            return False
        d = self.spec.debounce
        self.fdc = debounced(self.fdc, result.value, d.step_failed, d.step_passed, d.jump)
        changed = False
        if self.fdc >= FDC_MAX:
            changed = self._qualified(t, failed=True)
        elif self.fdc <= FDC_MIN:
            changed = self._qualified(t, failed=False)
        self._sync()
        return changed

    def _sync(self) -> None:
        if self.mirror is not None:
            fdc, active, i = self.mirror
            fdc[i], active[i] = self.fdc, self.active

    def _qualified(self, t: float, failed: bool) -> bool:
        before = self.status
        status = self.status & ~(Status.TEST_NOT_COMPLETED_SINCE_LAST_CLEAR
                                 | Status.TEST_NOT_COMPLETED_THIS_OPERATION_CYCLE)
        if failed:
            if not self.status & Status.TEST_FAILED:
                self.occurrences += 1
                self.first_failed = t if self.first_failed is None else self.first_failed
                self.last_failed = t
            status |= (Status.TEST_FAILED | Status.TEST_FAILED_THIS_OPERATION_CYCLE | Status.PENDING_DTC
                       | Status.CONFIRMED_DTC | Status.TEST_FAILED_SINCE_LAST_CLEAR)
            if self.spec.warning_indicator:
                status |= Status.WARNING_INDICATOR_REQUESTED
        else:
            status &= ~(Status.TEST_FAILED | Status.WARNING_INDICATOR_REQUESTED)
        self.status = status
        self.active = failed
        if status != before:
            self.last_change = t
            return True
        return False

    def clear(self) -> None:
        """ClearDiagnosticInformation: status 0x50, counter and history reset."""
        self.status, self.fdc, self.occurrences, self.active = CLEARED, 0, 0, False
        self.first_failed = self.last_failed = self.last_change = None
        self._sync()


class EventMemory:
    """The ECU's trouble codes by name; ``changed`` is set by any status change until read
    with :meth:`take_changed`.

    For the compiled monitors (:mod:`epc_ros.ecu._kernels`) it keeps, by code index (the order of
    ``specs``), the counters :attr:`fdc`, :attr:`active` (testFailed) and the debouncing
    (:attr:`step_failed`, :attr:`step_passed`, :attr:`jump`; change it with :meth:`set_debounce`).
    """

    def __init__(self, specs: Iterable[CodeSpec]) -> None:
        self.codes = {s.name: TroubleCode(s) for s in specs}
        if len({c.spec.number for c in self.codes.values()}) != len(self.codes):
            raise ValueError("two trouble codes share a number")
        self.by_index = tuple(self.codes.values())
        self.index = {name: i for i, name in enumerate(self.codes)}
        n = len(self.by_index)
        self.fdc = np.zeros(n, dtype=np.int64)
        self.active_flags = np.zeros(n, dtype=np.bool_)
        self.step_failed, self.step_passed = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
        self.jump = np.zeros(n, dtype=np.bool_)
        for i, c in enumerate(self.by_index):
            c.mirror = (self.fdc, self.active_flags, i)
            c._sync()
            self.set_debounce(c.spec.name, c.spec.debounce)
        self._changed = False

    def set_debounce(self, name: str, debounce: Debounce) -> None:
        """Code ``name`` debounces with ``debounce`` from now on."""
        i = self.index[name]
        c = self.by_index[i]
        c.spec = replace(c.spec, debounce=debounce)
        self.step_failed[i], self.step_passed[i], self.jump[i] = debounce.step_failed, debounce.step_passed, \
            debounce.jump

    def apply(self, t: float, results: np.ndarray) -> None:
        """The reports ``results`` (:class:`Report` values by code index, 0: none) at ``t`` [s]; zeroes them."""
        for i in np.flatnonzero(results).tolist():
            self._changed |= self.by_index[i].report(t, _REPORTS[results[i]])
            results[i] = 0

    def report(self, name: str, t: float, result: Report) -> bool:
        """A monitor's report on code ``name``; True if its status changed."""
        changed = self.codes[name].report(t, result)
        self._changed |= changed
        return changed

    def active(self, name: str) -> bool:
        """Whether code ``name`` is testFailed now."""
        return self.codes[name].active

    def active_codes(self) -> list[TroubleCode]:
        """The testFailed codes (a DM1 list), by number."""
        return sorted((c for c in self.codes.values() if c.active), key=lambda c: c.spec.number)

    def stored_codes(self) -> list[TroubleCode]:
        """Codes confirmed since the last clear (active or not), by number."""
        return sorted((c for c in self.codes.values() if c.status & Status.CONFIRMED_DTC),
                      key=lambda c: c.spec.number)

    def clear(self) -> int:
        """Clear every code; the number of codes that were confirmed."""
        n = len(self.stored_codes())
        for c in self.codes.values():
            c.clear()
        self._changed = True
        return n

    def take_changed(self) -> bool:
        """Whether any status changed since the last call."""
        changed, self._changed = self._changed, False
        return changed
