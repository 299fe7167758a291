"""ROS 2 nodes (rclpy): plant, controller, evaluator, replay; thin adapters over the library.

Only this package and :mod:`epc_ros.testing` import rclpy.
"""
