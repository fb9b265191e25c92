"""The simulator's ROS layer: :class:`~auv_sim_node.ros.node.SimNode` (rclpy)."""
