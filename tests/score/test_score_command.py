"""``auv-score`` (``python -m auv_score``) on bags: its scoring options are the fields of
``ScoringOptions``, a metric file given on the command line changes the score, and
``auv-tuner score`` is the same command."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
from mission_bags import write_run
from test_metric_set import copied_set

from auv_contract.paramspec import fields_of
from auv_score import ScoringOptions, default_metric_set

ROOT = Path(__file__).resolve().parents[2]
TIMEOUT = 120.0


def _run(*args: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "COLUMNS": "200"}  # argparse wraps help at the terminal width
    return subprocess.run(
        [sys.executable, *args], capture_output=True, text=True, timeout=TIMEOUT, cwd=ROOT, env=env
    )


def _score_json(*args: str, module: tuple[str, ...] = ("auv_score",)) -> list[dict]:
    res = _run("-m", *module, *args, "--json")
    assert res.returncode == 0, res.stdout + res.stderr
    return json.loads(res.stdout)


def _entry(text: str, option: str) -> str:
    """The help entry of ``option``: its line and the wrapped lines under it, joined."""
    lines = text.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.lstrip().startswith(f"{option} "))
    end = next(
        (i for i in range(start + 1, len(lines)) if lines[i].lstrip().startswith("-")), len(lines)
    )
    return " ".join(" ".join(lines[start:end]).split())


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory, mission) -> Path:
    return write_run(tmp_path_factory.mktemp("score") / "run.mcap", mission)


def test_help_lists_every_scoring_option_with_its_metadata():
    res = _run("-m", "auv_score", "--help")
    assert res.returncode == 0 and res.stdout.startswith("usage: auv-score"), res.stderr
    infos = fields_of(ScoringOptions)
    assert len(infos) == 10 and infos[0].name == "metric_file"
    for info in infos:
        entry = _entry(res.stdout, "--" + info.name.replace("_", "-"))
        assert " ".join(info.description.split()) in entry, entry
        if info.unit:
            assert f"[{info.unit}]" in entry
        if info.choices:
            assert "{" + ",".join(info.choices) + "}" in entry and "one of: " in entry
        if info.lo is not None:
            assert f"range [{info.lo!r}, " in entry, entry
    assert _entry(res.stdout, "--band-fraction").endswith("range [0.0001, 0.5]; default 0.05")
    assert _entry(res.stdout, "--metric-file").startswith("--metric-file FILE Metric set file")


def test_a_metric_file_on_the_command_line_changes_the_score(bag: Path, tmp_path: Path):
    metric_file = copied_set(tmp_path)  # the packaged set plus z_ts (target 20 s)
    plain = _score_json(str(bag))[0]["summary"]
    extra = _score_json(str(bag), "--metric-file", str(metric_file))[0]["summary"]
    names = list(default_metric_set().names)
    assert list(plain["metrics"]) == names
    assert list(extra["metrics"]) == [*names, "z_ts"]
    assert {n: extra["metrics"][n] for n in names} == plain["metrics"]
    assert extra["metrics"]["z_ts"] > 0.0
    assert extra["fitness"] == pytest.approx(
        plain["fitness"] + math.log1p(extra["metrics"]["z_ts"] / 20.0), rel=1e-12
    )
    alias = _score_json(str(bag), "--metric-file", str(metric_file), module=("tuner", "score"))
    assert alias[0]["summary"] == extra


def test_a_bad_metric_file_is_one_error_line_before_any_bag_is_read(bag: Path, tmp_path: Path):
    res = _run("-m", "auv_score", str(bag), "--metric-file", str(tmp_path / "no_such_file.yaml"))
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr.strip().splitlines() == [
        f"error: {tmp_path / 'no_such_file.yaml'}: cannot read (No such file or directory)"
    ]


def test_auv_tuner_score_is_the_same_command(bag: Path):
    args = (str(bag), str(bag), "--no-reference-topic", "--t0", "2", "--band-basis", "steady")
    ours, alias = _run("-m", "auv_score", *args), _run("-m", "tuner", "score", *args)
    assert (ours.returncode, ours.stdout, ours.stderr) == (alias.returncode, alias.stdout, "")
    assert "fitness (Eq. 12)" in ours.stdout and "profile" in ours.stdout
    ours, alias = _run("-m", "auv_score", "--help"), _run("-m", "tuner", "score", "--help")
    assert alias.stdout.startswith("usage: auv-tuner score")
    body = "positional arguments:"
    assert ours.stdout.split(body)[1] == alias.stdout.split(body)[1]
