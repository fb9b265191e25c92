"""``python -m tuner``: the ``auv-tuner`` command line."""

import sys

from tuner.cli import main

sys.exit(main())
