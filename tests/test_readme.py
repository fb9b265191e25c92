"""The README states the facts the code holds: quick start, topic table, links and commands."""

from __future__ import annotations

import importlib.util
import re
import tomllib
from pathlib import Path

import pytest

from auv_contract.interface import topic_table_markdown

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), ROOT / "bench" / "README.md"]
SCRIPTS = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]


def test_topic_table_matches_the_interface():
    block = re.search(r"<!-- topic-table:start -->\n(.*?)\n<!-- topic-table:end -->", README, re.S)
    assert block is not None
    assert block.group(1) == topic_table_markdown()


def test_quick_start_is_two_commands_main_then_tests():
    section = README.split("## Quick start", 1)[1]
    block = re.search(r"```bash\n(.*?)```", section, re.S)
    assert block is not None
    lines = [ln for ln in block.group(1).splitlines() if ln.strip()]
    assert lines == ["bash scripts/run-main.sh", "bash scripts/run-tests.sh"]
    ci = (ROOT / ".ci" / "run").read_text()
    assert "scripts/run-tests.sh" in ci


def test_the_readme_is_a_front_door():
    assert len(README.splitlines()) <= 250


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_resolves(page: Path):
    text = page.read_text()
    for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
        if "://" in target:
            continue
        assert (page.parent / target).exists(), f"{page.name}: link to missing {target}"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_named_module_and_script_exists(page: Path):
    text = page.read_text()
    for module in set(re.findall(r"python -m ([a-z_]\w*(?:\.\w+)*)", text)):
        assert importlib.util.find_spec(module) is not None, f"{page.name}: no module {module}"
    for script in set(re.findall(r"`(auv-[a-z]+)", text)):
        assert script in SCRIPTS, f"{page.name}: {script} is not a console script"
    for path in set(re.findall(r"`((?:bench|examples|scripts)/[\w./-]+\.(?:py|sh|yaml))", text)):
        assert (ROOT / path).is_file(), f"{page.name}: {path} does not exist"


def test_the_speed_page_holds_the_table_its_bench_writes():
    page = (ROOT / "docs" / "speed.md").read_text()
    block = re.search(r"<!-- bench-graph:start -->\n(.*?)\n<!-- bench-graph:end -->", page, re.S)
    assert block is not None
    lines = block.group(1).splitlines()
    assert lines[0].startswith("`python bench/bench_graph.py")
    assert sum(ln.startswith("| 20 Hz |") for ln in lines) == 6
