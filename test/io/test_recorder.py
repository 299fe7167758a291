"""The evaluator's recorder without ROS (io/recorder.py): scripted raw takes, the bag read back."""

from __future__ import annotations

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension

from epc_ros import topics
from epc_ros.io.bag_meta import TYPESTORE
from epc_ros.io.bag_read import fault_events, read_bag
from epc_ros.io.recorder import OUTPUTS, Recorder
from epc_ros.io.trace_bag import trace_from_bag

T0 = 1_767_225_600 * 10**9
MS = 1_000_000


class Script:
    """Stands in for a raw subscription: hands out (CDR, reception time) items in order."""

    def __init__(self, items: list[tuple[bytes, int]] | None = None) -> None:
        self.items = list(items or [])

    def take(self) -> tuple[bytes, int] | None:
        return self.items.pop(0) if self.items else None


def f64(v: float) -> bytes:
    return serialize_message(Float64(data=v))


def test_each_topics_order_is_kept_when_reception_times_disagree(tmp_path):
    """A sample whose DDS reception time is later than its successor's (repaired by a
    retransmission) stays in its topic's order; topics still interleave by reception time."""
    rec = Recorder(tmp_path / "order", (topics.P_CH, topics.X_PST), clock=False)
    late = [0, 300, 200, 400, 500]  # sample 1 received after sample 2
    sources = [(topics.P_CH, Script([(f64(1.0 + k), T0 + r) for k, r in enumerate(late)])),
               (topics.X_PST, Script([(f64(-1.0 - k), T0 + r + 10) for k, r in enumerate(late)]))]
    rec.take(sources, None)
    assert rec.close([], 0) == 0
    bag = read_bag(tmp_path / "order")
    assert bag.values[topics.P_CH].tolist() == [1.0, 2.0, 3.0, 4.0, 5.0]
    assert bag.values[topics.X_PST].tolist() == [-1.0, -2.0, -3.0, -4.0, -5.0]
    assert np.array_equal(bag.times[topics.P_CH], bag.times[topics.X_PST])  # step k's outputs share a stamp
    assert (np.diff(bag.times[topics.P_CH]) > 0).all()


def test_the_cut_holds_later_messages_for_the_next_take(tmp_path):
    """Messages received after the cut wait; a take without a cut records them."""
    rec = Recorder(tmp_path / "cut", (topics.P_CH,), clock=False)
    source = Script([(f64(float(k)), T0 + k * MS) for k in range(4)])
    rec.take([(topics.P_CH, source)], T0 + MS)
    assert rec.counts[topics.P_CH] == 2
    rec.take([(topics.P_CH, source)], None)
    assert rec.counts[topics.P_CH] == 4


def plant_step(k: int, *, x_dropped: bool) -> list[tuple[str, bytes]]:
    """Step k as a clock_mode:=sim plant publishes it: stamped outputs, Float64 outputs, /clock, state."""
    sec, nanosec = divmod(T0 + k * MS, 10**9)
    p, x = 1e5 + 100.0 * k, 1e-4 * k * k
    pressure = FluidPressure(fluid_pressure=p)
    clock = Clock()
    for stamp in (pressure.header.stamp, clock.clock):
        stamp.sec, stamp.nanosec = sec, nanosec
    types = TYPESTORE.types  # JointState as DDS delivers it (rclpy's serialize_message pads the empty effort)
    header = types["std_msgs/msg/Header"](stamp=types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec),
                                          frame_id="")
    joints = TYPESTORE.serialize_cdr(types[topics.JOINT_STATE](
        header=header, name=[topics.PISTON_JOINT], position=np.array([x]), velocity=np.zeros(1), effort=np.zeros(0)),
        topics.JOINT_STATE)
    state = Float64MultiArray(data=[p, x, 0.0])
    state.layout.dim = [MultiArrayDimension(label="p_ch,x_pst,v_pst", size=3, stride=3)]
    out = [(topics.CHAMBER_PRESSURE, serialize_message(pressure))]
    out += [] if x_dropped else [(topics.JOINT_STATES, bytes(joints))]
    out += [(topics.P_CH, f64(p))]
    out += [] if x_dropped else [(topics.X_PST, f64(x))]
    return [*out, (topics.CLOCK, serialize_message(clock)), (topics.STATE, serialize_message(state))]


def test_a_sensor_dropout_shifts_no_sample(tmp_path):
    """An x_pst dropout over steps 3-5 (no /epc/x_pst, no /epc/joint_states): every recorded
    sample keeps its step's stamp, /epc/x_pst that of its joint_states twin, and the trace
    pairs x_pst with the p_ch and state of its own step (interpolated over the gap)."""
    n, dropped = 12, range(3, 6)
    rec = Recorder(tmp_path / "dropout", OUTPUTS, clock=True)
    scripts = {t: Script() for t in (*OUTPUTS, topics.CLOCK)}
    t_rx = T0
    for k in range(n):
        for topic, data in plant_step(k, x_dropped=k in dropped):
            t_rx += 1000
            scripts[topic].items.append((data, t_rx))
    # the Float64 x_pst taken first: its twin's stamps come later in the same batch
    order = [topics.X_PST, *(t for t in (*OUTPUTS, topics.CLOCK) if t != topics.X_PST)]
    rec.take([(t, scripts[t]) for t in order], None)
    assert rec.close([], 0) == 0
    bag = read_bag(tmp_path / "dropout")
    kept = np.array([k for k in range(n) if k not in dropped])
    assert np.array_equal(bag.times[topics.X_PST], T0 + kept * MS)
    assert np.array_equal(bag.times[topics.X_PST], bag.stamps[topics.JOINT_STATES])
    assert np.array_equal(bag.times[topics.JOINT_STATES], bag.stamps[topics.JOINT_STATES])
    assert np.array_equal(bag.times[topics.P_CH], T0 + np.arange(n) * MS)
    assert np.array_equal(bag.values[topics.X_PST], 1e-4 * kept * kept)
    trace = trace_from_bag(tmp_path / "dropout", align="start")
    assert trace.t.size == n and trace.state_names == ("p_ch", "x_pst", "v_pst")
    np.testing.assert_array_equal(trace.x_pst[kept], trace.states[kept, 1])
    assert bag.custom_data["state_names"] == "p_ch,x_pst,v_pst"


def event(fault_id: str, state: str, t: float) -> bytes:
    values = [("id", fault_id), ("kind", "dropout"), ("target", "x_pst"), ("state", state),
              ("t_command", f"{t:.9f}"), ("t_step", f"{t:.9f}")]
    return serialize_message(DiagnosticStatus(name=f"epc_plant/fault/{fault_id}", message=state,
                                              values=[KeyValue(key=k, value=v) for k, v in values]))


def test_fault_events_are_a_bag_topic_of_their_own(tmp_path):
    """/epc/fault_events round-trip: recorded as received (declared with the first event),
    stamped with the latest step, read back as their values; a run without events has no topic."""
    rec = Recorder(tmp_path / "events", (topics.P_CH,), clock=False)
    rec.take([(topics.P_CH, Script([(f64(1e5), T0)])),
              (topics.FAULT_EVENTS, Script([(event("x_drop", "armed", 0.0), T0 + 5),
                                            (event("x_drop", "active", 0.003), T0 + 6)]))], None)
    rec.close([], 0)
    bag = read_bag(tmp_path / "events")
    assert np.array_equal(bag.times[topics.FAULT_EVENTS], [T0, T0])  # the latest step's stamp
    assert [(e["id"], e["state"], e["t_step"]) for e in fault_events(tmp_path / "events")] == [
        ("x_drop", "armed", "0.000000000"), ("x_drop", "active", "0.003000000")]
    assert rec.counts == {topics.P_CH: 1, topics.FAULT_EVENTS: 2}
    quiet = Recorder(tmp_path / "quiet", (topics.P_CH,), clock=False)
    quiet.take([(topics.P_CH, Script([(f64(1e5), T0)])), (topics.FAULT_EVENTS, Script())], None)
    quiet.close([], 0)
    assert fault_events(tmp_path / "quiet") == [] and topics.FAULT_EVENTS not in read_bag(tmp_path / "quiet").times


def test_duration_is_done_once_the_stamps_cover_it(tmp_path):
    """``duration``: done once the stamps span it from the first."""
    rec = Recorder(tmp_path / "dur", (topics.P_CH,), clock=False, duration=0.002)
    source = Script([(f64(0.0), T0), (f64(1.0), T0 + MS)])
    rec.take([(topics.P_CH, source)], None)
    assert not rec.done
    source.items.append((f64(2.0), T0 + 2 * MS))
    rec.take([(topics.P_CH, source)], None)
    assert rec.done
