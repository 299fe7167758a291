"""M2: the 3-state input-affine control model (EPC_MODEL.md, paper Sec. 5).

State ``x = [p_ch, v_pst, x_pst]`` [Pa, m/s, m]; input sigma_v, the total valve mass flow
into the chamber [kg/s]; no friction; disturbances ``p_amb, T_amb``.
``dx/dt = f(x) + g(x) sigma_v`` with

- ``f = [-p_ch v_pst A_pst / V, ((p_ch - p_amb) A_pst - k_pst v_pst - F_l1(x_pst)) / m_pst, v_pst]``
- ``g = [R T_amb / V, 0, 0]``, ``V = V_d + x_pst A_pst``.

Performance output ``h = x_pst`` has relative degree 3. As a plant, M2 is driven by duty
cycles through eq. 44 (:func:`epc_ros.models.m1.sigma_v`, which also needs p_sup).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import Structure
from .clutch import chamber_volume
from .m1 import M1, P_A_PST, P_R, P_T_AMB, P_V_D, drift

STRUCTURE = Structure(
    balance_volumes=("chamber", "piston"),
    control_inputs=("sigma_v",),
    disturbances=("p_amb", "T_amb"),
    parameters=("R", "A_pst", "V_d", "m_pst", "k_pst", "s_hsp", "x_hsp0", "a0", "a1", "a2", "a3"),
    hybrid_terms=(),
    relative_degree=3,
)


@dataclass(frozen=True)
class M2(M1):
    """The input-affine control model; as a plant it takes duty cycles via eq. 44."""

    name: str = "M2"
    structure: Structure = STRUCTURE
    friction: ClassVar[bool] = False  # assumption A2 of the control model

    def f(self, x: np.ndarray) -> np.ndarray:
        """Drift vector field f(x) [Pa/s, m/s^2, m/s]."""
        return np.array(drift(float(x[0]), float(x[1]), float(x[2]), 0.0, self.P))

    def g(self, x: np.ndarray) -> np.ndarray:
        """Input vector field g(x) [Pa/kg, 0, 0]: d drift / d sigma_v."""
        P = self.P
        return np.array([P[P_R] * P[P_T_AMB] / self.V(float(x[2])), 0.0, 0.0])

    def V(self, x_pst: float) -> float:
        """Chamber volume [m^3]."""
        return chamber_volume(float(x_pst), self.P[P_V_D], self.P[P_A_PST])

