"""Calibration of M1/M2 against reference traces: the lumped effective areas (A6) and the
valve command dead-times, jointly over a training set, with leave-one-bag-out
cross-validation.

A fit space (:data:`MODES`) names the unknowns ``theta``: log factors on the default areas
``A_eff = alpha pi d^2 / 4`` per group of valves (``factors``: one load and one exhaust
factor, as EPC_MODEL.md describes; ``areas``: one per valve) and, for ``dead-times``, the
eight ``td_on_v`` / ``td_off_v`` in ms (so that every unknown is of order 1), for
``polytropic`` also the chamber's exponent ``n_pol`` itself (of order 1 too). scipy's
``least_squares`` (trust-region reflective, bounded) minimises ``sum_j chi_j^2`` over the
training references j, on the residuals of :func:`epc_ros.evaluation.residuals_of` (the
normalised output errors of eq. 34 with trapezoidal weights).

Every simulation goes through :func:`evaluate_candidates`, which takes a ``map``-like
callable (default: the builtin ``map``): the forward-difference Jacobian's
``len(theta) + 1`` candidates times the training references are one such call, so a
parallel map (a process pool's, a Dask client's) evaluates them side by side.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from scipy.optimize import least_squares

from ..io.atomic import atomic_text
from ..models import MODELS
from ..models.deadtime import SYMBOLS as DEAD_TIMES
from ..models.parameters import TD_MAX, VALVE_SIZE, VALVES, Parameters
from ..simulation.simulate import resimulate
from ..trace import Trace
from .indices import Deviation, deviation_of, residuals_of

FIT_RTOL = 1e-5
"""Solver tolerance during the fit: tighter than the default 1e-4, so that the residuals
are smooth enough in the unknowns for finite differences."""

DIFF_STEP = 1e-3
"""Forward-difference step on theta (log factor [-], dead-time [ms]): times max(1, |theta_i|)."""

FACTOR_RANGE = (0.1, 10.0)
"""Bounds on an area factor [-]."""

FRICTION_RANGE = (0.1, 100.0)
"""Bounds on the factor on M1's friction steepness u_fr [-] (up to 1e5 s/m: within 0.1 mm/s of
a true stick, which M0 has; the solver's cost does not change, measured), or on M2's piston
damping k_pst [-] (up to 2.25e5 Ns/m)."""

TD_START_MS: dict[str, float] = {"on": 2.0, "off": 10.0}
"""Start values of the opening / closing dead-times in a fit [ms]: M0's valves open 3-4 ms
and close 6-17 ms after the command (docs/model_notes.md)."""

TRAVEL_TIMES: tuple[str, ...] = ("td_on_small", "td_off_small", "td_on_big", "td_off_big")
"""The coil law's fitted travel times: one opening and one closing time per valve size."""

TRAVEL_START_MS: dict[tuple[str, str], float] = {
    ("on", "small"): 1.2, ("on", "big"): 3.2, ("off", "small"): 5.2, ("off", "big"): 8.8}
"""Start values of the armature travel times under the coil law [ms]: what M0's valves take
beyond the coil law's switching instants (docs/model_notes.md)."""

N_POL_RANGE = (1.0, 1.4)
"""Bounds on the chamber's polytropic exponent n_pol [-]: isothermal (A2) to adiabatic (kappa)."""

N_POL_START = 1.1
"""Start value of n_pol in a fit [-] (inside the bounds)."""

MS = 1e-3


@dataclass(frozen=True)
class FitSpace:
    """The unknowns of a calibration mode: area factor groups (group -> valves whose
    default area the factor scales), whether the piston's dissipation (``friction_symbol``: M1's
    friction steepness ``u_fr``, A5, or for M2, which has no friction, its damping ``k_pst``; as a
    log factor on its default) and the eight dead-times are fitted too; ``coils``: the model runs
    with ``valve_coils = 1`` (the dead-times are then travel times). Theta is laid out as
    :attr:`names`."""

    name: str
    groups: Mapping[str, tuple[str, ...]]
    dead_times: bool
    coils: bool = False
    friction: bool = False
    polytropic: bool = False
    friction_symbol: str = "u_fr"

    @property
    def times(self) -> tuple[str, ...]:
        """Names of the fitted times: the eight dead-time symbols, or under the coil law the four
        travel times per valve size (``td_on_small`` ...: sl and se are one valve type, bl and be
        the other, with one armature, spring and coil each)."""
        if not self.dead_times:
            return ()
        return TRAVEL_TIMES if self.coils else DEAD_TIMES

    @property
    def names(self) -> tuple[str, ...]:
        """Names of the unknowns: the factor groups, ``u_fr`` (or ``k_pst``), :attr:`times`, then ``n_pol``."""
        return (tuple(self.groups) + ((self.friction_symbol,) if self.friction else ()) + self.times
                + (("n_pol",) if self.polytropic else ()))

    def for_model(self, model: str) -> FitSpace:
        """This space for ``model``: for a model without friction (M2, A2) its piston damping
        ``k_pst`` stands in for ``u_fr`` (the one dissipation M2 has, eq. 40 without friction)."""
        has_friction = bool(getattr(MODELS[model], "friction", False))
        return self if has_friction or not self.friction else dataclasses.replace(self, friction_symbol="k_pst")

    @property
    def _n_log(self) -> int:
        return len(self.groups) + int(self.friction)

    def start(self) -> np.ndarray:
        """Start theta: factors 1, dead-times TD_START_MS (travel times TRAVEL_START_MS)."""
        if self.coils:
            tds = [TRAVEL_START_MS[name.split("_")[1], name.split("_")[2]] for name in self.times]
        else:
            tds = [TD_START_MS[name.split("_")[1]] for name in self.times]
        return np.array([0.0] * self._n_log + tds + [N_POL_START] * int(self.polytropic))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) on theta: log FACTOR_RANGE, log FRICTION_RANGE, dead-times in [0, TD_MAX] ms, N_POL_RANGE."""
        n_g, n_f, n_t, n_n = len(self.groups), int(self.friction), len(self.times), int(self.polytropic)
        lo = ([math.log(FACTOR_RANGE[0])] * n_g + [math.log(FRICTION_RANGE[0])] * n_f + [0.0] * n_t
              + [N_POL_RANGE[0]] * n_n)
        hi = ([math.log(FACTOR_RANGE[1])] * n_g + [math.log(FRICTION_RANGE[1])] * n_f + [TD_MAX / MS] * n_t
              + [N_POL_RANGE[1]] * n_n)
        return np.array(lo), np.array(hi)

    def defaults(self) -> dict[str, float]:
        """The paper's values of the unknowns (factors 1, dead-times 0, ideal valves, isothermal) as
        overrides: the uncalibrated model whatever a reference recorded (e.g. a bag of a
        calibrated plant)."""
        out = self.overrides(np.zeros(len(self.names)))
        if self.polytropic:
            out["n_pol"] = 1.0
        if self.coils:
            out["valve_coils"] = 0.0
        return out

    def factors(self, theta: np.ndarray) -> dict[str, float]:
        """Area factor per group [-] of theta."""
        return {g: float(math.exp(v)) for g, v in zip(self.groups, theta)}

    def overrides(self, theta: np.ndarray, p: Parameters | None = None) -> dict[str, float]:
        """Parameter overrides of theta: ``A_eff_<valve>`` [m^2], ``u_fr`` [s/m] (or ``k_pst`` [Ns/m]), ``td_*`` [s],
        ``n_pol`` [-]."""
        p = p or Parameters()
        out = area_overrides(self.factors(theta), self.name, p)
        if self.friction:
            out[self.friction_symbol] = float(math.exp(theta[len(self.groups)])) * getattr(p, self.friction_symbol)
        times = dict(zip(self.times, theta[self._n_log:self._n_log + len(self.times)]))
        for symbol in DEAD_TIMES if self.dead_times else ():
            kind, valve = symbol.split("_")[1:]
            value = times[f"td_{kind}_{VALVE_SIZE[valve]}"] if self.coils else times[symbol]
            out[symbol] = float(value) * MS
        if self.coils:
            out["valve_coils"] = 1.0
        if self.polytropic:
            out["n_pol"] = float(theta[-1])
        return out


MODES: dict[str, FitSpace] = {
    "factors": FitSpace("factors", {"load": ("sl", "bl"), "exhaust": ("se", "be")}, False),
    "areas": FitSpace("areas", {v: (v,) for v in VALVES}, False),
    "dead-times": FitSpace("dead-times", {v: (v,) for v in VALVES}, True),
    "coils": FitSpace("coils", {v: (v,) for v in VALVES}, True, coils=True, friction=True),
    "polytropic": FitSpace("polytropic", {v: (v,) for v in VALVES}, True, coils=True, friction=True,
                           polytropic=True),
}
"""Calibration modes: two area factors, four areas, four areas and eight dead-times, the coil
law with four areas, the friction steepness (M1) and four travel times (per valve size), and
that with the chamber's polytropic exponent."""


def area_overrides(factors: Mapping[str, float], mode: str = "factors",
                   p: Parameters | None = None) -> dict[str, float]:
    """``A_eff_<valve>`` overrides [m^2]: each group's factor times the default area."""
    p = p or Parameters()
    out: dict[str, float] = {}
    for group, valves in MODES[mode].groups.items():
        for v in valves:
            default = p.alpha * math.pi * p.valve(v, "d") ** 2 / 4.0
            out[f"A_eff_{v}"] = float(factors[group]) * default
    return out


# ---------------------------------------------------------------------- candidate evaluation
Mapper = Callable[[Callable[[Any], Any], Sequence[Any]], Iterable[Any]]
"""A ``map``-like callable: ``mapper(fn, jobs)`` yields ``fn(job)`` for each job, in order
(``map``, or :func:`epc_ros.sweep.map_batches` on a Dask client)."""


@dataclass(frozen=True)
class Job:
    """One simulation: ``model`` with ``overrides`` driven like ``reference``."""

    model: str
    reference: Trace
    overrides: Mapping[str, float]


@dataclass(frozen=True)
class Candidate:
    """One simulation of a fit: ``model`` with ``overrides`` driven like reference number
    ``k`` of the references that :func:`residuals_for` carries (a few hundred kB each: sent
    once per mapper call with the function, not once per simulation)."""

    model: str
    k: int
    overrides: Mapping[str, float]


def residuals_for(references: Sequence[Trace], job: Candidate) -> np.ndarray:
    """The residuals (eq. 34, trapezoidal weights) of one candidate (module-level: picklable)."""
    ref = references[job.k]
    return residuals_of(ref, resimulate(ref, job.model, job.overrides, rtol=FIT_RTOL))


def evaluate_candidates(model: str, references: Sequence[Trace],
                        candidates: Sequence[Mapping[str, float]], mapper: Mapper = map) -> list[np.ndarray]:
    """Residual vector of each candidate (overrides), concatenated over ``references``:
    all ``len(candidates) * len(references)`` simulations in one ``mapper`` call."""
    jobs = [Candidate(model, k, dict(c)) for c in candidates for k in range(len(references))]
    parts = list(mapper(functools.partial(residuals_for, tuple(references)), jobs))
    n = len(references)
    return [np.concatenate(parts[k * n:(k + 1) * n]) for k in range(len(candidates))]


class Objective:
    """Residuals and forward-difference Jacobian in theta of ``model`` on ``references``,
    every simulation through :func:`evaluate_candidates`; counts the simulations."""

    def __init__(self, model: str, references: Sequence[Trace], space: FitSpace, mapper: Mapper = map) -> None:
        self.model, self.references, self.space, self.mapper = model, list(references), space, mapper
        self.lower, self.upper = space.bounds()
        self.n_simulations = 0
        self._last: tuple[bytes, np.ndarray] | None = None

    def _evaluate(self, thetas: Sequence[np.ndarray]) -> list[np.ndarray]:
        self.n_simulations += len(thetas) * len(self.references)
        return evaluate_candidates(self.model, self.references,
                                   [self.space.overrides(th) for th in thetas], self.mapper)

    def residual(self, theta: np.ndarray) -> np.ndarray:
        theta = np.asarray(theta, dtype=float)
        if self._last is None or self._last[0] != theta.tobytes():
            self._last = (theta.tobytes(), self._evaluate([theta])[0])
        return self._last[1]

    def jacobian(self, theta: np.ndarray) -> np.ndarray:
        """Forward differences, stepping inward at an upper bound; f(theta) from the cache."""
        theta = np.asarray(theta, dtype=float)
        h = DIFF_STEP * np.maximum(1.0, np.abs(theta))
        h = np.where(theta + h > self.upper, -h, h)
        probes = [theta + h[i] * np.eye(theta.size)[i] for i in range(theta.size)]
        if self._last is not None and self._last[0] == theta.tobytes():
            f0, values = self._last[1], self._evaluate(probes)
        else:
            f0, *values = self._evaluate([theta, *probes])
            self._last = (theta.tobytes(), f0)
        return np.column_stack([(f - f0) / h[i] for i, f in enumerate(values)])


@dataclass(frozen=True)
class Fit:
    """A fitted theta of ``mode``, its overrides and the simulations the fit took."""

    model: str
    mode: str
    theta: np.ndarray
    overrides: dict[str, float]
    factors: dict[str, float]
    trained_on: tuple[str, ...]
    n_simulations: int


def fit(model: str, references: Mapping[str, Trace], mode: str = "dead-times", *,
        max_nfev: int = 40, mapper: Mapper = map) -> Fit:
    """Fit the unknowns of ``mode`` for ``model`` (M1 or M2) jointly to ``references``
    (name -> trace aligned on its first duty message; conditions from its custom_data)."""
    if mode not in MODES:
        raise ValueError(f"unknown calibration mode {mode!r}: expected one of {', '.join(MODES)}")
    if not references:
        raise ValueError("calibration needs at least one reference trace")
    space = MODES[mode].for_model(model)
    obj = Objective(model, list(references.values()), space, mapper)
    res = least_squares(obj.residual, space.start(), jac=obj.jacobian, bounds=(obj.lower, obj.upper),
                        method="trf", x_scale=1.0, xtol=1e-6, ftol=1e-8, max_nfev=max_nfev)
    return Fit(model, mode, res.x, space.overrides(res.x), space.factors(res.x), tuple(references),
               obj.n_simulations)


def deviations(model: str, references: Mapping[str, Trace], overrides: Mapping[str, float],
               mapper: Mapper = map) -> dict[str, Deviation]:
    """chi (eq. 33-34) of ``model`` with ``overrides`` on each reference, by name."""
    names = list(references)
    traces = mapper(_resimulate, [Job(model, references[n], dict(overrides)) for n in names])
    return {n: deviation_of(references[n], tr) for n, tr in zip(names, traces)}


def _resimulate(job: Job) -> Trace:
    return resimulate(job.reference, job.model, job.overrides)


MODE_LABELS: dict[str, str] = {"factors": "area factors", "areas": "areas", "dead-times": "areas + dead-times",
                               "coils": "coils + areas + travel times",
                               "polytropic": "coils + areas + travel times + polytropic chamber"}
"""What each mode fits, for tables (``coils`` also fits M1's u_fr or M2's k_pst: its parameter table shows it)."""


@dataclass(frozen=True)
class CrossValidation:
    """Leave-one-bag-out cross-validation of one model and mode.

    ``fit``: the fit on every training reference (what a parameter file holds);
    ``training``: its chi on each of them; ``held_out``: per reference, the chi of the fit
    on all the *others* (its fold), whose overrides are ``folds``; ``before``: uncalibrated chi.
    """

    fit: Fit
    before: dict[str, Deviation]
    training: dict[str, Deviation]
    held_out: dict[str, Deviation]
    folds: dict[str, dict[str, float]]
    n_simulations: int

    @property
    def label(self) -> str:
        return f"{self.fit.model} {MODE_LABELS[self.fit.mode]}"

    def score(self) -> float:
        """RMS of the held-out chi (the training chi without folds): lower is better."""
        d = self.held_out or self.training
        return float(np.sqrt(np.mean([x.chi ** 2 for x in d.values()])))

    def meta(self) -> dict[str, object]:
        """Provenance for the parameter file (``meta:`` section)."""
        out: dict[str, object] = {
            "model": self.fit.model,
            "mode": self.fit.mode,
            "factors": {k: round(v, 6) for k, v in self.fit.factors.items()},
            "trained_on": list(self.fit.trained_on),
            "chi_before": {k: round(d.chi, 6) for k, d in self.before.items()},
            "chi_training": {k: round(d.chi, 6) for k, d in self.training.items()},
        }
        if self.held_out:
            out["chi_held_out"] = {k: round(d.chi, 6) for k, d in self.held_out.items()}
        return out

    def summary(self) -> dict[str, Any]:
        """Everything the report shows of this variant (plain YAML types)."""
        return {
            "label": self.label, **self.meta(),
            "parameters": {k: float(v) for k, v in self.fit.overrides.items()},
            "folds": {k: {s: float(v) for s, v in o.items()} for k, o in self.folds.items()},
            "n_simulations": self.n_simulations,
        }


CV_FILE = "cross_validation.yaml"
"""Name of the cross-validation summary beside the parameter files."""


def save_cross_validation(path: str | Path, results: Sequence[CrossValidation],
                          best: Mapping[str, str]) -> None:
    """Write the summaries of ``results`` and which label is in each model's parameter
    file (``best``: model -> label) as YAML, for the report."""
    doc = {"best": dict(best), "variants": [r.summary() for r in results]}
    with atomic_text(path) as fh:
        fh.write(yaml.safe_dump(doc, sort_keys=False))


def load_cross_validation(path: str | Path) -> dict[str, Any]:
    """The document :func:`save_cross_validation` wrote; ValueError if it is not one."""
    try:
        doc = yaml.safe_load(Path(path).read_text())
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not YAML ({exc})") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("variants"), list):
        raise ValueError(f"{path}: expected a cross-validation summary with 'variants'")
    return doc


def cross_validate(model: str, references: Mapping[str, Trace], mode: str = "dead-times", *,
                   folds: bool = True, max_nfev: int = 40, mapper: Mapper = map,
                   progress: Callable[[str], None] | None = None) -> CrossValidation:
    """Fit ``mode`` on all ``references`` and, with ``folds``, once more without each one
    (from the same start, not from the full fit, so nothing of the held-out bag leaks);
    ``progress`` is told of each fit as it starts."""
    say = progress or (lambda _text: None)
    n_fits = 1 + (len(references) if folds and len(references) > 1 else 0)
    say(f"{model}:{mode}: fit 1/{n_fits} on all {len(references)} bags")
    full = fit(model, references, mode, max_nfev=max_nfev, mapper=mapper)
    n_sim = full.n_simulations
    held: dict[str, Deviation] = {}
    fold_overrides: dict[str, dict[str, float]] = {}
    if folds and len(references) > 1:
        for i, name in enumerate(references, start=2):
            say(f"{model}:{mode}: fit {i}/{n_fits} without {name}")
            rest = {k: v for k, v in references.items() if k != name}
            fold = fit(model, rest, mode, max_nfev=max_nfev, mapper=mapper)
            n_sim += fold.n_simulations
            held[name] = deviations(model, {name: references[name]}, fold.overrides, mapper)[name]
            fold_overrides[name] = fold.overrides
    return CrossValidation(
        fit=full,
        before=deviations(model, references, MODES[mode].for_model(model).defaults(), mapper),
        training=deviations(model, references, full.overrides, mapper),
        held_out=held,
        folds=fold_overrides,
        n_simulations=n_sim,
    )
