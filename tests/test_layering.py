"""The layering rule (STYLE.md): packages import one way, and rclpy lives only in ROS layers.

* A package's ROS layer is its ``ros/`` subpackage plus its ``__main__`` entry point; every other
  module is pure: it never names rclpy, and importing it never loads rclpy (a pure module may
  start its own ROS layer lazily, inside the function that needs it).
* Packages import only the packages below them in :data:`DEPENDS`.
* The studies (``auv_studies``) may import every package; no product package imports them or
  python-control (their optional extra), and no module finds the checkout from where it lies
  (``Path(__file__).parents[...]``): an installed package must not depend on a clone.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from itertools import pairwise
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
DEPENDS["auv_studies"] = frozenset(DEPENDS) | {"tuner"}
"""Each package and the packages it may import."""
STUDIES = "auv_studies"
PRODUCT = frozenset(DEPENDS) - {STUDIES}
"""The packages a user installs the project for; the studies are beyond them."""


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


def _imported_anywhere(path: Path) -> set[str]:
    """Top-level packages named by any import in ``path`` (module level or in a function), by
    ``importlib.import_module`` / ``__import__`` of a literal, or as ``-m <package>``."""
    names = {n.split(".")[0] for n in _imports(path)}
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Call):
            func = node.func
            called = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            args = [a.value for a in node.args if isinstance(a, ast.Constant)]
            if called in ("import_module", "__import__") and args and isinstance(args[0], str):
                names.add(args[0].split(".")[0])
        if isinstance(node, ast.List | ast.Tuple):
            items = [e.value for e in node.elts if isinstance(e, ast.Constant)]
            names |= {b.split(".")[0] for a, b in pairwise(items) if a == "-m" and str(b) == b}
    return names


STUDIES_ONLY = frozenset({STUDIES, "control"})
"""The studies package and python-control, its optional extra ``studies``."""


@pytest.mark.parametrize(
    "path", [p for p in _modules() if p.relative_to(ROOT).parts[0] in PRODUCT], ids=_id
)
def test_no_product_module_imports_the_studies(path: Path):
    used = _imported_anywhere(path) & STUDIES_ONLY
    assert not used, f"{_id(path)} uses {sorted(used)}"


def _names_file(node: ast.AST) -> bool:
    return any(isinstance(n, ast.Name) and n.id == "__file__" for n in ast.walk(node))


def _reaches_above_its_folder(node: ast.AST) -> bool:
    """``<...__file__...>.parents`` or ``<...__file__...>.parent.parent``."""
    if not isinstance(node, ast.Attribute) or not _names_file(node.value):
        return False
    inner = node.value
    return node.attr == "parents" or (
        node.attr == "parent" and isinstance(inner, ast.Attribute) and inner.attr == "parent"
    )


@pytest.mark.parametrize("path", _modules(), ids=_id)
def test_no_module_finds_the_checkout_from_its_own_path(path: Path):
    tree = ast.parse(path.read_text(), filename=str(path))
    found = [n.lineno for n in ast.walk(tree) if _reaches_above_its_folder(n)]
    assert not found, f"{_id(path)}:{found} climbs out of its package from __file__"


@pytest.mark.parametrize(
    "code",
    [
        "def f():\n    from auv_studies.report import page\n",
        "import importlib\nimportlib.import_module('auv_studies.linear')\n",
        "import subprocess, sys\nsubprocess.run([sys.executable, '-m', 'auv_studies.aids'])\n",
    ],
)
def test_the_studies_scan_sees_every_way_in(code: str, tmp_path: Path):
    """The scan catches each form it forbids (else the test above could not fail)."""
    (tmp_path / "m.py").write_text(code)
    assert STUDIES in _imported_anywhere(tmp_path / "m.py")
    (tmp_path / "m.py").write_text("HELP = 'rerun them with python -m auv_studies'\n")
    assert STUDIES not in _imported_anywhere(tmp_path / "m.py")


def test_the_checkout_scan_sees_parents_and_parent_parent():
    code = (
        "from pathlib import Path\nROOT = Path(__file__).resolve().parents[2]\n"
        "UP = Path(__file__).parent.parent\nDATA = Path(__file__).with_name('x.yaml')\n"
        "HERE = Path(__file__).parent / 'data'\n"
    )
    found = [n.lineno for n in ast.walk(ast.parse(code)) if _reaches_above_its_folder(n)]
    assert sorted(found) == [2, 3]
