"""The sensor stage between the model and a published signal (p_ch or x_pst).

Per step the true value ``y`` goes through, in this order:

1. gain and bias faults: ``y = g y + b``;
2. noise: the nominal sensor's (std ``SensorModel.noise``) plus every active noise fault's,
   each an independent seeded Gaussian stream; a spike fault adds its amplitude;
3. quantisation: the nominal resolution, then each active quantisation fault's:
   ``y = r round(y / r)`` (error at most r / 2);
4. delay: the value the chain gave ``n = round(delay / dt)`` steps ago (the oldest one
   while the history is shorter);
5. stuck: the value published at the fault's onset (the output of 1-4 then);
6. dropout: no value (None: no message).

An ideal nominal sensor and no active fault return ``y`` itself (bit-identical).
"""

from __future__ import annotations

import zlib
from collections import deque

import numpy as np

from .scenario import Fault, Scenario, SensorModel


def fault_rng(scenario: Scenario, fault: Fault) -> np.random.Generator:
    """The noise stream of ``fault``: its own seed, else the scenario seed and the id."""
    if fault.seed is not None:
        return np.random.default_rng(fault.seed)
    return np.random.default_rng([scenario.seed, zlib.crc32(fault.id.encode())])


def quantise(y: float, resolution: float) -> float:
    """``y`` rounded to the nearest multiple of ``resolution`` (> 0)."""
    return float(resolution * np.round(y / resolution))


class SensorChannel:
    """One published signal: its nominal sensor and the sensor faults on it.

    ``publish(value, active)`` gives the published value for this step (None: dropped) with
    the faults ``active`` (ids of this channel's faults in effect); ``onset(id)`` marks a
    stuck fault's onset so that it freezes the next published value.
    """

    def __init__(self, signal: str, scenario: Scenario, dt: float) -> None:
        self.signal = signal
        self.nominal: SensorModel = scenario.sensor(signal)
        self.faults = {f.id: f for f in scenario.faults if f.target == signal and not f.spec.physical}
        self._rng = {fid: fault_rng(scenario, f) for fid, f in self.faults.items() if f.kind == "noise"}
        self._nominal_rng = np.random.default_rng([scenario.seed, zlib.crc32(signal.encode()), 1])
        self._lag = {fid: max(0, int(round(f.params["delay"] / dt)))
                     for fid, f in self.faults.items() if f.kind == "delay"}
        self._history: deque[float] = deque(maxlen=max(self._lag.values(), default=0) + 1)
        self._frozen: dict[str, float | None] = {}

    def onset(self, fault_id: str) -> None:
        """A stuck fault ``fault_id`` of this channel starts: freeze the next published value."""
        self._frozen[fault_id] = None

    def publish(self, value: float, active: list[str]) -> float | None:
        """The published value of this step for the true ``value`` (None: dropped)."""
        y = float(value)
        faults = [self.faults[fid] for fid in active]
        for f in faults:
            if f.kind == "gain":
                y *= f.params["gain"]
            elif f.kind == "bias":
                y += f.params["bias"]
        if self.nominal.noise > 0.0:
            y += self.nominal.noise * float(self._nominal_rng.standard_normal())
        for f in faults:
            if f.kind == "noise":
                y += f.params["std"] * float(self._rng[f.id].standard_normal())
            elif f.kind == "spike":
                y += f.params["amplitude"]
        if self.nominal.resolution > 0.0:
            y = quantise(y, self.nominal.resolution)
        for f in faults:
            if f.kind == "quantisation":
                y = quantise(y, f.params["resolution"])
        if self._history.maxlen and self._history.maxlen > 1:
            self._history.append(y)
            lag = sum(self._lag[f.id] for f in faults if f.kind == "delay")
            y = self._history[max(len(self._history) - 1 - lag, 0)]
        for f in faults:
            if f.kind == "stuck":
                if self._frozen.get(f.id) is None:
                    self._frozen[f.id] = y
                y = float(self._frozen[f.id])  # type: ignore[arg-type]
        if any(f.kind == "dropout" for f in faults):
            return None
        return y
