"""Every executable answers ``--help`` without starting a node, and a wrong argument is one
``error:`` line with exit code 2 (never a traceback, never a running node)."""

from __future__ import annotations

import importlib
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from auv_bag.recorder_config import RecorderConfig
from auv_bag.replay import ReplayConfig
from auv_contract.nodecli import NodeCommand, command_line, split_ros_args
from auv_contract.paramspec import fields_of
from auv_control_node.axis import AxisConfig
from auv_control_node.registry import CONTROLLER_TYPES, config_class
from auv_score.fitness import ScoringOptions
from auv_sim_node.plant import PhysicsConfig
from auv_sim_node.run_config import SimRunConfig
from guidance_node.profiles import GuidanceConfig

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS: dict[str, str] = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
TIMEOUT = 30.0  # a node that started would spin until killed: the timeout catches it


def _run(args: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, *args], capture_output=True, text=True, timeout=TIMEOUT, cwd=ROOT
    )


def _script(name: str, *args: str) -> list[str]:
    """Call a console script's entry point exactly as the installed wrapper does."""
    module, func = SCRIPTS[name].split(":")
    code = f"import sys; from {module} import {func} as f; sys.argv[0] = {name!r}; sys.exit(f())"
    return ["-c", code, *args]


def _names(*classes: type, prefix: str = "") -> list[str]:
    return [prefix + info.name for cls in classes for info in fields_of(cls)]


SCORING_OPTIONS = ["--" + name.replace("_", "-") for name in _names(ScoringOptions)]
"""Every field of ScoringOptions is an option of the score command (and of any later field)."""


HELP_CASES = {
    "auv_sim_node": (["-m", "auv_sim_node"], "auv-sim", _names(SimRunConfig, PhysicsConfig)),
    "guidance_node": (["-m", "guidance_node"], "auv-guidance", _names(GuidanceConfig)),
    "auv_control_node heading": (
        ["-m", "auv_control_node", "heading"],
        "auv-controller heading",
        _names(AxisConfig)
        + [n for t in CONTROLLER_TYPES for n in _names(config_class(t), prefix=f"heading.{t}.")],
    ),
    "auv_control_node depth": (
        ["-m", "auv_control_node", "depth"],
        "auv-controller depth",
        [n for t in CONTROLLER_TYPES for n in _names(config_class(t), prefix=f"<stage>.{t}.")]
        + ["cascade_depth, cascade_pitch"],
    ),
    "auv_control_node": (["-m", "auv_control_node"], "auv-controller heading|depth", []),
    "auv_bag": (["-m", "auv_bag"], "auv-recorder", [*_names(RecorderConfig), "topics"]),
    "auv_bag.ros.recorder_node": (["-m", "auv_bag.ros.recorder_node"], "auv-recorder", []),
    "auv_bag.ros.player_node": (
        ["-m", "auv_bag.ros.player_node"],
        "auv-play",
        ["--rate", "--start-offset", "--topics", "--remap", "--loop", "--read-ahead", "--clock"],
    ),
    "auv_bag.ros.replay_node": (
        ["-m", "auv_bag.ros.replay_node"],
        "auv-replay",
        _names(ReplayConfig),
    ),
    "tuner replay": (["-m", "tuner", "replay"], "auv-tuner replay", ["--controller", "--graph"]),
    "auv_launch": (["-m", "auv_launch"], "auv-launch", ["--mode", "--run-dir"]),
    "tuner": (["-m", "tuner"], "auv-tuner", ["run", "score", "tune"]),
    "tuner run": (["-m", "tuner", "run"], "auv-tuner run", ["--end-time", "--controller"]),
    "auv_score": (["-m", "auv_score"], "auv-score", ["--profile", "--plot", *SCORING_OPTIONS]),
    "tuner score": (["-m", "tuner", "score"], "auv-tuner score", SCORING_OPTIONS),
}


def _assert_help(res: subprocess.CompletedProcess, prog: str, expected: list[str]) -> None:
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith(f"usage: {prog}"), res.stdout[:200]
    for name in expected:
        assert f"  {name}" in res.stdout or f"{name} " in res.stdout, name
    # no node was made: rclpy logs a line when a node starts and logs, and nothing is on stderr
    assert "[INFO]" not in res.stdout + res.stderr
    assert "Traceback" not in res.stderr


@pytest.mark.parametrize("flag", ["--help", "-h"])
@pytest.mark.parametrize("case", HELP_CASES, ids=str)
def test_help_prints_usage_and_starts_nothing(case: str, flag: str):
    argv, prog, expected = HELP_CASES[case]
    _assert_help(_run([*argv, flag]), prog, expected)


@pytest.mark.parametrize("script", sorted(SCRIPTS))
def test_every_console_script_answers_help(script: str):
    args = ["heading", "--help"] if script == "auv-controller" else ["--help"]
    res = _run(_script(script, *args))
    prog = f"{script} heading" if script == "auv-controller" else script
    _assert_help(res, prog, [])


def test_node_help_shows_ranges_units_and_topics():
    res = _run(["-m", "auv_sim_node", "--help"])
    assert "tick_period (double, default 0.05, read-only)" in res.stdout
    assert "[s]; range [0.001, 1.0]" in res.stdout
    assert "odom_ned [nav_msgs/msg/Odometry]" in res.stdout
    assert "fins/rudder_cmd [sensor_msgs/msg/JointState]" in res.stdout


BAD_ARGS = [
    (["-m", "auv_control_node"], "missing axis: one of heading, depth"),
    (["-m", "auv_control_node", "bogus"], "unknown axis 'bogus'"),
    (["-m", "auv_control_node", "heading", "--bogus"], "unknown option '--bogus'"),
    (["-m", "auv_control_node", "heading", "depth"], "unexpected argument 'depth'"),
    (["-m", "auv_sim_node", "--bogus"], "unknown option '--bogus'"),
    (["-m", "auv_sim_node", "end_time:=5"], "unexpected argument 'end_time:=5'"),
    (["-m", "guidance_node", "-v"], "unknown option '-v'"),
    (["-m", "auv_bag", "--output", "x.mcap"], "unknown option '--output'"),
    (["-m", "tuner", "run", "--end-time", "5"], "shorter than the 10 s steady window"),
    (["-m", "tuner", "tune", "--workers", "0"], "'0' must be >= 1"),
    (["-m", "tuner", "bogus"], "invalid choice: 'bogus'"),
    (["-m", "auv_score"], "the following arguments are required: BAG"),
    (["-m", "auv_score", "x.mcap", "--band-basis", "no_such_basis"], "invalid choice"),
    (["-m", "auv_score", "x.mcap", "--steady-window", "0"], "steady_window = 0.0 s is outside"),
    (["-m", "tuner", "score", "x.mcap", "--t0", "no_such_time"], "invalid float value"),
    (["-m", "auv_bag.ros.player_node", "x.mcap", "--rate", "0"], "'0' must be > 0"),
    (["-m", "auv_bag.ros.player_node"], "the following arguments are required: BAG"),
    (["-m", "auv_bag.ros.replay_node", "--bag", "x"], "unknown option '--bag'"),
    (["-m", "tuner", "replay"], "the following arguments are required: BAG"),
    (["-m", "auv_launch"], "required: description"),
    (["-m", "auv_launch", "--bogus", "x.yaml"], "unrecognized arguments: --bogus"),
]


@pytest.mark.parametrize(("argv", "match"), BAD_ARGS, ids=lambda v: " ".join(v[1:]))
def test_bad_arguments_are_one_error_line(argv: list[str], match: str):
    res = _run(argv)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith("error: ") and match in lines[0], lines[0]
    assert res.stdout == ""


# -- the splitting rules, without processes ------------------------------------------------------


@pytest.mark.parametrize(
    ("argv", "own", "ros"),
    [
        ([], [], []),
        (["heading"], ["heading"], []),
        (["heading", "--ros-args", "-p", "a:=1"], ["heading"], ["--ros-args", "-p", "a:=1"]),
        (
            ["--ros-args", "-p", "a:=1", "--", "heading"],
            ["heading"],
            ["--ros-args", "-p", "a:=1", "--"],
        ),
        (
            ["--ros-args", "-r", "__ns:=/x", "--", "depth", "--ros-args", "-p", "b:=2"],
            ["depth"],
            ["--ros-args", "-r", "__ns:=/x", "--", "--ros-args", "-p", "b:=2"],
        ),
        (["--ros-args", "--help"], [], ["--ros-args", "--help"]),
    ],
)
def test_split_follows_rcl_blocks(argv, own, ros):
    assert split_ros_args(argv) == (own, ros)


def _usage(choice: str | None) -> str:
    return f"usage for {choice}\n"


def test_command_line_passes_ros_arguments_through(capsys):
    argv = ["/x/auv-controller", "--ros-args", "-p", "a:=1", "--", "heading"]
    cmd = command_line(argv, _usage, prog="auv-controller", choices=("heading", "depth"))
    assert cmd == NodeCommand(["/x/auv-controller", "--ros-args", "-p", "a:=1", "--"], "heading")
    assert command_line(["auv-sim"], _usage, prog="auv-sim") == NodeCommand(["auv-sim"])
    assert capsys.readouterr() == ("", "")


def test_help_after_ros_args_is_the_help_too(capsys):
    # rcl has no --help: handing it on ended in UnknownROSArgsError (tests/cli/test_ros_args_help)
    assert command_line(["auv-sim", "--ros-args", "--help"], _usage, prog="auv-sim") == 0
    assert capsys.readouterr().out == "usage for None\n"


def test_help_names_the_choice_when_given(capsys):
    code = command_line(
        ["c", "depth", "-h"], _usage, prog="auv-controller", choices=("heading", "depth")
    )
    assert code == 0
    assert capsys.readouterr().out == "usage for depth\n"


NODE_MAINS = {
    "auv-sim": ("auv_sim_node.ros.node", ["auv-sim", "--help"]),
    "auv-guidance": ("guidance_node.ros.node", ["auv-guidance", "-h"]),
    "auv-controller": ("auv_control_node.ros.node", ["auv-controller", "depth", "--help"]),
    "auv-recorder": ("auv_bag.ros.recorder_node", ["auv-recorder", "--help"]),
    "auv-replay": ("auv_bag.ros.replay_node", ["auv-replay", "--help"]),
}


@pytest.mark.parametrize("script", NODE_MAINS)
def test_help_and_errors_never_initialise_rclpy(script: str, monkeypatch, capsys):
    import rclpy

    def refuse(*args, **kwargs):
        raise AssertionError("rclpy.init called")

    monkeypatch.setattr(rclpy, "init", refuse)
    module, argv = NODE_MAINS[script]
    main = importlib.import_module(module).main
    assert main(argv) == 0
    assert capsys.readouterr().out.startswith(f"usage: {' '.join(argv[:-1])}")
    assert main([argv[0], "--no-such-option"]) == 2
    assert capsys.readouterr().err.startswith("error: unknown option '--no-such-option'")
