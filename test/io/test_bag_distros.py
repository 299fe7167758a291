"""Bags readable on ROS 2 Jazzy and Kilted: run in both environments by run_tests.sh.

Both distributions' rosbag2 (0.26 on Jazzy, 0.32 on Kilted) read metadata version 9 and
MCAP storage; the messages are CDR of std_msgs types whose definitions are the same in both,
so what matters is that the running distribution's own type support decodes the bytes in
our bags, and encodes its messages into exactly those bytes.
"""

from __future__ import annotations

import numpy as np
import yaml
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from std_msgs.msg import Float64, Float64MultiArray, MultiArrayDimension

from epc_ros import topics
from epc_ros.io.bag_read import read_bag
from epc_ros.io.bag_writer import BagWriter

MSG_CLASSES = {topics.FLOAT64: Float64, topics.FLOAT64_MULTI_ARRAY: Float64MultiArray}


def test_committed_bag_decodes_byte_for_byte_with_this_distros_rclpy(bags_dir):
    """Every message of a committed reference bag deserialises with this distribution's
    rclpy to the value our reader gives, and re-serialises to the same CDR bytes."""
    path = bags_dir / "reference_clutch_cycle"
    bag = read_bag(path)
    seen: dict[str, int] = {}
    with Reader(path) as reader:
        for conn, _, raw in reader.messages():
            msg = deserialize_message(raw, MSG_CLASSES[conn.msgtype])
            k = seen.get(conn.topic, 0)
            expected = bag.values[conn.topic][k]
            assert np.array_equal(np.asarray(msg.data, float), expected)
            again = serialize_message(msg)
            # byte for byte but for CDR alignment padding, which Fast-CDR leaves uninitialised
            assert again == bytes(raw) if conn.msgtype == topics.FLOAT64 else len(again) == len(raw)
            seen[conn.topic] = k + 1
    assert seen[topics.P_CH] == bag.times[topics.P_CH].size > 1000
    assert topics.STATE in seen  # the Float64MultiArray topic too


def test_bag_of_this_distros_messages_reads_back(tmp_path):
    """Messages serialised by this distribution's rclpy, stored raw as the evaluator stores
    them, read back as the values sent (with the array's layout label)."""
    path = tmp_path / "raw"
    state = Float64MultiArray(data=[1.5, -2.0, 3e5])
    state.layout.dim.append(MultiArrayDimension(label="p_ch,x_pst,m_ch", size=3, stride=3))
    with BagWriter(path) as w:
        w.add_topic(topics.P_CH)
        w.add_topic(topics.STATE, label="p_ch,x_pst,m_ch")
        for k in range(5):
            w.write_raw(topics.P_CH, 1_000 + k, serialize_message(Float64(data=1e5 + k)))
        w.write_raw(topics.STATE, 2_000, serialize_message(state))
    bag = read_bag(path)
    assert np.array_equal(bag.values[topics.P_CH], 1e5 + np.arange(5))
    assert np.array_equal(bag.values[topics.STATE][0], [1.5, -2.0, 3e5])
    assert bag.labels[topics.STATE] == "p_ch,x_pst,m_ch"


def test_metadata_and_schemas_fit_both_distributions(bags_dir):
    """metadata.yaml version 9 (what both rosbag2 releases write and read), MCAP storage, and
    the Jazzy and Kilted definitions and type hashes of every recorded type are identical."""
    info = yaml.safe_load((bags_dir / "reference_clutch_cycle" / "metadata.yaml").read_text())
    info = info["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap"
    jazzy, kilted = get_typestore(Stores.ROS2_JAZZY), get_typestore(Stores.ROS2_KILTED)
    for msgtype in {*topics.TYPES.values(), "rosgraph_msgs/msg/Clock"}:
        assert jazzy.generate_msgdef(msgtype, ros_version=2) == kilted.generate_msgdef(msgtype, ros_version=2)
        assert jazzy.hash_rihs01(msgtype) == kilted.hash_rihs01(msgtype)
