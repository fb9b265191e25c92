"""`auv-tuner reproduce --quick`: the whole results pipeline on a tiny budget."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from tuner.reproduce import STUDIES_LINK

pytestmark = pytest.mark.graph


def test_quick_reproduction_writes_the_page_and_every_figure(tmp_path: Path):
    out = tmp_path / "docs" / "results"
    res = subprocess.run(
        [sys.executable, "-m", "tuner", "reproduce", "--quick", "--out", str(out), "--work",
         str(tmp_path / "work")], capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr[-3000:]
    page = (tmp_path / "docs" / "results.md").read_text()
    for heading in (
        "## Table 3",
        "## Table 4",
        "## The paper's Sect. 5 claims",
        "## Figures",
        "## Where and why we differ",
        "## Robustness",
    ):
        assert heading in page
    assert page.endswith(STUDIES_LINK)  # the studies are on their own page (python -m auv_studies)
    assert not (tmp_path / "docs" / "studies.md").exists()  # reproduce does not write it
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", page)
    assert len(images) == 3 + 3 + 3 + 9
    assert all((tmp_path / "docs" / img).stat().st_size > 5_000 for img in images)
    assert "2 particles x 1\ngenerations" in page or "2 particles x 1 generations" in page
    # the paper's Table 4 fitness values appear beside ours
    assert "6.83" in page and "8.39" in page and "7.92" in page
