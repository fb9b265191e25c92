"""``python -m auv_sim_node``: run the simulator node (same as ``auv-sim``)."""

import sys

from auv_sim_node.ros.node import main

sys.exit(main())
