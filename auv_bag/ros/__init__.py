"""The bag package's ROS layer: the recorder node (rclpy)."""
