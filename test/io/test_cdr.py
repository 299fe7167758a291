"""The stamped messages' fields read from CDR bytes (io/cdr.py) equal rclpy's deserialisation."""

from __future__ import annotations

import math
import random

import pytest
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, JointState
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension

from epc_ros.io.cdr import CdrError, float64, fluid_pressure, joint_position, multi_array_label, stamp_ns


def stamped(msg, rng: random.Random):
    msg.header.stamp.sec = rng.randint(0, 2**31 - 1)
    msg.header.stamp.nanosec = rng.randint(0, 999_999_999)
    msg.header.frame_id = "f" * rng.randint(0, 9)
    return msg, msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


@pytest.mark.parametrize("seed", range(50))
def test_fields_equal_rclpys_for_random_messages(seed):
    rng = random.Random(seed)
    msg, stamp = stamped(FluidPressure(fluid_pressure=rng.uniform(0, 2e6), variance=rng.random()), rng)
    assert fluid_pressure(serialize_message(msg)) == (stamp, msg.fluid_pressure)
    names = [("j" * rng.randint(1, 7)) + str(i) for i in range(rng.randint(0, 4))]
    at = rng.randint(0, len(names))
    names.insert(at, "piston")
    values = [rng.uniform(-1, 1) for _ in names]
    msg, stamp = stamped(JointState(name=names, position=values, velocity=values[:rng.randint(0, len(names))]), rng)
    raw = serialize_message(msg)
    assert joint_position(raw, "piston") == (stamp, values[at])
    assert stamp_ns(raw) == stamp
    assert math.isnan(joint_position(raw, "crank")[1])  # no such joint


def test_a_joint_without_a_position_is_nan_and_garbage_is_refused():
    msg = JointState(name=["piston"])
    assert math.isnan(joint_position(serialize_message(msg), "piston")[1])
    raw = serialize_message(JointState(name=["piston"], position=[1.0]))
    with pytest.raises(CdrError):
        joint_position(raw[:48], "piston")  # the position (bytes 44-51) cut in half
    with pytest.raises(CdrError):
        fluid_pressure(b"\x07" * 32)



@pytest.mark.parametrize("seed", range(20))
def test_clock_stamp_and_array_label_equal_rclpys(seed):
    """/clock's time and a Float64MultiArray's first label, as rclpy serialises them."""
    rng = random.Random(seed)
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = rng.randint(0, 2**31 - 1), rng.randint(0, 999_999_999)
    assert stamp_ns(serialize_message(clock)) == clock.clock.sec * 1_000_000_000 + clock.clock.nanosec
    label = ",".join("x" * rng.randint(1, 5) for _ in range(rng.randint(0, 4)))
    dims = [MultiArrayDimension(label=label, size=3, stride=3)] * rng.randint(0, 2)
    msg = Float64MultiArray(data=[rng.random() for _ in range(3)])
    msg.layout.dim = dims
    assert multi_array_label(serialize_message(msg)) == (label if dims else "")
    with pytest.raises(CdrError):
        stamp_ns(b"\x00\x01\x00\x00\x01")


def test_float64_bytes_equal_rclpys():
    """A Float64 written by hand is byte for byte rclpy's serialisation (a composed loop's bag
    stays the same), special values included."""
    rng = random.Random(3)
    values = [0.0, -0.0, 1.0, 1e-310, -1e300, math.inf, -math.inf, math.nan, *(rng.uniform(-1, 1) for _ in range(50))]
    for v in values:
        assert float64(v) == serialize_message(Float64(data=v)), v
