"""``python -m tuner.graph <description.yaml> [--mode composed] [-p node.param:=value ...]``."""

import sys

from tuner.graph.launch import main

sys.exit(main())
