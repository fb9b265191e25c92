"""The command-line tools: a project error is one ``error:`` line (exit 2), a bug keeps its
traceback (it propagates), so a bug never looks like a user's mistake."""

from __future__ import annotations

import importlib

import pytest

import auv_score.cli as score_cli
import tuner.commands as tuner_commands
from auv_bag import BagError
from auv_contract.nodecli import run_command
from tuner import cli as tuner_cli

launch_module = importlib.import_module("auv_launch.launch")  # the package exports launch()


def _raise(err: Exception):
    def fail(*_args, **_kwargs):
        raise err

    return fail


def test_run_command_turns_a_project_error_into_one_line(capsys):
    assert run_command(_raise(BagError("x.mcap: not an MCAP file"))) == 2
    assert capsys.readouterr().err == "error: x.mcap: not an MCAP file\n"


def test_run_command_lets_a_bug_through():
    with pytest.raises(ZeroDivisionError):
        run_command(lambda: 1 // 0)


def test_a_bug_in_a_tuner_command_shows_its_traceback(monkeypatch, tmp_path):
    monkeypatch.setattr(tuner_commands, "bag_repair", _raise(ValueError("a bug")))
    with pytest.raises(ValueError, match="a bug"):
        tuner_cli.main(["bag", "repair", str(tmp_path / "a.mcap"), str(tmp_path / "b.mcap")])


def test_a_missing_bag_to_repair_is_one_error_line(capsys, tmp_path):
    assert (
        tuner_cli.main(["bag", "repair", str(tmp_path / "a.mcap"), str(tmp_path / "b.mcap")]) == 2
    )
    err = capsys.readouterr().err
    assert err.startswith("error:") and "a.mcap" in err and len(err.splitlines()) == 1


def test_a_bug_in_the_scorer_shows_its_traceback(monkeypatch, tmp_path):
    monkeypatch.setattr(score_cli, "score", _raise(KeyError("a bug")))
    with pytest.raises(KeyError, match="a bug"):
        score_cli.main([str(tmp_path / "a.mcap")])


def test_a_bug_in_the_launcher_shows_its_traceback(monkeypatch, tmp_path):
    monkeypatch.setattr(launch_module, "launch", _raise(TypeError("a bug")))
    with pytest.raises(TypeError, match="a bug"):
        launch_module.main([str(tmp_path / "graph.yaml")])
