"""The studies page (auv_studies.report, ``python -m auv_studies``) and the studies' modules."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

from auv_studies.report import (
    STUDIES,
    Study,
    choose,
    main,
    run_studies,
    studies_markdown,
    studies_minutes,
)

ROOT = Path(__file__).resolve().parents[2]
MODULES = ("stability", "control_rate", "aids", "tuning", "sensors", "realtime", "robustness",
           "swaps", "verdict", "quiet_starts")  # fmt: skip
"""The studies run as ``python -m auv_studies.<name>``."""


def _study(tmp: Path, body: str, **kw) -> Study:
    (tmp / "study_x.py").write_text(body)
    return Study("x", "A study", "study_x", ("--flag",), "out/x.txt", 2.0, **kw)


def _env() -> dict[str, str]:
    path = os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH", "")) if p)
    return {**os.environ, "PYTHONPATH": path}


def test_every_study_names_a_module_of_the_package():
    for study in STUDIES:
        assert study.module.startswith("auv_studies."), study.module
        assert importlib.util.find_spec(study.module) is not None, study.module
        assert study.command.startswith(f"python -m {study.module}")
        assert not Path(study.output).is_absolute() and study.output.startswith("docs/")
    assert studies_minutes() == sum(s.minutes for s in STUDIES) > 60
    assert len({s.name for s in STUDIES}) == len(STUDIES)


def test_a_rerun_saves_the_output_and_the_page_shows_it(tmp_path: Path):
    study = _study(tmp_path, "import sys\nprint('| a | b |', sys.argv[1:])\n", fenced=True,
                   writes_output=False)  # fmt: skip
    assert "not run yet: `out/x.txt` is missing" in studies_markdown((study,), root=tmp_path)
    (tmp_path / "out").mkdir()
    run_studies((study,), root=tmp_path, log=lambda _: None)
    text = (tmp_path / "out" / "x.txt").read_text()
    assert text.startswith("command: python -m study_x --flag\n") and "['--flag']" in text
    page = studies_markdown((study,), root=tmp_path)
    assert page.startswith("## A study\n\n`python -m study_x --flag` (about 2 min)")
    assert "```text\ncommand: python -m study_x --flag" in page


def test_a_failing_study_stops_the_rerun_with_its_command(tmp_path: Path):
    study = _study(tmp_path, "raise SystemExit('broken')\n")
    with pytest.raises(RuntimeError, match=r"python -m study_x --flag failed \(exit 1\)"):
        run_studies((study,), root=tmp_path, log=lambda _: None)


def test_a_table_after_prose_gets_its_blank_line(tmp_path: Path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "x.txt").write_text("gain 0.5\n| a |\n|---|\n| 1 |\n")
    study = Study("x", "A study", "study_x", (), "out/x.txt", 1.0)
    assert "gain 0.5\n\n| a |\n|---|\n| 1 |" in studies_markdown((study,), root=tmp_path)


def test_studies_are_chosen_by_name_in_the_pages_order():
    assert [s.name for s in choose(["sensors", "aids"])] == ["aids", "sensors"]
    with pytest.raises(ValueError, match="unknown studies \\['nope'\\]; known: aids, tuning"):
        choose(["nope"])


def test_the_committed_page_is_the_committed_outputs(tmp_path: Path, capsys):
    """``python -m auv_studies`` rewrites docs/studies.md from the outputs, rerunning nothing."""
    out = tmp_path / "studies.md"
    assert main(["--root", str(ROOT), "--page", str(out)]) == 0
    assert out.read_text(encoding="utf-8") == (ROOT / "docs" / "studies.md").read_text("utf-8")
    text = out.read_text(encoding="utf-8")
    for study in STUDIES:
        assert f"`{study.command}`" in text
        body = (ROOT / study.output).read_text(encoding="utf-8").rstrip()
        assert (body if study.fenced else body.splitlines()[-1]) in text
    assert main(["--list"]) == 0 and "control_rate_tuned" in capsys.readouterr().out


def test_the_page_needs_the_outputs_and_says_where_to_run(tmp_path: Path, capsys):
    assert main(["--root", str(tmp_path)]) == 2
    assert "run it from the repository root or give --root" in capsys.readouterr().err
    assert not (tmp_path / "docs" / "studies.md").exists()


@pytest.mark.parametrize("name", ["", *MODULES])
def test_every_study_module_has_help_from_any_directory(name: str, tmp_path: Path):
    module = f"auv_studies.{name}" if name else "auv_studies"
    res = subprocess.run([sys.executable, "-m", module, "--help"], cwd=tmp_path, env=_env(),
                         capture_output=True, text=True, timeout=120)  # fmt: skip
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.startswith(f"usage: python -m {module}")
    assert not list(tmp_path.iterdir())  # --help writes nothing
