"""The layering rule (STYLE.md): packages import one way, and rclpy lives only in ROS layers.

* A package's ROS layer is its ``ros/`` subpackage plus its ``__main__`` entry point; every other
  module is pure: it never names rclpy, and importing it never loads rclpy (a pure module may
  start its own ROS layer lazily, inside the function that needs it).
* Packages import only the packages below them in :data:`DEPENDS`.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CONTRACT = frozenset({"auv_contract"})
DEPENDS: dict[str, frozenset[str]] = {
    "auv_contract": frozenset(),
    "auv_sim_node": CONTRACT,
    "auv_control_node": CONTRACT,
    "guidance_node": CONTRACT,
    "auv_bag": CONTRACT,
    "auv_launch": CONTRACT,
    "auv_view": CONTRACT,
    "auv_score": frozenset({"auv_contract", "auv_bag", "guidance_node"}),
    "tuner": frozenset(
        {
            "auv_contract",
            "auv_sim_node",
            "auv_control_node",
            "guidance_node",
            "auv_bag",
            "auv_launch",
            "auv_view",
            "auv_score",
        }
    ),
}
"""Each package and the packages it may import."""


def _modules() -> list[Path]:
    return sorted(p for pkg in DEPENDS for p in (ROOT / pkg).rglob("*.py"))


def _is_ros_layer(path: Path) -> bool:
    return "ros" in path.relative_to(ROOT).parts[1:-1] or path.name == "__main__.py"


def _imports(path: Path) -> list[str]:
    names = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.append(node.module)
    return names


def _dotted(path: Path) -> str:
    return ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")


def _id(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


@pytest.mark.parametrize("path", [p for p in _modules() if not _is_ros_layer(p)], ids=_id)
def test_pure_module_never_loads_rclpy(path: Path):
    assert not [n for n in _imports(path) if n.split(".")[0] == "rclpy"]
    code = f"import sys, {_dotted(path)}; sys.exit(1 if 'rclpy' in sys.modules else 0)"
    res = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, f"importing {_dotted(path)} loads rclpy\n{res.stderr}"


@pytest.mark.parametrize("path", _modules(), ids=_id)
def test_imports_follow_the_package_order(path: Path):
    own = path.relative_to(ROOT).parts[0]
    foreign = {n.split(".")[0] for n in _imports(path)} & DEPENDS.keys() - {own}
    assert foreign <= DEPENDS[own], f"{_id(path)} imports {sorted(foreign - DEPENDS[own])}"
