"""``epc_loop``: plant, controller and replay in one process on one executor (the way a ROS 2
component container composes nodes), for the fast lockstep closed loop.

Each node keeps its own name, parameters (``--params-file`` sections by node name; a ``-p``
without a node prefix reaches every node that declares it) and topics, so a recorder or any
other node on the graph sees exactly what the separate processes would publish; the
messages between the three are delivered inside the process, bypassing DDS
(:class:`~epc_ros.nodes.intra.LocalDelivery`, as rclcpp's intra-process communication).
Typical use (what ``launch_scripts/closed_loop.sh`` runs)::

    epc-loop --ros-args --params-file launch_scripts/epc_params.yaml -p lockstep:=true \\
        -p clock_mode:=sim -p model:=M0 -p file:=launch_scripts/manoeuvres/clutch_engagement.csv \\
        -p t_end:=2.2 -p wait_for_subscribers:=3

It stops when the replay has answered the last step (or at SIGINT/SIGTERM). For real-time
(wall-clock) loops run the nodes as separate processes: they then share no interpreter lock.
"""

from __future__ import annotations

from .controller import ControllerNode
from .intra import LocalDelivery, use_profile
from .plant import PlantNode
from .process import run
from .replay import ReplayNode


def main(args: list[str] | None = None) -> None:
    """Entry point of ``epc-loop`` / ``ros2 run epc_ros loop``."""
    use_profile()  # before rclpy starts: DDS leaves the messages between the nodes to LocalDelivery
    raise SystemExit(run((ControllerNode, ReplayNode, PlantNode), args, compose=LocalDelivery))


if __name__ == "__main__":
    main()
