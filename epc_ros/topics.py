"""Default fully qualified topic names of the external contract (ROS_INTERFACE.md)."""

from __future__ import annotations

from .models.parameters import VALVES

DUTY: dict[str, str] = {v: f"/epc/duty/{v}" for v in VALVES}
"""Duty-cycle topics (std_msgs/msg/Float64, [0, 1]) by valve."""
P_CH = "/epc/p_ch"  # std_msgs/msg/Float64, Pa absolute
X_PST = "/epc/x_pst"  # std_msgs/msg/Float64, m
STATE = "/epc/state"  # std_msgs/msg/Float64MultiArray, SI, the model's full state
X_REF = "/epc/x_ref"  # std_msgs/msg/Float64, m
DEVIATION = "/epc/deviation"  # std_msgs/msg/Float64MultiArray, [chi_p, chi_x, chi]
CLOCK = "/clock"  # rosgraph_msgs/msg/Clock

FLOAT64 = "std_msgs/msg/Float64"
FLOAT64_MULTI_ARRAY = "std_msgs/msg/Float64MultiArray"

TYPES: dict[str, str] = {
    **dict.fromkeys(DUTY.values(), FLOAT64),
    P_CH: FLOAT64,
    X_PST: FLOAT64,
    X_REF: FLOAT64,
    STATE: FLOAT64_MULTI_ARRAY,
    DEVIATION: FLOAT64_MULTI_ARRAY,
}
"""Message type of each EPC topic (what the evaluator records)."""
