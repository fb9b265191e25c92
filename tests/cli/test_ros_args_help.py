"""``<node executable> --ros-args --help`` prints the help (rcl has no help flag of its own: the
arguments used to reach ``rclpy.init`` and end in ``UnknownROSArgsError``)."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from auv_contract.nodecli import command_line

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS: dict[str, str] = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
NODES = {
    "auv-sim": [],
    "auv-guidance": [],
    "auv-controller": ["depth"],
    "auv-recorder": [],
    "auv-view": [],
}
"""Every node executable (the ones that take ``--ros-args``) and its own arguments."""


def test_the_node_list_is_every_node_executable():
    nodes = {name for name, target in SCRIPTS.items() if target.split(":")[0].endswith(".ros.node")}
    assert nodes | {"auv-recorder"} == set(NODES)


@pytest.mark.parametrize("name", sorted(NODES))
@pytest.mark.parametrize("flag", ["--help", "-h"])
def test_ros_args_help_prints_the_help(name: str, flag: str):
    module, func = SCRIPTS[name].split(":")
    code = f"import sys; from {module} import {func} as f; sys.argv[0] = {name!r}; sys.exit(f())"
    args = [*NODES[name], "--ros-args", "-p", "x:=1", flag]
    res = subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=60, cwd=ROOT
    )
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.startswith(f"usage: {name}"), res.stdout[:200]
    assert "Traceback" not in res.stderr


def test_help_after_a_closed_ros_args_block_is_still_the_help():
    out: list[str] = []

    class Sink:
        write = out.append

    assert command_line(["auv-sim", "--ros-args", "-p", "a:=1", "--", "--help"],
                        lambda _: "usage", prog="auv-sim", out=Sink()) == 0  # fmt: skip
    assert out == ["usage"]
