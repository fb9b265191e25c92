"""``python -m auv_sim_node``: run the simulator node (same as ``auv-sim``)."""

import sys

from auv_sim_node.node import main

sys.exit(main())
