"""ROS 2 ament_python package ``auv_score`` for colcon.

The pip project is the repository root; here the Python package is the symlink
``auv_score`` -> ``../../auv_score``. See ``ros_packages/ament_setup.py``.
"""

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

from ament_setup import setup_package  # noqa: E402

setup_package(HERE)
