"""Imports go one way: interface <- pure cores (never rclpy) <- nodes <- tuner (see STYLE.md)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("auv_sim_node", "auv_control_node", "guidance_node", "tuner")
SHARED = ("auv_sim_node.interface", "auv_sim_node.paramspec", "auv_sim_node.errors")


def _is_node_module(path: Path) -> bool:
    rel = path.relative_to(ROOT).as_posix()
    return (
        path.name in ("node.py", "__main__.py")
        or path.name.endswith("_node.py")
        or rel.startswith("auv_sim_node/ros/")
        or "/graph/" in rel
        or rel.startswith("tuner/cli")
        or rel.startswith("tuner/commands")
    )


def _modules() -> list[Path]:
    return sorted(p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py"))


def _imports(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    names = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names += [f"{node.module}.{a.name}" for a in node.names]
    return names


def _dotted(path: Path) -> str:
    return ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")


CORES = [p for p in _modules() if not _is_node_module(p)]


@pytest.mark.parametrize("path", CORES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_core_module_never_imports_rclpy(path: Path):
    assert not any(n == "rclpy" or n.startswith("rclpy.") for n in _imports(path))
    code = f"import sys, {_dotted(path)}; sys.exit(1 if 'rclpy' in sys.modules else 0)"
    res = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert res.returncode == 0, f"importing {_dotted(path)} pulls in rclpy\n{res.stderr}"


@pytest.mark.parametrize("path", _modules(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_packages_meet_only_at_the_contract(path: Path):
    own = path.relative_to(ROOT).parts[0]
    for name in _imports(path):
        top = name.split(".")[0]
        if top not in PACKAGES or top == own:
            continue
        assert top != "tuner", f"{path}: nothing imports tuner"
        if own == "tuner":
            continue  # the top layer drives every core and node
        allowed = SHARED + (
            ("auv_sim_node.ros", "auv_sim_node.convert") if _is_node_module(path) else ()
        )
        assert name.startswith(allowed), f"{path}: imports {name} across packages"
