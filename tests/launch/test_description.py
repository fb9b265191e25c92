"""The launcher's description files: loading, placeholders, overrides and their errors (pure)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from auv_launch import GraphError, launch, load_description
from auv_launch.params import format_param_value, parse_override

ROOT = Path(__file__).resolve().parents[2]


def test_ros_arguments_and_overrides(tmp_path):
    params = tmp_path / "p.yaml"
    params.write_text("/**:\n  ros__parameters:\n    end_time: 1.0\n")
    path = tmp_path / "d.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "nodes": {
                    "sim": {
                        "class": "auv_sim_node.ros.node:SimNode",
                        "param_files": ["p.yaml"],
                        "ends_graph": True,
                        "parameters": {"name": "1.0", "flag": True, "gains": [1, 2.5]},
                        "remap": {"odom": "/truth/odom"},
                    }
                }
            },
            sort_keys=False,
        )
    )
    desc = load_description(path).with_overrides(dict([parse_override("sim.end_time:=3")]))
    spec = desc.node("sim")
    assert spec.command("py") == [
        "py",
        "-m",
        "auv_sim_node.ros.node",
        "--ros-args",
        "-r",
        "__node:=sim",
        "--params-file",
        str(params),
        "-p",
        "name:='1.0'",
        "-p",
        "flag:=true",
        "-p",
        "gains:=[1.0, 2.5]",
        "-p",
        "end_time:=3",
        "-r",
        "odom:=/truth/odom",
    ]
    assert desc.name == "d" and desc.end_node is spec
    assert format_param_value("it's") == "'it''s'"


def test_default_graph_describes_the_spiral_dive():
    path = ROOT / "auv_launch" / "graphs" / "spiral_dive.yaml"
    desc = load_description(path, check_files=False)
    assert [n.name for n in desc.nodes] == [
        "auv_sim",
        "guidance",
        "heading_controller",
        "depth_controller",
        "recorder",
    ]
    assert desc.end_node.name == "auv_sim"
    heading = desc.node("heading_controller")
    assert heading.cls == "auv_control_node.ros.node:HeadingControllerNode"
    assert heading.command("py")[:7] == [
        "py",
        "-m",
        "auv_control_node",
        "heading",
        "--ros-args",
        "-r",
        "__node:=heading_controller",
    ]


def _write(tmp: Path, text: str) -> Path:
    path = tmp / "bad.yaml"
    path.write_text(text)
    return path


SIM = "  sim:\n    class: auv_sim_node.ros.node:SimNode\n    ends_graph: true\n"


def test_run_dir_placeholder(tmp_path):
    desc = load_description(
        _write(tmp_path, "nodes:\n" + SIM + "    parameters: {out: '${run_dir}/x.mcap'}\n")
    )
    assert desc.placeholders_in_use() == ["sim.out"]
    with pytest.raises(GraphError, match=r"sim\.out uses \$\{run_dir\}: pass run_dir="):
        launch(desc)
    assert desc.with_run_dir(tmp_path).node("sim").parameters["out"] == f"{tmp_path}/x.mcap"


@pytest.mark.parametrize(
    ("entry", "match"),
    [
        (
            "    parameters: {out: '${rundir}/x.mcap'}\n",
            r"bad\.yaml: 'nodes\.sim\.parameters\.out' = '\$\{rundir\}/x\.mcap': unknown "
            r"placeholder '\$\{rundir\}' \(known here: \$\{run_dir\}\)",
        ),
        (
            "    parameters: {outs: ['${run_dir}', '${RUN_DIR}']}\n",
            r"'nodes\.sim\.parameters\.outs'",
        ),
        ("    args: ['--out=${run_dir', x]\n", r"'nodes\.sim\.args\[0\]'.*'\$\{run_dir'"),
        ("    args: ['${python}']\n", r"'nodes\.sim\.args\[0\]'.*known here: \$\{run_dir\}\)"),
    ],
)
def test_unknown_placeholders_name_file_key_and_placeholder(tmp_path, entry, match):
    with pytest.raises(GraphError, match=match):
        load_description(_write(tmp_path, "nodes:\n" + SIM + entry))


def test_unknown_placeholders_in_cmd_and_overrides(tmp_path):
    foreign = "  other:\n    cmd: ['${python}', '${graph_dir}/x.py', '${graphdir}']\n"
    with pytest.raises(GraphError, match=r"'nodes\.other\.cmd\[2\]'.*'\$\{graphdir\}' \(known "
                       r"here: \$\{python\}, \$\{graph_dir\}\)"):  # fmt: skip
        load_description(_write(tmp_path, "nodes:\n" + SIM + foreign))
    desc = load_description(_write(tmp_path, "nodes:\n" + SIM))
    with pytest.raises(GraphError, match=r"override sim\.out = '\$\{rundir\}/x': unknown"):
        desc.with_overrides({"sim.out": "${rundir}/x"})
    assert desc.with_overrides({"sim.out": "${run_dir}/x"}).placeholders_in_use() == ["sim.out"]


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("nodes:\n" + SIM + "colour: red\n", r"bad\.yaml: unknown key\(s\) 'colour' at top level"),
        (
            "nodes:\n" + SIM + "    colour: red\n",
            r"bad\.yaml: unknown key\(s\) 'colour' at 'nodes\.sim'",
        ),
        ("nodes:\n  sim:\n    ends_graph: true\n", r"bad\.yaml: 'nodes\.sim' has no 'class'"),
        (
            "nodes:\n  sim:\n    class: SimNode\n    ends_graph: true\n",
            r"'nodes\.sim\.class'.*module:Class",
        ),
        (
            "nodes:\n" + SIM + "    param_files: [missing.yaml]\n",
            r"'nodes\.sim\.param_files\[0\]': cannot read parameter file .*missing\.yaml",
        ),
        (
            "nodes:\n" + SIM + "    param_files: [pkg://no_such_pkg_xyz/p.yaml]\n",
            r"'nodes\.sim\.param_files\[0\]'.*no package 'no_such_pkg_xyz'",
        ),
        ("nodes:\n  sim: [1, 2\n", r"bad\.yaml: malformed YAML"),
        ("nodes:\n" + SIM + SIM, r"bad\.yaml: duplicate key 'sim' \(line \d+\)"),
        (
            "nodes:\n  sim:\n    class: a.b:C\n",
            r"exactly one node must have 'ends_graph: true'.*none",
        ),
        (
            "nodes:\n" + SIM + "    parameters: {x: {y: 1}}\n",
            r"'nodes\.sim\.parameters\.x'.*not a ROS",
        ),
        ("nodes:\n" + SIM + "    required: maybe\n", r"'nodes\.sim\.required' = 'maybe'"),
        ("nodes: []\n", r"'nodes' is missing or not a mapping"),
    ],
)
def test_invalid_descriptions_name_file_and_key(tmp_path, text, match):
    with pytest.raises(GraphError, match=match):
        load_description(_write(tmp_path, text))


def test_malformed_parameter_file_is_named(tmp_path):
    (tmp_path / "p.yaml").write_text("/**:\n  ros__parameters:\n    a: [1, 2\n")
    with pytest.raises(GraphError, match=r"'nodes\.sim\.param_files\[0\]': malformed parameter"):
        load_description(_write(tmp_path, "nodes:\n" + SIM + "    param_files: p.yaml\n"))
    (tmp_path / "p.yaml").write_text("end_time: 3.0\n")
    with pytest.raises(GraphError, match=r"is not a ROS parameter file"):
        load_description(_write(tmp_path, "nodes:\n" + SIM + "    param_files: p.yaml\n"))


def test_bad_overrides(tmp_path):
    desc = load_description(_write(tmp_path, "nodes:\n" + SIM))
    with pytest.raises(GraphError, match=r"no node 'nope' \(nodes: sim\)"):
        desc.with_overrides({"nope.x": 1})
    with pytest.raises(GraphError, match=r"expected node\.param:=value"):
        parse_override("end_time=3")
    with pytest.raises(GraphError, match=r"cannot drop 'sim', it ends the graph"):
        desc.without(["sim"])
