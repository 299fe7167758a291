"""The step protocol in one ROS-free place: real-time deadlines and catch-up, lockstep
pairing, step stamping (see docs/nodes.md, "Timing"). Nodes call these; tests script them."""
