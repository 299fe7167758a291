"""A 1 kHz offline ECU loop for the monitor tests: FaultedPlant + PositionController + EcuSupervisor,
and seeded random clutch profiles over the operating range."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from epc_ros.control import PositionController
from epc_ros.control.profiles import XRefProfile, from_knots
from epc_ros.ecu import EcuParams, EcuSupervisor
from epc_ros.faults import FaultedPlant, Scenario, parse_scenario
from epc_ros.models import Disturbances, make_model

DT = 1e-3
ON = EcuParams(flow_monitors="on")
"""Every monitor on (the flow monitors are off by default: an M0 plant breaks their mass balance)."""


def random_profile(rng: np.random.Generator, t_end: float = 2.0) -> XRefProfile:
    """Holds (0.05-0.3 s), ramps (2-100 mm/s) and steps (1 ms) between 0 and 16 mm, from rest at 0."""
    t, x = 0.1, 0.0
    knots = [(0.0, 0.0), (t, 0.0)]
    while t < t_end:
        target = float(rng.uniform(0.0, 0.016))
        kind = rng.integers(3)
        if kind == 0:  # step
            t += 1e-3
        else:  # ramp
            t += max(abs(target - x) / (rng.uniform(0.002, 0.1)), 1e-3)
        knots.append((t, target))
        t += float(rng.uniform(0.05, 0.3))
        knots.append((t, target))
        x = target
    return from_knots(knots, name="random")


def operating_point(rng: np.random.Generator) -> Disturbances:
    """p_sup 6-10 bar abs, T_amb = T_sup 263-313 K, U_sup 12 or 24 V."""
    T = float(rng.uniform(263.0, 313.0))
    return Disturbances(U_sup=float(rng.choice([12.0, 24.0])), p_sup=float(rng.uniform(6e5, 10e5)), T_sup=T, T_amb=T)


@dataclass
class LoopRun:
    """One run: per step t, true p_ch and x_pst, the duty commanded; the first time [s] each code was active."""

    t: list[float] = field(default_factory=list)
    p_ch: list[float] = field(default_factory=list)
    x_pst: list[float] = field(default_factory=list)
    duty: list[tuple[float, ...]] = field(default_factory=list)
    first: dict[str, float] = field(default_factory=dict)
    ecu: EcuSupervisor | None = None


def run_loop(profile, t_end: float, *, model: str = "M1", d: Disturbances | None = None,
             faults: Scenario | None = None, params: EcuParams | None = None, x0=None) -> LoopRun:
    """Close the loop at 1 kHz, the ECU around the law as the node does it (sample, command, update);
    ``params`` default: every monitor on (:data:`ON`)."""
    d = d or Disturbances()
    plant_model = make_model(model, d=d)
    plant = FaultedPlant(plant_model, faults or parse_scenario({"faults": []}), DT, x0)
    ctrl = PositionController(None, plant_model.p, d)
    ecu = EcuSupervisor(params or ON, timeouts=False, p=plant_model.p, d=d)
    run = LoopRun(ecu=ecu)
    u = (0.0, 0.0, 0.0, 0.0)
    started = False
    p_ch = x_pst = None
    for k in range(int(round(t_end / DT)) + 1):
        t = k * DT
        if k:
            plant.advance_to(t, u)
        plant.begin_step(t)
        p_pub, x_pub = plant.publish()
        p_ch = p_pub if p_pub is not None else p_ch
        x_pst = x_pub if x_pub is not None else x_pst
        ecu.setpoint(t, float(profile(t)))
        ecu.sample(t, p_ch, x_pst)
        if ecu.take_reset():
            started = False
        if ecu.override() is None:
            if not started:
                ctrl.reset(t, p_ch, x_pst)
                started = True
            law = tuple(float(v) for v in ctrl.update(t, p_ch, x_pst, ecu.x_ref(t, x_pst)))
            u = ecu.command(law)
            ecu.update(t, u, ctrl.last)
        else:
            u = ecu.command((0.0, 0.0, 0.0, 0.0))
        for c in ecu.memory.active_codes():
            run.first.setdefault(c.spec.name, t)
        run.t.append(t)
        true = plant.signals()
        run.p_ch.append(true["p_ch"])
        run.x_pst.append(true["x_pst"])
        run.duty.append(u)
    return run


def manifested(faulted: LoopRun, nominal: LoopRun, dx: float = 5e-4, dp: float = 3e4) -> float | None:
    """First time [s] the fault moved x_pst by more than ``dx`` [m] or p_ch by more than ``dp`` [Pa]
    against the same run without it (issue 23's definition), None if never."""
    x = np.abs(np.subtract(faulted.x_pst, nominal.x_pst)) > dx
    p = np.abs(np.subtract(faulted.p_ch, nominal.p_ch)) > dp
    k = np.flatnonzero(x | p)
    return float(faulted.t[k[0]]) if k.size else None
