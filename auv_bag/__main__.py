"""``python -m auv_bag --ros-args -p output:=run.mcap``: the recorder node (see ``auv_bag.ros``)."""

import sys

from auv_bag.ros.recorder_node import main

sys.exit(main())
