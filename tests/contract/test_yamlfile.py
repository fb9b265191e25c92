"""The one YAML reader: duplicate keys are errors in every file the project reads."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from auv_contract.errors import ConfigError
from auv_contract.yamlfile import YamlFileError, parse_yaml, read_yaml
from auv_control_node.paramfile import load_param_file, packaged_param_file
from auv_launch import GraphError, load_description
from auv_score.command import load_profile
from auv_score.fitness import load_targets
from auv_sim_node.vehicle import PACKAGED_FILE, load_vehicle

ROOT = Path(__file__).resolve().parents[2]


def test_duplicate_key_names_key_and_line():
    with pytest.raises(YamlFileError, match=r"f\.yaml: duplicate key 'kp' \(line 3\)"):
        parse_yaml("a: 1\nkp: 2\nkp: 3\n", where="f.yaml")


def test_duplicate_key_in_a_nested_mapping():
    with pytest.raises(YamlFileError, match="duplicate key 'r'"):
        parse_yaml("/**:\n  heading:\n    r: 1\n    r: 2\n")


def test_equal_keys_in_different_mappings_are_fine():
    assert parse_yaml("a: {r: 1}\nb: {r: 2}\n") == {"a": {"r": 1}, "b": {"r": 2}}


def test_malformed_and_unreadable(tmp_path: Path):
    with pytest.raises(YamlFileError, match=r"x: malformed YAML"):
        parse_yaml("a: [1, 2\n", where="x")
    with pytest.raises(YamlFileError, match=r"nope\.yaml: cannot read"):
        read_yaml(tmp_path / "nope.yaml")
    assert issubclass(YamlFileError, ConfigError)


def _with_first_leaf_repeated(text: str) -> tuple[str, str]:
    """The text with its first ``key: scalar`` line written twice, and that key."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        m = re.match(r"\s*([A-Za-z_]\w*):\s+[^\s{\[#]", line)
        if m:
            return "\n".join([*lines[: i + 1], line, *lines[i + 1 :]]) + "\n", m.group(1)
    raise AssertionError("no leaf line")


def _packaged_vehicle() -> str:
    return (ROOT / "auv_sim_node" / "data" / PACKAGED_FILE).read_text()


CASES = [
    ("vehicle", _packaged_vehicle, load_vehicle),
    ("controller", lambda: Path(str(packaged_param_file("sifoflc"))).read_text(), load_param_file),
    ("profile", lambda: (ROOT / "guidance_node/params/guidance.yaml").read_text(), load_profile),
    ("targets", lambda: (ROOT / "auv_score/data/table_a2_targets.yaml").read_text(), load_targets),
    (
        "graph",
        lambda: (ROOT / "auv_launch/graphs/spiral_dive.yaml").read_text(),
        lambda p: load_description(p, check_files=False),
    ),
]


@pytest.mark.parametrize(("kind", "text", "load"), CASES, ids=[c[0] for c in CASES])
def test_every_reader_refuses_a_duplicate_key(tmp_path: Path, kind, text, load):
    doubled, key = _with_first_leaf_repeated(text())
    path = tmp_path / f"{kind}.yaml"
    path.write_text(doubled)
    with pytest.raises((ConfigError, GraphError), match=rf"{kind}\.yaml: duplicate key '{key}'"):
        load(path)
