"""The results page of ``auv-tuner reproduce`` ends with a link to the studies page, and the
command no longer runs the studies (``python -m auv_studies`` does)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tuner.cli import main
from tuner.reproduce import STUDIES_LINK

ROOT = Path(__file__).resolve().parents[2]


def test_the_committed_results_page_links_the_studies_page_and_holds_no_study():
    page = (ROOT / "docs" / "results.md").read_text(encoding="utf-8")
    assert page.endswith(STUDIES_LINK)
    assert "[studies.md](studies.md)" in STUDIES_LINK and "`python -m auv_studies`" in STUDIES_LINK
    assert "### " not in page and "docs/stability_output/" not in page
    assert (ROOT / "docs" / "studies.md").is_file()


def test_reproduce_has_no_studies_option_and_names_the_command_that_has(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--studies"])
    assert exc.value.code == 2 and "unrecognized arguments: --studies" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--help"])
    assert exc.value.code == 0 and "python -m auv_studies" in capsys.readouterr().out
