"""The guidance's ROS layer: :class:`~guidance_node.ros.node.GuidanceNode` (rclpy)."""
