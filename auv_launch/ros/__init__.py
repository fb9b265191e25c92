"""The launcher's ROS layer: composed mode (one rclpy Context) and the status monitor."""
