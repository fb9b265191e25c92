"""ROS 2 ament_python package ``tuner``: see setup.cfg (ros_packages/sync.py)."""

from setuptools import setup

setup()
