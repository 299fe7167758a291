"""Storage formats: trace CSV files and rosbag2 MCAP bags. Nothing else touches them."""
