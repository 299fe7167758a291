"""Traces to and from rosbag2 bags (metadata.yaml + one MCAP file, CDR std_msgs): the public
entry point, gathering the bag modules' API.

- :mod:`~epc_ros.io.bag_meta`: metadata.yaml and rosbag2's copy in the MCAP, the message
  types, :class:`BagError`;
- :mod:`~epc_ros.io.bag_writer`: :class:`BagWriter` (the recorder's writer, fsync thread);
- :mod:`~epc_ros.io.bag_read`: :func:`check_bag` (CRCs, metadata.yaml against the MCAP),
  :func:`read_bag`;
- :mod:`~epc_ros.io.bag_recover`: :func:`recover_bag` (a bag whose writer died);
- :mod:`~epc_ros.io.trace_bag`: :func:`write_trace_bag`, :func:`trace_from_bag`;
- :mod:`~epc_ros.io.bag_diff`: :func:`diff_bags`.
"""

from __future__ import annotations

from .bag_diff import diff_bags
from .bag_meta import ROSBAG2_METADATA, TYPESTORE, BagError, bag_info
from .bag_read import Bag, CheckedBag, check_bag, fault_events, read_bag, read_custom_data
from .bag_recover import Recovery, recover_bag
from .bag_writer import FLUSH_PERIOD, METADATA_PERIOD, BagWriter, float64_multi_array
from .trace_bag import BAG_EPOCH_NS, ROWS_PER_BATCH, first_duty_ns, setpoint_from_bag, trace_from_bag, write_trace_bag

__all__ = [
    "BAG_EPOCH_NS", "FLUSH_PERIOD", "METADATA_PERIOD", "ROSBAG2_METADATA", "ROWS_PER_BATCH", "TYPESTORE",
    "Bag", "BagError", "BagWriter", "CheckedBag", "Recovery", "bag_info", "check_bag", "diff_bags",
    "fault_events", "first_duty_ns", "float64_multi_array", "read_bag", "read_custom_data", "recover_bag",
    "setpoint_from_bag", "trace_from_bag", "write_trace_bag",
]
