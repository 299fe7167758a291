"""ROS 2 nodes: thin rclpy adapters over the pure-numpy layers."""
