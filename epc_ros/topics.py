"""Topics of the external contract (ROS_INTERFACE.md).

The constants are the names a node in the root namespace uses (``/epc/p_ch`` ...): what
bags store and readers look up. Nodes create their publishers and subscriptions with
:func:`local` names (``epc/p_ch``), which ROS resolves in the node's namespace, so that
``-r __ns:=/left`` moves a whole actuator to ``/left/epc/...``; ``/clock`` and
``/diagnostics`` stay global.
"""

from __future__ import annotations

from .models.parameters import VALVES

DUTY: dict[str, str] = {v: f"/epc/duty/{v}" for v in VALVES}
"""Duty-cycle topics (std_msgs/msg/Float64, [0, 1]) by valve."""
P_CH = "/epc/p_ch"  # std_msgs/msg/Float64, Pa absolute
X_PST = "/epc/x_pst"  # std_msgs/msg/Float64, m
STATE = "/epc/state"  # std_msgs/msg/Float64MultiArray, SI, the model's full state
X_REF = "/epc/x_ref"  # std_msgs/msg/Float64, m
X_REF_PREVIEW = "/epc/x_ref_preview"  # std_msgs/msg/Float64, m: x_ref t_preview ahead (optional extension)
DEVIATION = "/epc/deviation"  # std_msgs/msg/Float64MultiArray, [chi_p, chi_x, chi]
JOINT_STATES = "/epc/joint_states"  # sensor_msgs/msg/JointState: joint PISTON_JOINT, x_pst [m], v_pst [m/s], stamp t_k
CHAMBER_PRESSURE = "/epc/chamber_pressure"  # sensor_msgs/msg/FluidPressure: p_ch [Pa abs], stamp t_k
PISTON_JOINT = "piston"
"""The joint name of the piston in ``/epc/joint_states``."""
FAULT_EVENTS = "/epc/fault_events"  # diagnostic_msgs/msg/DiagnosticStatus: the plant's fault changes
DTC = "/epc/dtc"  # diagnostic_msgs/msg/DiagnosticArray: the controller's trouble codes and status bits
CLOCK = "/clock"  # rosgraph_msgs/msg/Clock, global
DIAGNOSTICS = "/diagnostics"  # diagnostic_msgs/msg/DiagnosticArray, global

GLOBAL: frozenset[str] = frozenset({CLOCK, DIAGNOSTICS})
"""Topics that stay in the root namespace whatever the node's namespace."""

FLOAT64 = "std_msgs/msg/Float64"
FLOAT64_MULTI_ARRAY = "std_msgs/msg/Float64MultiArray"
JOINT_STATE = "sensor_msgs/msg/JointState"
FLUID_PRESSURE = "sensor_msgs/msg/FluidPressure"
STAMPED: frozenset[str] = frozenset({JOINT_STATE, FLUID_PRESSURE})
"""Types with a ``header.stamp``: the plant's step time."""
DIAGNOSTIC_STATUS = "diagnostic_msgs/msg/DiagnosticStatus"
"""Type of ``/epc/fault_events`` (recorded by the evaluator as its own bag topic)."""
TWINS: dict[str, str] = {X_PST: JOINT_STATES, P_CH: CHAMBER_PRESSURE}
"""Each Float64 output and its stamped twin: the plant publishes (or a sensor dropout skips)
both in the same step."""

TYPES: dict[str, str] = {
    **dict.fromkeys(DUTY.values(), FLOAT64),
    P_CH: FLOAT64,
    X_PST: FLOAT64,
    X_REF: FLOAT64,
    X_REF_PREVIEW: FLOAT64,
    STATE: FLOAT64_MULTI_ARRAY,
    JOINT_STATES: JOINT_STATE,
    CHAMBER_PRESSURE: FLUID_PRESSURE,
    DEVIATION: FLOAT64_MULTI_ARRAY,
}
"""Message type of each EPC topic (what the evaluator records)."""


def local(topic: str) -> str:
    """The name a node creates ``topic`` with: relative for the EPC topics (resolved in the
    node's namespace), absolute for :data:`GLOBAL` ones."""
    return topic if topic in GLOBAL else topic.lstrip("/")


def canonical(name: str) -> str:
    """The contract name (``/epc/...``) of an EPC topic given relative or absolute; raises
    ValueError for a name that is not an EPC topic."""
    topic = "/" + name.lstrip("/")
    if topic not in TYPES:
        raise ValueError(f"{name!r} is not an EPC topic ({', '.join(local(t) for t in TYPES)})")
    return topic
