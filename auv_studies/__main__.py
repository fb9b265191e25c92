"""``python -m auv_studies``: write the studies page, rerunning chosen studies first."""

from __future__ import annotations

import sys

from auv_studies.report import main

if __name__ == "__main__":
    sys.exit(main())
