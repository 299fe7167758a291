"""The few fields a real-time reader needs from the plant's stamped messages, read straight from
their CDR bytes, and a std_msgs/Float64 written as them (no ROS here).

Turning a serialised sensor_msgs/JointState into a Python message costs about 22 us here, a
FluidPressure 17 us (a Float64 6 us); reading the stamp and one value with ``struct`` costs
about 1-2 us. The controller's subscriptions take the raw bytes (rclpy ``raw=True``) and read
them with these functions. A composed loop hands its Float64 messages to DDS as bytes
(:func:`float64`: 1.6 us a publish less than rclpy's conversion of the message).

CDR (XCDR1, as rmw's): a 4-byte encapsulation header whose second byte says the byte order
(1: little-endian), then the fields, each aligned to its size counted from the end of the
header; a string is a uint32 length (with its NUL) and the bytes; a sequence a uint32 count
and the elements.
"""

from __future__ import annotations

import struct

_ORDER = {0: ">", 1: "<"}
_U32 = {o: struct.Struct(o + "I") for o in "<>"}
_STAMP = {o: struct.Struct(o + "iI") for o in "<>"}
_F64 = {o: struct.Struct(o + "d") for o in "<>"}
_FLOAT64_MSG = struct.Struct("<4sd")
LITTLE_ENDIAN = b"\x00\x01\x00\x00"
"""Encapsulation header of little-endian CDR."""


class CdrError(ValueError):
    """Bytes that are not the expected message."""


def float64(value: float) -> bytes:
    """A serialised std_msgs/Float64 of ``value``, little-endian: the bytes rclpy's
    ``serialize_message`` gives on a little-endian host."""
    return _FLOAT64_MSG.pack(LITTLE_ENDIAN, value)


def _order(raw: bytes, size: int = 16) -> str:
    if len(raw) < size or raw[0] != 0 or raw[1] not in _ORDER:
        raise CdrError("not a CDR message")
    return _ORDER[raw[1]]


def stamp_ns(raw: bytes) -> int:
    """The leading builtin_interfaces/Time [ns] of a serialised message: a rosgraph_msgs/Clock's
    ``clock``, a stamped message's ``header.stamp``."""
    sec, nanosec = _STAMP[_order(raw, 12)].unpack_from(raw, 4)
    return sec * 1_000_000_000 + nanosec


def multi_array_label(raw: bytes) -> str:
    """The label of the first dimension of a serialised std_msgs/Float64MultiArray ('' if none)."""
    o = _order(raw, 8)
    try:
        (count,) = _U32[o].unpack_from(raw, 4)
        if count == 0:
            return ""
        (n,) = _U32[o].unpack_from(raw, 8)
        if n == 0 or len(raw) < 12 + n:
            raise CdrError("a truncated Float64MultiArray")
        return raw[12:11 + n].decode()
    except (struct.error, UnicodeDecodeError):
        raise CdrError("a truncated Float64MultiArray") from None


def _after_header(raw: bytes, o: str) -> tuple[int, int]:
    """(stamp [ns], offset after std_msgs/Header's frame_id)."""
    sec, nanosec = _STAMP[o].unpack_from(raw, 4)
    (n,) = _U32[o].unpack_from(raw, 12)
    return sec * 1_000_000_000 + nanosec, 16 + n


def _align(pos: int, size: int) -> int:
    """``pos`` moved to the next multiple of ``size`` counted from the end of the encapsulation header."""
    return 4 + ((pos - 4 + size - 1) & -size)


def fluid_pressure(raw: bytes) -> tuple[int, float]:
    """(header stamp [ns], fluid_pressure [Pa]) of a serialised sensor_msgs/FluidPressure."""
    o = _order(raw)
    try:
        stamp, pos = _after_header(raw, o)
        (p,) = _F64[o].unpack_from(raw, _align(pos, 8))
    except struct.error:
        raise CdrError("a truncated FluidPressure") from None
    return stamp, p


def joint_position(raw: bytes, joint: str) -> tuple[int, float]:
    """(header stamp [ns], position of ``joint``) of a serialised sensor_msgs/JointState; NaN
    when the message names no such joint or gives it no position."""
    o = _order(raw)
    u32 = _U32[o]
    try:
        stamp, pos = _after_header(raw, o)
        pos = _align(pos, 4)
        (count,) = u32.unpack_from(raw, pos)
        pos += 4
        index = -1
        wanted = joint.encode()
        for i in range(count):
            pos = _align(pos, 4)
            (n,) = u32.unpack_from(raw, pos)
            if index < 0 and raw[pos + 4:pos + 3 + n] == wanted:
                index = i
            pos += 4 + n
        pos = _align(pos, 4)
        (n_pos,) = u32.unpack_from(raw, pos)
        if not 0 <= index < n_pos:
            return stamp, float("nan")
        (x,) = _F64[o].unpack_from(raw, _align(pos + 4, 8) + 8 * index)
    except struct.error:
        raise CdrError("a truncated JointState") from None
    return stamp, x
