"""``python -m auv_control_node heading|depth [--ros-args ...]``: run one controller node."""

import sys

from auv_control_node.ros.node import main

sys.exit(main())
