"""The message classes of the EPC topic types and the message building the nodes share."""

from __future__ import annotations

from collections.abc import Iterable

from sensor_msgs.msg import FluidPressure, JointState
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension, MultiArrayLayout

from .. import topics

MESSAGES: dict[str, type] = {topics.FLOAT64: Float64, topics.FLOAT64_MULTI_ARRAY: Float64MultiArray,
                              topics.JOINT_STATE: JointState, topics.FLUID_PRESSURE: FluidPressure}
"""The message class of each EPC topic type (:data:`epc_ros.topics.TYPES`)."""


def multi_array(values: Iterable[float], label: str = "") -> Float64MultiArray:
    """A Float64MultiArray with one dimension named ``label``."""
    data = [float(v) for v in values]
    dim = MultiArrayDimension(label=label, size=len(data), stride=len(data))
    return Float64MultiArray(layout=MultiArrayLayout(dim=[dim], data_offset=0), data=data)
