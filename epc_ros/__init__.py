"""epc_ros: electro-pneumatic clutch actuator emulation for ROS 2."""

__version__ = "0.1.0"
