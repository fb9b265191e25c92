"""``python -m auv_score BAG...``: the ``auv-score`` command line."""

import sys

from auv_score.cli import main

sys.exit(main())
