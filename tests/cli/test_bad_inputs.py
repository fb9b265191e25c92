"""Inputs a hostile user gives the command-line tools: each is one ``error:`` line (exit 2) before
anything runs, never a traceback and never a silent acceptance; paths stay where they are told.
"""

from __future__ import annotations

import importlib
from pathlib import Path

import pytest
import yaml

import auv_score.cli as score_cli
from auv_bag.recorder_config import RecorderConfig
from auv_contract.errors import ConfigError
from auv_contract.nodecli import check_param_files
from auv_sim_node.vehicle import load_vehicle, packaged_bounds
from tuner import cli as tuner_cli

launch_module = importlib.import_module("auv_launch.launch")  # the package exports launch()
ROOT = Path(__file__).resolve().parents[2]
GRAPH = ROOT / "auv_launch" / "graphs" / "spiral_dive.yaml"
DUPLICATED = (
    "/**:\n  ros__parameters:\n    controller_type: sifoflc\n    heading:\n      sifoflc:\n"
    "        alpha: 0.8\n        alpha: 0.9\n        r: 8.0\n"
)


@pytest.fixture
def binary(tmp_path: Path) -> Path:
    path = tmp_path / "garbage.yaml"
    path.write_bytes(bytes(range(256)) * 8)  # not UTF-8 from byte 128 on
    return path


@pytest.fixture
def a_file(tmp_path: Path) -> Path:
    path = tmp_path / "a_file"
    path.write_text("not a folder\n")
    return path


def _one_error_line(capsys: pytest.CaptureFixture[str], *words: str) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    assert all(w in lines[0] for w in words), (words, lines[0])
    return lines[0]


def _exits_2(main, argv: list[str]) -> None:
    try:
        code = main(argv)
    except SystemExit as stop:  # argparse's own error path
        code = stop.code
    assert code == 2


def test_score_profile_that_is_a_binary_file(capsys, binary):
    _exits_2(score_cli.main, ["run.mcap", "--profile", str(binary)])
    _one_error_line(capsys, str(binary), "not a text profile file")


def test_score_plot_folder_that_is_an_existing_file(capsys, a_file):
    _exits_2(score_cli.main, ["run.mcap", "--plot", str(a_file)])
    _one_error_line(capsys, f"--plot {a_file}", "not a folder")


def test_tune_out_folder_that_is_an_existing_file(capsys, a_file):
    _exits_2(tuner_cli.main, ["tune", "--out", str(a_file), "--generations", "0"])
    _one_error_line(capsys, f"--out {a_file}", "not a folder")


def test_run_out_folder_that_is_an_existing_file(capsys, a_file):
    _exits_2(tuner_cli.main, ["run", "--out", str(a_file), "--end-time", "10"])
    _one_error_line(capsys, f"--out {a_file}", "not a folder")


def test_launch_a_binary_description(capsys, binary):
    _exits_2(launch_module.main, [str(binary)])
    _one_error_line(capsys, str(binary), "not a text graph description")


@pytest.mark.parametrize("command", ["run", "tune"])
@pytest.mark.parametrize("name", ["../../../x", "a/b", "..", "/abs/x"])
def test_a_name_is_a_name_not_a_path(capsys, tmp_path, command, name):
    _exits_2(tuner_cli.main, [command, "--out", str(tmp_path), "--name", name])
    _one_error_line(capsys, "--name", "not a name")
    assert not any(tmp_path.parent.parent.glob("x*.jsonl"))


@pytest.mark.parametrize("value", ["-1", "0", "inf", "nan"])
def test_launch_timeout_must_be_positive_and_finite(capsys, value):
    _exits_2(launch_module.main, [str(GRAPH), "--timeout", value])
    _one_error_line(capsys, "--timeout", "finite number > 0")


def test_the_launch_library_refuses_a_negative_timeout():
    from auv_launch.errors import GraphError

    with pytest.raises(GraphError, match=r"timeout = -1\.0 s"):
        launch_module.launch(GRAPH, timeout=-1.0)


@pytest.mark.parametrize("value", ["inf", "nan", "1e7"])
@pytest.mark.parametrize("command", ["run", "tune"])
def test_end_time_must_be_finite_and_in_the_simulators_range(capsys, command, value):
    _exits_2(tuner_cli.main, [command, "--end-time", value])
    _one_error_line(capsys, "--end-time")


def test_run_params_with_a_duplicated_key_is_refused_before_any_node(capsys, tmp_path):
    params = tmp_path / "dup.yaml"
    params.write_text(DUPLICATED)
    _exits_2(tuner_cli.main, ["run", "--params", str(params), "--out", str(tmp_path / "o")])
    _one_error_line(capsys, str(params), "duplicate key 'alpha' (line 7)")
    assert not (tmp_path / "o").exists()  # nothing started, nothing written


def test_run_params_that_is_a_binary_file(capsys, binary, tmp_path):
    _exits_2(tuner_cli.main, ["run", "--params", str(binary), "--out", str(tmp_path)])
    _one_error_line(capsys, str(binary), "not a text parameter file")


def test_run_params_without_the_chosen_type_names_the_missing_gains(capsys, tmp_path):
    paper = ROOT / "auv_control_node" / "params" / "sifoflc.yaml"
    argv = ["run", "--params", str(paper), "--controller", "fopid", "--out", str(tmp_path)]
    _exits_2(tuner_cli.main, argv)
    _one_error_line(capsys, "heading.fopid.{kp, ki, kd, lam, mu}", "params/fopid.yaml")


def test_a_node_params_file_goes_through_the_strict_reader(tmp_path, binary):
    good = ROOT / "auv_control_node" / "params" / "sifoflc_cascade.yaml"
    dup = tmp_path / "dup.yaml"
    dup.write_text(DUPLICATED)
    argv = ["auv-controller", "heading", "--ros-args", "--params-file", str(good)]
    assert check_param_files(argv) == [str(good)]
    with pytest.raises(ConfigError, match=r"dup\.yaml: duplicate key 'alpha'"):
        check_param_files([*argv, "--params-file", str(dup)])
    with pytest.raises(ConfigError, match="not a text file"):
        check_param_files(["x", "--ros-args", "--params-file", str(binary), "--"])


def test_recorder_topic_of_a_type_that_is_not_installed():
    with pytest.raises(ConfigError, match="no message type 'foo_msgs/msg/Nope' is installed"):
        RecorderConfig(output="a.mcap", topics=("odom", "/x:foo_msgs/msg/Nope"))
    ok = RecorderConfig(output="a.mcap", topics=("odom", "/sonar:sensor_msgs/msg/Range"))
    assert ok.topics[-1] == "/sonar:sensor_msgs/msg/Range"


def test_a_vehicle_file_without_bounds_is_checked_against_the_packaged_bounds(tmp_path):
    raw = yaml.safe_load((ROOT / "auv_sim_node" / "data" / "remus100_prestero.yaml").read_text())
    bare = {name: {k: v for k, v in entry.items() if k != "bounds"} for name, entry in raw.items()}
    path = tmp_path / "vehicle.yaml"
    path.write_text(yaml.safe_dump(bare))
    assert load_vehicle(path).Mqq == raw["Mqq"]["value"]  # the values themselves are fine
    bare["Mqq"]["value"] = -1e308
    path.write_text(yaml.safe_dump(bare))
    lo, hi = packaged_bounds()["Mqq"]
    with pytest.raises(ConfigError, match=rf"'Mqq' value -1e\+308 is outside the packaged .*{hi}"):
        load_vehicle(path)
    assert lo < 0.0
