"""The shared ROS kit of every node (rclpy): QoS and message classes from the contract, declared
parameters from config dataclasses, and the spin/stop runner."""
