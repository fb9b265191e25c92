"""``python -m auv_view``: the live-view node (same as ``auv-view``; see ``auv_view.ros.node``)."""

import sys

from auv_view.ros.node import main

sys.exit(main())
