"""The step protocol in one ROS-free place: real-time deadlines and catch-up, lockstep
pairing, step stamping (see docs/realtime.md). Nodes call these; tests script them."""
