"""Reference bags: round trips through rosbags and mcap, metadata, alignment, regeneration."""

from __future__ import annotations

import re
import shutil
import struct
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap_ros2.reader import read_ros2_messages
from rosbags.highlevel import AnyReader

from epc_ros import topics
from epc_ros.cli.make_bags import make_bag
from epc_ros.evaluation import deviation_of
from epc_ros.io.bag_diff import diff_bags
from epc_ros.io.bag_meta import BagError
from epc_ros.io.bag_read import check_bag, read_bag
from epc_ros.io.bag_writer import BagWriter
from epc_ros.io.trace_bag import BAG_EPOCH_NS, trace_from_bag, write_trace_bag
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


def _rosbag2_v9(info: dict, where: str) -> None:
    """``info`` decodes as rosbag2 (version 9, ``YAML::convert<BagMetadata>::decode``) reads
    it: every field it requires, of the type it converts to, and counts that add up."""
    def uint(v, what):
        assert isinstance(v, int) and not isinstance(v, bool) and v >= 0, f"{where}: {what} = {v!r}"

    assert info["version"] == 9 and info["storage_identifier"] == "mcap", where
    uint(info["duration"]["nanoseconds"], "duration")
    uint(info["starting_time"]["nanoseconds_since_epoch"], "starting_time")
    uint(info["message_count"], "message_count")
    assert isinstance(info["compression_format"], str) and isinstance(info["compression_mode"], str), where
    paths = info["relative_file_paths"]
    assert isinstance(paths, list) and len(paths) == 1 and isinstance(paths[0], str), where
    (file,) = info["files"]
    assert file["path"] == paths[0] and file["message_count"] == info["message_count"], where
    uint(file["starting_time"]["nanoseconds_since_epoch"], "files.starting_time")
    uint(file["duration"]["nanoseconds"], "files.duration")
    assert isinstance(info["custom_data"], dict), where
    assert all(isinstance(k, str) and isinstance(v, str) for k, v in info["custom_data"].items()), where
    assert isinstance(info["ros_distro"], str), where
    total = 0
    for entry in info["topics_with_message_count"]:
        meta = entry["topic_metadata"]
        assert all(isinstance(meta[k], str) for k in ("name", "type", "serialization_format",
                                                       "type_description_hash")), (where, meta)
        assert meta["serialization_format"] == "cdr", where
        assert isinstance(meta["offered_qos_profiles"], list), (where, meta)  # version 9: a sequence, not a string
        uint(entry["message_count"], f"{meta['name']} message_count")
        total += entry["message_count"]
    assert total == info["message_count"], where


def _ros2_bag_compatible(path: Path, *, complete: bool = True) -> dict:
    """metadata.yaml of the bag at ``path`` as rosbag2 reads it (:func:`_rosbag2_v9`) and,
    for a complete MCAP, what rosbag2's MCAP storage reads: profile ``ros2``, ``ros2msg``
    schemas, ``cdr`` channels with ``offered_qos_profiles`` (and ``topic_type_hash``, where
    given, equal to metadata.yaml's), statistics equal to metadata.yaml's counts, and the
    ``rosbag2`` metadata record's ``serialized_metadata`` a version-9 BagMetadata equal to
    metadata.yaml. Returns metadata.yaml's bag information."""
    from mcap.reader import make_reader

    info = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    _rosbag2_v9(info, f"{path}/metadata.yaml")
    if not complete:
        return info
    listed = {e["topic_metadata"]["name"]: e for e in info["topics_with_message_count"]}
    with open(path / info["relative_file_paths"][0], "rb") as fh:
        reader = make_reader(fh)
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        for cid, channel in summary.channels.items():
            meta = listed[channel.topic]["topic_metadata"]
            schema = summary.schemas[channel.schema_id]
            assert channel.message_encoding == "cdr" and schema.encoding == "ros2msg" and schema.name == meta["type"]
            assert yaml.safe_load(channel.metadata["offered_qos_profiles"]) == meta["offered_qos_profiles"]
            digest = meta["type_description_hash"]
            assert channel.metadata.get("topic_type_hash", digest) == digest
            assert summary.statistics.channel_message_counts.get(cid, 0) == listed[channel.topic]["message_count"]
        assert set(listed) == {c.topic for c in summary.channels.values()}
        records = [m for m in reader.iter_metadata() if m.name == "rosbag2"]
    if records:
        inner = yaml.safe_load(records[0].metadata["serialized_metadata"])
        _rosbag2_v9(inner, f"{path}: serialized_metadata")
        assert inner == info
    return info


def test_metadata_is_what_ros2_bag_reads(short_bag, bags_dir):
    """metadata.yaml and the MCAP carry what rosbag2 (version 9) reads, as rosbags' own
    writer gives it too (a committed bag), and the conditions in custom_data."""
    path, trace = short_bag
    info = _ros2_bag_compatible(path)
    _ros2_bag_compatible(bags_dir / "steps_small")
    assert info["starting_time"]["nanoseconds_since_epoch"] == BAG_EPOCH_NS
    assert info["duration"]["nanoseconds"] == 300_000_000
    assert info["message_count"] == 7 * trace.t.size
    assert all(e["message_count"] == trace.t.size for e in info["topics_with_message_count"])
    assert all(e["topic_metadata"]["type_description_hash"].startswith("RIHS01_")
               for e in info["topics_with_message_count"])
    assert (path / info["relative_file_paths"][0]).is_file()
    cd = info["custom_data"]
    assert cd["model"] == "M1" and float(cd["p_sup"]) == 8e5 and cd["manoeuvre"] == "short"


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
    from epc_ros.io.bag_meta import TYPESTORE
    from epc_ros.io.bag_writer import float64_multi_array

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


# ------------------------------------------------------------------ integrity and recovery
def _contents(bag) -> tuple:
    """A bag's decoded contents, comparable with ==."""
    return ({t: v.tobytes() for t, v in bag.times.items()}, {t: v.tobytes() for t, v in bag.values.items()},
            bag.labels, bag.custom_data)


def _data_end(data: bytes) -> int:
    """Offset of an MCAP file's DataEnd record (just before the summary the footer points to)."""
    summary_start = struct.unpack_from("<Q", data, len(data) - 8 - 20)[0]
    return summary_start - 13


def test_committed_bags_carry_their_crcs(bags_dir):
    """Every committed reference bag carries the MCAP CRCs the project's writer puts on: each
    chunk's (of its uncompressed records), the data section's and the summary's."""
    for case in REFERENCE_CASES:
        assert check_bag(bags_dir / case.name).checked == "summary, data", case.name
        data = next((bags_dir / case.name).glob("*.mcap")).read_bytes()
        chunks = [m.start() for m in re.finditer(rb"\x06", data[:_data_end(data)])]
        crcs = [struct.unpack_from("<QQQI", data, pos + 9)[3] for pos in chunks
                if data[pos + 9 + 28:pos + 9 + 36] == b"\x04\x00\x00\x00zstd"]
        assert crcs and all(crcs), case.name


def test_a_bit_flipped_in_a_committed_bag_is_refused(tmp_path, bags_dir):
    """One bit flipped at 4125 places of a committed bag's MCAP file (its header and
    declarations, both chunks and their message indexes, the rosbag2 metadata record, DataEnd,
    the summary, the footer and the closing magic: every byte of the first 400 and from 64
    before DataEnd to the end, and one in 331 between) is refused every time, BagError naming the bag: every
    byte is under a CRC or, outside one (DataEnd, the footer's CRC field, the magic), checked
    for what it must be. One in metadata.yaml (no CRC of its own, checked against the MCAP's
    copy) is refused or changes nothing read."""
    src = bags_dir / "reference_clutch_cycle"
    bag = shutil.copytree(src, tmp_path / src.name)
    want = _contents(read_bag(bag))
    mcap, meta = bag / f"{src.name}.mcap", bag / "metadata.yaml"
    data = mcap.read_bytes()
    positions = sorted({*range(400), *range(_data_end(data) - 64, len(data)), *range(0, len(data), 331)})
    assert len(positions) > 3500
    with open(mcap, "r+b", buffering=0) as fh:
        for pos in positions:
            fh.seek(pos)
            fh.write(bytes([data[pos] ^ 1 << (pos * 3) % 8]))
            with pytest.raises(BagError, match=re.escape(str(bag))):
                read_bag(bag)
            fh.seek(pos)
            fh.write(data[pos:pos + 1])
    assert mcap.read_bytes() == data
    text = meta.read_bytes()
    refused = 0
    for i, pos in enumerate(range(0, len(text), 97)):
        meta.write_bytes(text[:pos] + bytes([text[pos] ^ 1 << i % 8]) + text[pos + 1:])
        try:
            got = _contents(read_bag(bag))
        except BagError as exc:
            assert str(bag) in str(exc)
            refused += 1
        else:
            assert got == want, f"metadata.yaml byte {pos} flipped: accepted with changed contents"
    meta.write_bytes(text)
    assert refused > 0 and _contents(read_bag(bag)) == want


@pytest.mark.parametrize("compress", [True, False])
def test_bit_flipped_copies_are_refused(tmp_path, short_bag, compress):
    """A flipped bit anywhere in the MCAP is refused (BagError naming the file); one in
    metadata.yaml is refused or changes nothing read: no copy is accepted with changed values."""
    _, trace = short_bag
    ref = write_trace_bag(tmp_path / "ref", trace, extra={"manoeuvre": "short"}, compress=compress)
    want = _contents(read_bag(ref))
    mcap, meta = ref / "ref.mcap", ref / "metadata.yaml"
    originals = {mcap: mcap.read_bytes(), meta: meta.read_bytes()}
    refused = accepted = 0
    for target, n_flips in ((mcap, 200), (meta, 120)):
        data = originals[target]
        for i in range(n_flips):
            pos = (i * 7919) % len(data)
            flipped = bytearray(data)
            flipped[pos] ^= 1 << (i % 8)
            target.write_bytes(bytes(flipped))
            try:
                got = _contents(read_bag(ref))
            except BagError as exc:
                assert str(ref) in str(exc)
                refused += 1
            else:
                assert target is meta, f"MCAP byte {pos} flipped, accepted"
                assert got == want, f"metadata.yaml byte {pos} flipped: accepted with changed contents"
                accepted += 1
        target.write_bytes(data)
    assert refused >= 200 and accepted < 120, (refused, accepted)
    assert _contents(read_bag(ref)) == want


@pytest.mark.parametrize("custom, what", [
    ("[a, b]", "custom_data is a list"),
    ("just text", "custom_data is a str"),
    ("{p_sup: 950000.0}", "custom_data 'p_sup': float value"),
    ("{model: {a: 1}}", "custom_data 'model': dict value"),
])
def test_custom_data_of_wrong_shape_is_a_bag_error(tmp_path, short_bag, custom, what):
    """custom_data that is not a mapping of strings is a BagError from every reader, never a traceback."""
    from epc_ros.io.bag_read import read_custom_data

    path = tmp_path / "bad"
    shutil.copytree(short_bag[0], path)
    meta = path / "metadata.yaml"
    info = yaml.safe_load(meta.read_text())
    info["rosbag2_bagfile_information"]["custom_data"] = yaml.safe_load(custom)
    meta.write_text(yaml.safe_dump(info))
    for reader in (read_custom_data, read_bag, trace_from_bag):
        with pytest.raises(BagError, match=re.escape(what)):
            reader(path)


def _chunked_bag(path: Path, trace, compress: bool, every: int = 40) -> Path:
    """The trace as a recorder writes it: a chunk every ``every`` samples (flush_due)."""
    with BagWriter(path, {"model": trace.model}, compress=compress, flush_period=0.0) as w:
        for topic in (topics.P_CH, topics.X_PST):
            w.add_topic(topic)
        for k in range(trace.t.size):
            w.write(topics.P_CH, BAG_EPOCH_NS + k * 1_000_000, trace.p_ch[k])
            w.write(topics.X_PST, BAG_EPOCH_NS + k * 1_000_000, trace.x_pst[k])
            if k % every == every - 1:
                w.flush_due()
    return path


@pytest.mark.parametrize("compress", [False, True])
def test_cut_short_bag_is_refused_then_recovered(tmp_path, short_bag, compress):
    """A bag cut anywhere is refused by the readers; recover_bag keeps every message of the
    chunks before the cut (the cut one has no CRC to check its messages by: dropped), rosbags
    and mcap read it."""
    from mcap.reader import make_reader

    from epc_ros.io.bag_recover import recover_bag

    _, trace = short_bag
    full = _chunked_bag(tmp_path / "full", trace, compress)
    data = (full / "full.mcap").read_bytes()
    with open(full / "full.mcap", "rb") as fh:
        summary = make_reader(fh).get_summary()
    chunks = [(c.chunk_start_offset + c.chunk_length,
               (c.message_index_length - 15 * len(c.message_index_offsets)) // 16)
              for c in summary.chunk_indexes]  # (end, messages) of each chunk
    assert len(chunks) == 8 and sum(n for _, n in chunks) == 2 * trace.t.size
    for cut in sorted({*range(200, len(data), len(data) // 23), len(data) - 30, len(data) - 1}):
        bag = tmp_path / f"cut_{compress}_{cut}"
        shutil.copytree(full, bag)
        (bag / "full.mcap").write_bytes(data[:cut])
        with pytest.raises(BagError, match="epc-bag-recover"):
            read_bag(bag)
        result = recover_bag(bag)
        assert result.changed
        whole = sum(n for end, n in chunks if end <= cut)
        assert result.messages == whole, (cut, whole, result)
        got = read_bag(bag)
        n_p, n_x = (result.messages + 1) // 2, result.messages // 2  # written alternately, p_ch first
        assert got.values.get(topics.P_CH, np.zeros(0)).tobytes() == trace.p_ch[:n_p].tobytes()
        assert got.values.get(topics.X_PST, np.zeros(0)).tobytes() == trace.x_pst[:n_x].tobytes()
        assert got.custom_data == {"model": trace.model}
        assert sum(1 for _ in read_ros2_messages(str(bag / "full.mcap"))) == result.messages
        assert _ros2_bag_compatible(bag)["message_count"] == result.messages
        again = recover_bag(bag)
        assert not again.changed and again.messages == result.messages


def test_recover_leaves_an_intact_bag_unchanged(tmp_path, short_bag, bags_dir):
    """recover_bag on an intact bag (ours, or a committed one) changes no byte."""
    from epc_ros.io.bag_recover import recover_bag

    for src in (short_bag[0], bags_dir / "steps_small"):
        bag = tmp_path / src.name
        shutil.copytree(src, bag)
        before = {f.name: (f.read_bytes(), f.stat().st_mtime_ns) for f in bag.iterdir()}
        result = recover_bag(bag)
        assert not result.changed and result.messages == sum(v.size for v in read_bag(src).times.values())
        assert {f.name: (f.read_bytes(), f.stat().st_mtime_ns) for f in bag.iterdir()} == before


def test_recover_rewrites_only_a_stale_metadata_yaml(tmp_path, short_bag):
    """A complete MCAP whose metadata.yaml is stale (killed between the two) gets its
    metadata.yaml back from the MCAP's own copy; the MCAP is not touched."""
    from epc_ros.io.bag_recover import recover_bag

    bag = tmp_path / "stale"
    shutil.copytree(short_bag[0], bag)
    mcap = next(bag.glob("*.mcap"))
    before = mcap.read_bytes()
    meta = bag / "metadata.yaml"
    info = yaml.safe_load(meta.read_text())
    for entry in info["rosbag2_bagfile_information"]["topics_with_message_count"]:
        entry["message_count"] = 10
    meta.write_text(yaml.safe_dump(info))
    with pytest.raises(BagError, match="counts 10 messages"):
        read_bag(bag)
    result = recover_bag(bag)
    assert result.changed and mcap.read_bytes() == before
    _ros2_bag_compatible(bag)
    assert _contents(read_bag(bag)) == _contents(read_bag(short_bag[0]))


def test_recorder_bag_has_metadata_while_recording(tmp_path):
    """A recording bag has metadata.yaml from the start; flush_due writes chunks and keeps
    it current: counts of the messages on disk and the custom_data set meanwhile."""
    import time

    with BagWriter(tmp_path / "live", {"model": "M2"}, flush_period=0.0) as w:
        w.add_topic(topics.P_CH)
        w.write_metadata()
        info = yaml.safe_load((tmp_path / "live" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        assert info["custom_data"] == {"model": "M2"} and info["message_count"] == 0
        assert [e["topic_metadata"]["name"] for e in info["topics_with_message_count"]] == [topics.P_CH]
        for k in range(100):
            w.write(topics.P_CH, BAG_EPOCH_NS + k, float(k))
        w.set_custom_data("p_sup", "700000.0")
        time.sleep(1.05)  # METADATA_PERIOD
        w.flush_due()
        info = _ros2_bag_compatible(tmp_path / "live", complete=False)
        assert info["message_count"] == 100 and info["custom_data"] == {"model": "M2", "p_sup": "700000.0"}
        with pytest.raises(BagError, match="epc-bag-recover"):
            read_bag(tmp_path / "live")
    assert read_bag(tmp_path / "live").values[topics.P_CH].tolist() == [float(k) for k in range(100)]


def test_recover_leaves_only_the_bag_files(tmp_path, short_bag):
    """A recorder killed while rewriting metadata.yaml leaves its temporary file, a recovery
    killed before its rename its new MCAP: recover_bag removes both, the bag directory then
    holds metadata.yaml and the MCAP file only."""
    from epc_ros.io.bag_recover import recover_bag

    _, trace = short_bag
    bag = _chunked_bag(tmp_path / "killed", trace, compress=False)
    data = (bag / "killed.mcap").read_bytes()
    (bag / "killed.mcap").write_bytes(data[:len(data) // 2])
    (bag / ".metadata.yaml.tmp").write_text("rosbag2_bagfile_information: {version: 9")
    (bag / ".killed.mcap.recover").write_bytes(data[:100])
    result = recover_bag(bag)
    assert result.changed and result.messages > 0
    assert sorted(p.name for p in bag.iterdir()) == ["killed.mcap", "metadata.yaml"]
    assert sum(v.size for v in read_bag(bag).times.values()) == result.messages


@pytest.mark.parametrize("compress", [False, True])
def test_recovery_keeps_only_what_a_crc_vouches_for(tmp_path, short_bag, compress):
    """A killed recorder's bag with a bit flipped in its declarations (schema and channel
    records outside any chunk: no CRC until the file's end), or zeros over part of a chunk:
    recover_bag keeps the declarations and messages of the chunks whose CRC holds, exactly
    as written (their own copies of the declarations), skipping garbage to the next sound chunk."""
    from mcap.reader import make_reader

    from epc_ros.io.bag_recover import recover_bag

    _, trace = short_bag
    full = _chunked_bag(tmp_path / "full", trace, compress)  # chunk i: samples 40 i .. 40 i + 39
    data = (full / "full.mcap").read_bytes()
    with open(full / "full.mcap", "rb") as fh:
        starts = [c.chunk_start_offset for c in make_reader(fh).get_summary().chunk_indexes]

    def recovered(mcap: bytes) -> tuple:
        bag = tmp_path / f"case{len(list(tmp_path.iterdir()))}"
        shutil.copytree(full, bag)
        (bag / "full.mcap").write_bytes(mcap)
        recover_bag(bag)
        return _contents(read_bag(bag))

    killed = data[:starts[-1] + 60]  # cut while writing the last chunk
    want = recovered(killed)
    assert want[1][topics.P_CH] == trace.p_ch[:40 * (len(starts) - 1)].tobytes()
    for pos in range(len(MAGIC := b"\x89MCAP0\r\n"), starts[0], 7):
        flipped = bytearray(killed)
        flipped[pos] ^= 1 << (pos % 8)
        assert recovered(bytes(flipped)) == want, pos
    with pytest.raises(BagError, match="not an MCAP file"):
        recovered(b"\x89MCAP1\r\n" + killed[len(MAGIC):])
    holed = bytearray(killed)
    holed[starts[2] + 20:starts[3] + 20] = bytes(starts[3] - starts[2])  # chunk 2 and the head of 3 zeroed
    got = recovered(bytes(holed))
    assert got[1][topics.P_CH] == np.concatenate([trace.p_ch[:80], trace.p_ch[160:40 * (len(starts) - 1)]]).tobytes()
    assert got[1][topics.X_PST] == np.concatenate([trace.x_pst[:80], trace.x_pst[160:40 * (len(starts) - 1)]]).tobytes()
    assert got[3] == want[3]


def test_documented_bag_imports_are_the_bag_modules_own():
    """Every ``epc_ros.io.bags`` name the docs give (``epc_ros.io.bags.NAME``, ``from
    epc_ros.io.bags import ...``) is on the facade and is the object of the module defining it."""
    from epc_ros.io import bags
    root = Path(__file__).resolve().parents[2]
    text = "\n".join(p.read_text(encoding="utf-8") for p in [root / "README.md", *sorted((root / "docs").glob("*.md"))])
    named = set(re.findall(r"epc_ros\.io\.bags\.(\w+)", text))
    for imported in re.findall(r"from epc_ros\.io\.bags import ([\w, ]+)", text):
        named |= {n.strip() for n in imported.split(",")}
    assert {"BagWriter", "read_bag", "trace_from_bag", "fault_events"} <= named <= set(bags.__all__)
    modules = {f"epc_ros.io.{m}" for m in ("bag_meta", "bag_writer", "bag_read", "bag_recover", "trace_bag", "bag_diff")}
    for name in bags.__all__:
        obj = getattr(bags, name)
        if callable(obj):
            assert obj.__module__ in modules, name
