"""Reference bags: round trips through rosbags and mcap, metadata, alignment, regeneration."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader

from epc_ros import topics
from epc_ros.cli.make_bags import make_bag
from epc_ros.evaluation import deviation_of
from epc_ros.io.bags import BAG_EPOCH_NS, BagError, BagWriter, diff_bags, read_bag, trace_from_bag, write_trace_bag
from epc_ros.simulation import REFERENCE_CASES, DutySchedule
from epc_ros.simulation.simulate import simulate_named

SHORT = DutySchedule.from_rows([(0.0, 0, 0, 0, 0), (0.02, 1, 1, 0, 0), (0.15, 0, 0, 1, 1), (0.3, 0, 0, 1, 1)])


@pytest.fixture(scope="module")
def short_bag(tmp_path_factory) -> tuple[Path, object]:
    """An M1 trace of a 0.3 s manoeuvre written as a bag."""
    trace = simulate_named("M1", SHORT, {"p_sup": 8e5})
    path = write_trace_bag(tmp_path_factory.mktemp("bags") / "short", trace, extra={"manoeuvre": "short"})
    return path, trace


def test_roundtrip_through_rosbags(short_bag):
    """Every message read back with rosbags' AnyReader equals the trace it came from."""
    path, trace = short_bag
    stamps, values = [], []
    with AnyReader([path]) as reader:
        conns = [c for c in reader.connections if c.topic == topics.P_CH]
        for conn, t_ns, raw in reader.messages(connections=conns):
            stamps.append(t_ns)
            values.append(reader.deserialize(raw, conn.msgtype).data)
    assert np.array_equal(values, trace.p_ch)
    assert np.array_equal(np.array(stamps, dtype=np.int64) - BAG_EPOCH_NS,
                          np.round(trace.t * 1e9).astype(np.int64))


def test_roundtrip_through_mcap_ros2(short_bag):
    """The mcap reader with mcap-ros2-support decodes the same outputs, duties and state."""
    path, trace = short_bag
    got: dict[str, list] = {}
    for m in read_ros2_messages(str(next(path.glob("*.mcap")))):
        msg = m.ros_msg
        got.setdefault(m.channel.topic, []).append(list(msg.data) if m.channel.topic == topics.STATE else msg.data)
    assert np.array_equal(got[topics.X_PST], trace.x_pst)
    assert np.array_equal(got[topics.DUTY["bl"]], trace.duty[:, 1])
    assert np.array_equal(np.array(got[topics.STATE]), trace.states)


def test_metadata_has_ros2_bag_info_fields(short_bag):
    """metadata.yaml carries what `ros2 bag info` reads, and the conditions in custom_data."""
    path, trace = short_bag
    info = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    for key in ("version", "storage_identifier", "duration", "starting_time", "message_count",
                "topics_with_message_count", "relative_file_paths", "files", "custom_data"):
        assert key in info, key
    assert info["storage_identifier"] == "mcap"
    assert info["starting_time"]["nanoseconds_since_epoch"] == BAG_EPOCH_NS
    assert info["duration"]["nanoseconds"] == 300_000_000
    assert info["message_count"] == 7 * trace.t.size
    for entry in info["topics_with_message_count"]:
        meta = entry["topic_metadata"]
        assert {"name", "type", "serialization_format", "offered_qos_profiles"} <= set(meta)
        assert meta["serialization_format"] == "cdr" and entry["message_count"] == trace.t.size
    assert (path / info["relative_file_paths"][0]).is_file()
    cd = info["custom_data"]
    assert cd["model"] == "M1" and float(cd["p_sup"]) == 8e5 and cd["manoeuvre"] == "short"
    assert all(isinstance(v, str) for v in cd.values())


def test_time_shift_removed_by_duty_alignment(tmp_path, short_bag):
    """A bag recorded 0.7 s later, with outputs before its first duty message, deviates 0."""
    ref_path, trace = short_bag
    with BagWriter(tmp_path / "late") as w:
        t0 = BAG_EPOCH_NS + 700_000_000
        for k in range(50):  # plant publishing before any duty message arrives
            w.write(topics.P_CH, t0 - (50 - k) * 1_000_000, 1e5)
            w.write(topics.X_PST, t0 - (50 - k) * 1_000_000, 0.0)
        for k, t in enumerate(trace.t):
            tk = t0 + int(round(t * 1e9))
            for j, topic in enumerate(topics.DUTY.values()):
                w.write(topic, tk, trace.duty[k, j])
            w.write(topics.P_CH, tk, trace.p_ch[k])
            w.write(topics.X_PST, tk, trace.x_pst[k])
    late = trace_from_bag(tmp_path / "late")
    assert late.t[0] == pytest.approx(-0.05)
    d = deviation_of(trace_from_bag(ref_path), late)
    assert d.chi == 0.0 and d.coverage == pytest.approx(1.0)


def test_unpaired_output_timestamps_are_interpolated(tmp_path):
    """x_pst stamped 0.5 ms after p_ch (receipt stamps) is interpolated onto p_ch's times."""
    with BagWriter(tmp_path / "jitter") as w:
        w.write(topics.DUTY["sl"], BAG_EPOCH_NS, 1.0)
        for k in range(11):
            t = BAG_EPOCH_NS + k * 1_000_000
            w.write(topics.P_CH, t, 1e5 + k)
            w.write(topics.X_PST, t + 500_000, 1e-3 * (k + 0.5))
    tr = trace_from_bag(tmp_path / "jitter")
    assert tr.t.size == 10  # the last p_ch sample lies before the last x_pst, the first after
    np.testing.assert_allclose(tr.t, 1e-3 * np.arange(1, 11), atol=1e-12)
    np.testing.assert_allclose(tr.x_pst, 1e-3 * np.arange(1, 11), atol=1e-12)


def test_committed_bags_cover_every_case(bags_dir):
    """Each reference case has a committed bag recording its manoeuvre and conditions."""
    for case in REFERENCE_CASES:
        bag = read_bag(bags_dir / case.name, only=[topics.P_CH])
        assert bag.custom_data["manoeuvre"] == case.manoeuvre
        assert bag.custom_data["model"] == "M0"
        for name, value in case.overrides.items():
            assert float(bag.custom_data[name]) == value
        assert bag.times[topics.P_CH].size == int(round(case.schedule().t_end * 1000)) + 1


def test_regeneration_reproduces_committed_bags(tmp_path, bags_dir):
    """Regenerating every reference bag gives the committed messages and custom_data."""
    for case in REFERENCE_CASES:
        fresh = make_bag(case, tmp_path)
        assert diff_bags(bags_dir / case.name, fresh) == [], case.name


def test_diff_bags_detects_a_change(tmp_path, short_bag):
    """diff_bags reports a bag whose outputs differ (so the regeneration test can fail)."""
    path, trace = short_bag
    other = write_trace_bag(tmp_path / "short", type(trace)(**{**trace.__dict__, "p_ch": trace.p_ch + 1.0}))
    assert any("/epc/p_ch" in d for d in diff_bags(path, other))


def test_write_raw_stores_the_bytes_as_given(tmp_path):
    """write_raw stores CDR bytes unchanged: rosbags and mcap decode them to the very doubles sent."""
    from epc_ros.io.bags import TYPESTORE, float64_multi_array

    values = [np.nextafter(1.0, 2.0), -0.0, 5e-324, 1e308, np.pi]
    raw = [TYPESTORE.serialize_cdr(TYPESTORE.types[topics.FLOAT64](data=v), topics.FLOAT64) for v in values]
    state = TYPESTORE.serialize_cdr(float64_multi_array([1.5, -2.25], "a,b"), topics.FLOAT64_MULTI_ARRAY)
    with BagWriter(tmp_path / "raw") as w:
        w.add_topic(topics.P_CH)
        w.add_topic(topics.STATE)
        for k, data in enumerate(raw):
            w.write_raw(topics.P_CH, BAG_EPOCH_NS + k, bytes(data))
        w.write_raw(topics.STATE, BAG_EPOCH_NS, bytes(state))
        with pytest.raises(BagError, match="not declared"):
            w.write_raw(topics.X_PST, BAG_EPOCH_NS, bytes(raw[0]))
    bag = read_bag(tmp_path / "raw")
    assert bag.values[topics.P_CH].tobytes() == np.array(values).tobytes()
    assert bag.times[topics.P_CH].tolist() == [BAG_EPOCH_NS + k for k in range(len(values))]
    assert bag.labels[topics.STATE] == "a,b" and bag.values[topics.STATE].tolist() == [[1.5, -2.25]]
    got = [m.ros_msg.data for m in read_ros2_messages(str(next((tmp_path / "raw").glob("*.mcap"))))
           if m.channel.topic == topics.P_CH]
    assert np.array(got).tobytes() == np.array(values).tobytes()
