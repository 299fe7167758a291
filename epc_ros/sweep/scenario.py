"""One scenario of a sweep: a model with overrides, simulated (or in closed loop), summarised.

:func:`evaluate` runs exactly what ``epc-sim --model M --duty D --set ...`` runs
(:func:`~epc_ros.simulation.simulate` on the same schedule and output grid), or with a
set-point profile :func:`~epc_ros.control.run_closed_loop` as ``epc-closed-loop`` does,
and reduces the trace to one row of figures. Any error of the scenario itself (a
non-physical override, a solver failure) becomes the row's ``status``.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..control import ControllerParams, PositionController, XRefProfile, figures, run_closed_loop
from ..evaluation import deviation_of
from ..io.conditions import overrides_from_conditions
from ..models import make_model
from ..models._jit import FINGERPRINT
from ..models.parameters import split_overrides
from ..simulation import DutySchedule, Stepper, Trace, simulate

OUTPUT_COLUMNS = ("p_ch_max", "x_pst_max", "p_ch_end", "x_pst_end")
"""Always in a row: max and final p_ch [Pa, absolute] and x_pst [m] on the output grid."""
DEVIATION_COLUMNS = ("chi_p", "chi_x", "chi")
"""With a reference: deviation indices (eq. 33-34) [-], as ``epc-eval`` computes them."""
TRACKING_COLUMNS = ("rms_error", "max_error", "rms_error_set", "switches")
"""Closed loop: RMS and max |x_pst - x_r| [m], RMS |x_pst - x_ref| [m], valve switchings."""
OK = "ok"

Value = float | int | str


@dataclass(frozen=True)
class SweepSpec:
    """What every scenario of a sweep shares; a scenario adds its grid row's overrides.

    Open loop: ``schedule`` (duty cycles, zero-order hold) to ``t_end`` [s] (default its
    last row), outputs every ``dt_out`` [s]. Closed loop: ``profile`` (x_ref set-points)
    to ``t_end`` (default its end), controller sample time ``dt`` [s], default controller
    parameters. ``overrides``: symbol -> value under every scenario (``--set``).
    ``reference``: a trace to compute chi_p, chi_x, chi against. ``rtol``: the solver's
    relative tolerance (open loop).
    """

    model: str
    schedule: DutySchedule | None = None
    profile: XRefProfile | None = None
    t_end: float | None = None
    dt_out: float = 1e-3
    dt: float = 1e-3
    overrides: Mapping[str, float] = field(default_factory=dict)
    reference: Trace | None = None
    rtol: float = 1e-4

    def __post_init__(self) -> None:
        if (self.schedule is None) == (self.profile is None):
            raise ValueError("a sweep needs either a duty schedule or a set-point profile")
        for name in ("dt_out", "dt", "rtol"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be > 0, got {value}")
        if self.t_end is not None and not (math.isfinite(self.t_end) and self.t_end > 0):
            raise ValueError(f"t_end must be > 0, got {self.t_end}")
        r = self.reference
        if r is not None and r.states.size:  # ship only what the indices read to the workers
            object.__setattr__(self, "reference", Trace(
                t=r.t, p_ch=r.p_ch, x_pst=r.x_pst, duty=np.empty((r.t.size, 0)),
                states=np.empty((r.t.size, 0)), state_names=(), model=r.model, conditions=dict(r.conditions)))

    @classmethod
    def resimulating(cls, reference: Trace, model: str, *, rtol: float = 1e-4) -> SweepSpec:
        """Scenarios that drive ``model`` like ``reference`` (its duty cycles from t = 0, its
        recorded conditions, span and sample interval) and score them against it: a row's
        chi is ``deviation_of(reference, resimulate(reference, model, overrides))``."""
        keep = reference.t >= -1e-12
        t = reference.t[keep]
        if t.size < 2:
            raise ValueError("the reference has fewer than two samples from t = 0 on")
        return cls(model, schedule=DutySchedule.from_samples(t, reference.duty[keep]), t_end=float(t[-1]),
                   dt_out=float(np.median(np.diff(t))), overrides=overrides_from_conditions(reference.conditions),
                   reference=reference, rtol=rtol)

    @property
    def columns(self) -> tuple[str, ...]:
        """The result columns of a row (after the grid's, before ``status``)."""
        return (OUTPUT_COLUMNS + (DEVIATION_COLUMNS if self.reference is not None else ())
                + (TRACKING_COLUMNS if self.profile is not None else ()))

    def describe(self) -> dict[str, str]:
        """Every input that decides the rows, each as a short string or hash (for resume)."""
        def h(*arrays: np.ndarray) -> str:
            d = hashlib.sha256()
            for a in arrays:
                d.update(np.ascontiguousarray(a, dtype=float).tobytes())
            return d.hexdigest()[:20]

        out = {"model": self.model, "t_end": repr(self.t_end), "kernels": FINGERPRINT,
               "set": ",".join(f"{k}={v!r}" for k, v in sorted(self.overrides.items()))}
        if self.schedule is not None:
            out.update(duty=h(self.schedule.t, self.schedule.duty), dt_out=repr(self.dt_out))
            if self.rtol != 1e-4:
                out["rtol"] = repr(self.rtol)
        if self.profile is not None:
            out.update(closed_loop=h(self.profile.t, self.profile.x_ref), dt=repr(self.dt))
        if self.reference is not None:
            r = self.reference
            out["reference"] = h(r.t, r.p_ch, r.x_pst)
        return out


def evaluate(spec: SweepSpec, overrides: Mapping[str, float]) -> dict[str, Value]:
    """The row of one scenario: :data:`SweepSpec.columns` and ``status`` (``ok`` or its error)."""
    try:
        p, d = split_overrides({**spec.overrides, **overrides})
        model = make_model(spec.model, p, d)
        row: dict[str, float]
        if spec.schedule is not None:
            trace = simulate(model, spec.schedule, spec.t_end, dt_out=spec.dt_out, rtol=spec.rtol)
            row = {}
        elif spec.profile is not None:
            t_end = spec.profile.t_end if spec.t_end is None else spec.t_end
            res = run_closed_loop(model, PositionController(ControllerParams()), spec.profile, t_end, spec.dt)
            fig = figures(res)
            row = {"rms_error": fig.rms_error, "max_error": fig.max_error,
                   "rms_error_set": fig.rms_error_set, "switches": int(fig.switches)}
            trace = Trace(t=res.t, p_ch=res.p_ch, x_pst=res.x_pst, duty=res.duty,
                          states=np.empty((res.t.size, 0)), state_names=(), model=res.model)
        else:  # SweepSpec refuses this
            raise ValueError("a sweep needs either a duty schedule or a set-point profile")
        row = {"p_ch_max": float(np.max(trace.p_ch)), "x_pst_max": float(np.max(trace.x_pst)),
               "p_ch_end": float(trace.p_ch[-1]), "x_pst_end": float(trace.x_pst[-1]), **row}
        if spec.reference is not None:
            dev = deviation_of(spec.reference, trace)
            row.update(chi_p=dev.chi_p, chi_x=dev.chi_x, chi=dev.chi)
        bad = [k for k, v in row.items() if not math.isfinite(v)]
        if bad:
            return {"status": f"non-finite result: {', '.join(bad)}"}
        return {**row, "status": OK}
    except Exception as exc:
        return {"status": f"{type(exc).__name__}: {exc}".replace("\n", " ")}


def warm_kernels(model: str) -> str:
    """Load (or compile, the first time) ``model``'s compiled kernels in this process; returns
    their sources' fingerprint (what tells one epc_ros version from another)."""
    Stepper(make_model(model)).advance_to(2e-3, np.full(4, 0.5))
    return FINGERPRINT
