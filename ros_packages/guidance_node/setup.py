"""ROS 2 ament_python package ``guidance_node``: see setup.cfg (ros_packages/sync.py)."""

from setuptools import setup

setup()
