"""``python -m auv_launch <description.yaml> [--mode composed] [-p node.param:=value ...]``."""

import sys

from auv_launch.launch import main

sys.exit(main())
