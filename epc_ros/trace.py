"""The trace type: a simulated or recorded run, shared by simulation, io and evaluation."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Trace:
    """A simulated (or recorded) run on a uniform or non-uniform time base.

    t [s]; p_ch [Pa, absolute]; x_pst [m]; duty (len(t), 4) duty cycles in force;
    states (len(t), n) full model state named by ``state_names``; ``conditions`` are the
    disturbances and parameter overrides it was made under (strings, as in bag custom_data).
    """

    t: np.ndarray
    p_ch: np.ndarray
    x_pst: np.ndarray
    duty: np.ndarray
    states: np.ndarray
    state_names: tuple[str, ...]
    model: str
    conditions: dict[str, str] = field(default_factory=dict)
    wall_time: float = float("nan")
    solver_stats: dict[str, int] = field(default_factory=dict)

    def state(self, name: str) -> np.ndarray:
        """Column ``name`` of the full state."""
        return self.states[:, self.state_names.index(name)]
