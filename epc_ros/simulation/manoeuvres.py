"""Named clutch manoeuvres (duty schedules) and the reference cases recorded as bags.

:data:`MANOEUVRES` maps a name to a factory of its :class:`DutySchedule`;
:data:`REFERENCE_CASES` lists the reference bags of ``bags/``: a manoeuvre run by M0
under given disturbances/overrides. Duty rows are ``(t [s], sl, bl, se, be)``; every
switching time lies on the 1 ms grid, so a 1 kHz recording holds the schedule exactly.
PWM phases toggle a valve fully on/off (duty 0/1) as a real on/off valve is driven.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from .schedule import DutySchedule

Row = tuple[float, float, float, float, float]

_OFF = (0.0, 0.0, 0.0, 0.0)


def _on(*valves: int) -> tuple[float, float, float, float]:
    """Duty cycles with the valves at the given indices (0 sl, 1 bl, 2 se, 3 be) fully on."""
    return tuple(1.0 if j in valves else 0.0 for j in range(4))  # type: ignore[return-value]


def pulse_train(t0: float, t1: float, period: float, t_on: float, *valves: int) -> list[Row]:
    """Rows switching ``valves`` on for ``t_on`` at the start of each ``period`` in [t0, t1) [s].

    Times are rounded to 1 ms; the train ends with the valves off at ``t1``.
    """
    rows: list[Row] = []
    n = int(round((t1 - t0) / period))
    for k in range(n):
        start = round(t0 + k * period, 3)
        rows.append((start, *_on(*valves)))
        rows.append((round(start + t_on, 3), *_OFF))
    return rows


def reference_clutch_cycle() -> DutySchedule:
    """The public reference clutch cycle of EPC_MODEL.md (2.0 s)."""
    return DutySchedule.from_rows(
        [
            (0.00, 0, 0, 0, 0),
            (0.05, 1, 1, 0, 0),  # disengage, maximal dynamic
            (0.30, 0, 0, 0, 0),  # hold
            (0.55, 0, 0, 1, 1),  # fast engagement to the touch point
            (0.62, 0, 0, 0, 0),
            (0.70, 0, 0, 0.3, 0),  # slow clutching
            (1.15, 0, 0, 1, 1),  # final engagement
            (2.00, 0, 0, 1, 1),
        ]
    )


def steps_small() -> DutySchedule:
    """Step of the small load valve (0.05-1.30 s), hold, step of the small exhaust valve (1.40-2.50 s)."""
    return DutySchedule.from_rows(
        [(0.0, *_OFF), (0.05, *_on(0)), (1.30, *_OFF), (1.40, *_on(2)), (2.50, *_on(2))]
    )


def steps_big() -> DutySchedule:
    """Step of the big load valve (0.05-0.40 s), hold, step of the big exhaust valve (0.60-1.20 s)."""
    return DutySchedule.from_rows(
        [(0.0, *_OFF), (0.05, *_on(1)), (0.40, *_OFF), (0.60, *_on(3)), (1.20, *_on(3))]
    )


def _fill_then_drain_pulses(load: int, exhaust: int, fill: tuple[float, float],
                            drain: tuple[float, float], period: float, t_on: float,
                            t_end: float) -> DutySchedule:
    """Pulse train of valve ``load`` over ``fill``, then of ``exhaust`` over ``drain``
    (both ``t_on`` every ``period``), then ``exhaust`` held open until ``t_end`` [s]."""
    rows: list[Row] = [(0.0, *_OFF)]
    rows += pulse_train(*fill, period, t_on, load)
    rows += pulse_train(*drain, period, t_on, exhaust)
    rows += [(drain[1], *_on(exhaust)), (t_end, *_on(exhaust))]
    return DutySchedule.from_rows(rows)


def pulses_small() -> DutySchedule:
    """Pulse trains of the small valves: sl 20 ms on every 40 ms (0.05-1.25 s), hold, then
    se 20 ms on every 40 ms (1.40-2.40 s), then se held open (2.40-2.50 s)."""
    return _fill_then_drain_pulses(0, 2, (0.05, 1.25), (1.40, 2.40), 0.040, 0.020, 2.50)


def pulses_big() -> DutySchedule:
    """Pulse trains of the big valves: bl 15 ms on every 40 ms (0.05-0.45 s), hold, then
    be 15 ms on every 40 ms (0.60-1.20 s), then be held open (1.20-1.50 s)."""
    return _fill_then_drain_pulses(1, 3, (0.05, 0.45), (0.60, 1.20), 0.040, 0.015, 1.50)


def slow_clutching_pwm() -> DutySchedule:
    """The reference cycle with its slow-clutching phase as on/off PWM of se: 6 ms on
    every 20 ms (0.70-1.00 s), then 15 ms on every 50 ms (1.00-1.40 s); final engagement."""
    rows: list[Row] = [
        (0.0, *_OFF), (0.05, *_on(0, 1)), (0.30, *_OFF), (0.55, *_on(2, 3)), (0.62, *_OFF),
    ]
    rows += pulse_train(0.70, 1.00, 0.020, 0.006, 2)
    rows += pulse_train(1.00, 1.40, 0.050, 0.015, 2)
    rows += [(1.40, *_on(2, 3)), (2.00, *_on(2, 3))]
    return DutySchedule.from_rows(rows)


def pulse_sequence(t0: float, pulses: Sequence[tuple[float, int]], gap: float) -> list[Row]:
    """Rows for single-valve pulses ``(width [s], valve)`` one after another from ``t0``,
    each followed by ``gap`` [s] with all valves off (times rounded to 1 ms)."""
    rows: list[Row] = []
    t = t0
    for width, valve in pulses:
        rows.append((round(t, 3), *_on(valve)))
        rows.append((round(t + width, 3), *_OFF))
        t = round(t + width + gap, 3)
    return rows


WIDTHS_MS: tuple[int, ...] = (5, 10, 15, 20, 25, 30)
"""Pulse widths [ms] of the pulse-width manoeuvres (the range the dead-times must cover)."""


def _width_sweep(load: int, exhaust: int, repeats: int, gap: float, t_end: float) -> DutySchedule:
    """Pulses of valve ``load`` with each width of WIDTHS_MS (``repeats`` times each,
    widths rising), then of ``exhaust`` (widths falling), then ``exhaust`` held open."""
    widths = [w / 1000 for w in WIDTHS_MS for _ in range(repeats)]
    rows: list[Row] = [(0.0, *_OFF)]
    rows += pulse_sequence(0.05, [(w, load) for w in widths], gap)
    t_drain = round(rows[-1][0] + 0.1, 3)
    rows += pulse_sequence(t_drain, [(w, exhaust) for w in reversed(widths)], gap)
    t_open = round(rows[-1][0] + gap, 3)
    rows += [(t_open, *_on(exhaust)), (t_end, *_on(exhaust))]
    return DutySchedule.from_rows(rows)


def pulse_widths_small() -> DutySchedule:
    """sl pulses of 5, 10, ... 30 ms (four of each, 20 ms apart), then se pulses of
    30 ... 5 ms, then se held open until 2.6 s."""
    return _width_sweep(0, 2, 4, 0.020, 2.6)


def pulse_widths_big() -> DutySchedule:
    """bl pulses of 5, 10, ... 30 ms (one of each, 40 ms apart), then be pulses of
    30 ... 5 ms, then be held open until 1.2 s."""
    return _width_sweep(1, 3, 1, 0.040, 1.2)


def mixed_valves() -> DutySchedule:
    """Small and big valves mixed: a 12 ms bl pulse, sl pulses, a 50 ms bl pulse, sl
    and bl together, holds; then be/se pulses of 8-50 ms and se with be held open."""
    rows: list[Row] = [(0.0, *_OFF)]
    rows += pulse_sequence(0.05, [(0.012, 1), (0.020, 0), (0.008, 0), (0.050, 1), (0.030, 0)], 0.04)
    rows += [(0.40, *_on(0, 1)), (0.42, *_OFF)]
    rows += pulse_sequence(0.55, [(0.012, 3), (0.025, 2), (0.008, 3), (0.015, 2)], 0.04)
    rows += [(0.85, *_on(2, 3)), (0.87, *_OFF)]
    rows += pulse_sequence(0.95, [(0.050, 3), (0.010, 2)], 0.04)
    rows += [(1.20, *_on(2)), (1.35, *_on(2, 3)), (1.60, *_on(2, 3))]
    return DutySchedule.from_rows(rows)


MANOEUVRES: dict[str, Callable[[], DutySchedule]] = {
    "reference_clutch_cycle": reference_clutch_cycle,
    "steps_small": steps_small,
    "steps_big": steps_big,
    "pulses_small": pulses_small,
    "pulses_big": pulses_big,
    "slow_clutching_pwm": slow_clutching_pwm,
    "pulse_widths_small": pulse_widths_small,
    "pulse_widths_big": pulse_widths_big,
    "mixed_valves": mixed_valves,
}
"""Named duty-cycle manoeuvres: name -> schedule factory."""


@dataclass(frozen=True)
class ReferenceCase:
    """A reference bag: manoeuvre ``manoeuvre`` simulated by ``model`` with ``overrides``
    (disturbance or parameter symbol -> SI value) applied to the defaults."""

    name: str
    manoeuvre: str
    overrides: Mapping[str, float] = field(default_factory=dict)
    model: str = "M0"

    def schedule(self) -> DutySchedule:
        """The case's duty schedule."""
        return MANOEUVRES[self.manoeuvre]()


REFERENCE_CASES: tuple[ReferenceCase, ...] = (
    ReferenceCase("reference_clutch_cycle", "reference_clutch_cycle"),
    ReferenceCase("reference_clutch_cycle_p_sup_6bar", "reference_clutch_cycle", {"p_sup": 6e5}),
    ReferenceCase("reference_clutch_cycle_p_sup_10bar", "reference_clutch_cycle", {"p_sup": 10e5}),
    ReferenceCase("steps_small", "steps_small"),
    ReferenceCase("steps_big", "steps_big"),
    ReferenceCase("steps_small_p_sup_7p5bar", "steps_small", {"p_sup": 7.5e5}),
    ReferenceCase("pulses_small", "pulses_small"),
    ReferenceCase("pulses_big", "pulses_big"),
    ReferenceCase("slow_clutching_pwm", "slow_clutching_pwm"),
    ReferenceCase("pulse_widths_small", "pulse_widths_small"),
    ReferenceCase("pulse_widths_small_p_sup_7p5bar", "pulse_widths_small", {"p_sup": 7.5e5}),
    ReferenceCase("pulse_widths_big", "pulse_widths_big"),
    ReferenceCase("mixed_valves", "mixed_valves"),
)
"""The reference bags of ``bags/`` (directory name = case name), all made with M0."""

def reference_case(name: str) -> ReferenceCase:
    """The reference case called ``name``; KeyError naming the known ones otherwise."""
    for case in REFERENCE_CASES:
        if case.name == name:
            return case
    raise KeyError(f"unknown reference case {name!r}: expected one of "
                   + ", ".join(c.name for c in REFERENCE_CASES))
