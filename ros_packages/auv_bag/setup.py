"""ROS 2 ament_python package ``auv_bag``: see setup.cfg (ros_packages/sync.py)."""

from setuptools import setup

setup()
