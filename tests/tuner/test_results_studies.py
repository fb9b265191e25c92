"""The studies section of the results page (tuner.report.studies)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tuner.report.studies import STUDIES, Study, run_studies, studies_markdown, studies_minutes


def _study(tmp: Path, body: str, **kw) -> Study:
    script = tmp / "bench" / "study_x.py"
    script.parent.mkdir(parents=True, exist_ok=True)
    script.write_text(body)
    return Study("A study", "bench/study_x.py", ("--flag",), "out/x.txt", 2.0, **kw)


def test_every_study_names_a_script_of_the_project():
    root = Path(__file__).resolve().parents[2]
    for study in STUDIES:
        assert (root / study.script).is_file(), study.script
        assert study.command.startswith(f"python {study.script}")
    assert studies_minutes() == sum(s.minutes for s in STUDIES) > 60


def test_a_rerun_saves_the_output_and_the_page_shows_it(tmp_path: Path):
    study = _study(tmp_path, "import sys\nprint('| a | b |', sys.argv[1:])\n", fenced=True,
                   writes_output=False)  # fmt: skip
    assert "not run yet: `out/x.txt` is missing" in studies_markdown((study,), root=tmp_path)
    (tmp_path / "out").mkdir()
    run_studies((study,), root=tmp_path, log=lambda _: None)
    text = (tmp_path / "out" / "x.txt").read_text()
    assert text.startswith("command: python bench/study_x.py --flag\n") and "['--flag']" in text
    page = studies_markdown((study,), root=tmp_path)
    assert page.startswith("### A study\n\n`python bench/study_x.py --flag` (about 2 min)")
    assert "```text\ncommand: python bench/study_x.py --flag" in page


def test_a_failing_study_stops_the_rerun_with_its_command(tmp_path: Path):
    study = _study(tmp_path, "raise SystemExit('broken')\n")
    with pytest.raises(RuntimeError, match=r"python bench/study_x.py --flag failed \(exit 1\)"):
        run_studies((study,), root=tmp_path, log=lambda _: None)


def test_a_table_after_prose_gets_its_blank_line(tmp_path: Path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "x.txt").write_text("gain 0.5\n| a |\n|---|\n| 1 |\n")
    study = Study("A study", "bench/study_x.py", (), "out/x.txt", 1.0)
    assert "gain 0.5\n\n| a |\n|---|\n| 1 |" in studies_markdown((study,), root=tmp_path)
