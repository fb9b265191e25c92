"""The README states the facts the code holds: quick start and topic table."""

from __future__ import annotations

import re
from pathlib import Path

from auv_contract.interface import topic_table_markdown

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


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
    ci = (Path(__file__).resolve().parents[1] / ".ci" / "run").read_text()
    assert "scripts/run-tests.sh" in ci
