"""``python -m guidance_node``: run the guidance node (same as ``auv-guidance``)."""

import sys

from guidance_node.ros.node import main

sys.exit(main())
