"""The controllers' ROS layer: the heading and depth controller nodes (rclpy)."""
