"""Named x_ref set-point profiles: piecewise linear in time, with a ``t,x_ref`` CSV form."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io.table import TableError, read_table, write_table
from ..timebase import first_not_increasing


class ProfileError(ValueError):
    """A malformed set-point profile."""


@dataclass(frozen=True)
class XRefProfile:
    """Set-point x_ref(t) [m], linear between knots ``(t[k], x_ref[k])`` [s, m], held outside.

    A step is two knots ``step`` apart; the controller's reference shaping takes it at the actuator's speed.
    """

    t: np.ndarray
    x_ref: np.ndarray
    name: str = "custom"

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        x = np.asarray(self.x_ref, dtype=float)
        if t.ndim != 1 or t.size == 0 or t.shape != x.shape:
            raise ProfileError("a profile needs one x_ref per time")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
            raise ProfileError("t, x_ref: values must be finite numbers")
        if first_not_increasing(t) is not None:
            raise ProfileError("t: times must increase strictly")
        t.setflags(write=False)
        x.setflags(write=False)
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "x_ref", x)

    @property
    def t_end(self) -> float:
        return float(self.t[-1])

    def __call__(self, t: float | np.ndarray) -> float | np.ndarray:
        """x_ref [m] at time(s) ``t`` [s]."""
        out = np.interp(t, self.t, self.x_ref)
        return float(out) if np.ndim(out) == 0 else out

    def to_csv(self, path: str | Path) -> None:
        """Write the knots as ``t,x_ref`` (atomically)."""
        write_table(path, ("t", "x_ref"), np.column_stack([self.t, self.x_ref]))

    @classmethod
    def from_csv(cls, path: str | Path) -> XRefProfile:
        """Read ``t,x_ref`` knots (bounded, checked: :func:`epc_ros.io.table.read_table`);
        raises ProfileError."""
        try:
            _, a = read_table(path, ("t", "x_ref"), numeric=("t", "x_ref"))
        except TableError as exc:
            raise ProfileError(str(exc)) from None
        try:
            return cls(a[:, 0], a[:, 1], name=Path(path).stem)
        except ProfileError as exc:
            raise ProfileError(f"{path}: {exc}") from None


def from_knots(knots: Sequence[tuple[float, float]], name: str = "custom") -> XRefProfile:
    """Profile from ``(t [s], x_ref [m])`` knots."""
    a = np.asarray(knots, dtype=float).reshape(-1, 2)
    return XRefProfile(a[:, 0], a[:, 1], name=name)


STEP = 1e-3
"""Duration [s] of a set-point step in the named profiles."""


def clutch_engagement() -> XRefProfile:
    """Disengage to 15 mm, fast to the touch point 8 mm, slow clutching to 3 mm, engage (2.2 s)."""
    s = STEP
    return from_knots(
        [
            (0.0, 0.0), (0.10, 0.0),
            (0.10 + s, 0.015), (0.60, 0.015),   # disengage
            (0.60 + s, 0.008), (0.90, 0.008),   # fast to the touch point
            (1.60, 0.003),                      # slow clutching (ramp, 7.1 mm/s)
            (1.70, 0.003), (1.70 + s, 0.0),     # final engagement
            (2.20, 0.0),
        ],
        name="clutch_engagement",
    )


def clutch_ramps() -> XRefProfile:
    """The clutch manoeuvre as ramps (3.0 s): 0 -> 14 mm in 0.2 s (70 mm/s), hold, 14 -> 8 mm in
    0.1 s (60 mm/s), hold, slow clutching 8 -> 3 mm in 0.8 s (6.25 mm/s), hold, 3 -> 0 mm in 0.2 s."""
    return from_knots(
        [
            (0.0, 0.0), (0.1, 0.0),
            (0.3, 0.014), (0.7, 0.014),   # disengage
            (0.8, 0.008), (1.1, 0.008),   # to the touch point
            (1.9, 0.003), (2.2, 0.003),   # slow clutching
            (2.4, 0.0), (3.0, 0.0),       # final engagement
        ],
        name="clutch_ramps",
    )


def step_5mm(t_step: float = 0.4, t_end: float = 1.0) -> XRefProfile:
    """Settle at 3 mm, then a 5 mm step to 8 mm at ``t_step`` [s], held to ``t_end`` [s]."""
    return from_knots(
        [(0.0, 0.003), (t_step, 0.003), (t_step + STEP, 0.008), (t_end, 0.008)], name="step_5mm"
    )


def random_profile(seed: int, duration: float = 6.0) -> XRefProfile:
    """Seeded clutch set-point [m] from rest at 0 over about ``duration`` [s]: holds (0.2-1 s),
    steps (each then held) and ramps (2-100 mm/s log-uniform, at most 2 s; half of them held) to
    targets uniform in 0-16 mm."""
    rng = np.random.default_rng(seed)
    t, x = 0.2, 0.0
    knots = [(0.0, 0.0), (t, x)]
    while t < duration:
        kind = int(rng.integers(3))
        if kind == 0:  # hold
            t += rng.uniform(0.2, 1.0)
        else:
            target = x
            while abs(target - x) < 0.5e-3:
                target = rng.uniform(0.0, 16e-3)
            if kind == 1:  # step
                t += STEP
            else:  # ramp
                speed = math.exp(rng.uniform(math.log(2e-3), math.log(0.1)))
                span = min(abs(target - x), 2.0 * speed)
                target, t = x + math.copysign(span, target - x), t + span / speed
            x = target
            if kind == 1 or rng.uniform() < 0.5:  # a step is always held, a ramp may go on into the next move
                knots.append((t, x))
                t += rng.uniform(0.2, 1.0)
        knots.append((t, x))
    knots.append((t + 0.3, x))
    return from_knots(knots, name=f"random_{seed}")


PROFILES: dict[str, Callable[[], XRefProfile]] = {
    "clutch_engagement": clutch_engagement,
    "clutch_ramps": clutch_ramps,
    "step_5mm": step_5mm,
}
