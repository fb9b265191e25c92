"""The simulator package's modules import one way: up :data:`ORDER`, never down, never in a circle.

Every import counts, ``TYPE_CHECKING`` ones included: an annotation-only import back up the order
is a circle a reader has to walk all the same. :data:`MAY_IMPORT` says which modules each module
may import; every name in it stands earlier in :data:`ORDER`, so the graph has no cycle, and the
walk from the mission runner through the simulator only ever goes down.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = "auv_sim_node"

ORDER = (
    "errors",
    "vehicle",
    "dynamics",
    "integrate",
    "sensors",
    "plant",
    "trim",
    "simulator",
    "run_config",
    "lockstep",
    "__init__",
    "ros",
    "ros.tf_node",
    "ros.node",
    "__main__",
)
"""The package's modules, bottom up (dotted below the package; ``__init__`` is the package)."""

_CORE = frozenset(ORDER[: ORDER.index("__init__")])

MAY_IMPORT: dict[str, frozenset[str]] = {
    "errors": frozenset(),
    "vehicle": frozenset({"errors"}),
    "dynamics": frozenset({"vehicle"}),
    "integrate": frozenset(),
    "sensors": frozenset({"dynamics"}),
    "plant": frozenset({"dynamics", "vehicle"}),
    "trim": frozenset({"dynamics", "errors", "plant"}),
    "simulator": frozenset({"dynamics", "integrate", "plant", "trim", "vehicle"}),
    "run_config": frozenset(),
    "lockstep": frozenset({"run_config"}),
    "__init__": _CORE,
    "ros": frozenset(),
    "ros.tf_node": frozenset(),
    "ros.node": frozenset(
        {"lockstep", "plant", "run_config", "sensors", "simulator", "vehicle", "ros.tf_node"}
    ),
    "__main__": frozenset({"ros.node"}),
}
"""Each module and the modules of the package it may import."""


def _name(path: Path) -> str:
    rel = path.relative_to(ROOT / PACKAGE).with_suffix("").parts
    return ".".join(rel).removesuffix(".__init__") if rel != ("__init__",) else "__init__"


def _modules() -> dict[str, Path]:
    return {_name(p): p for p in sorted((ROOT / PACKAGE).rglob("*.py"))}


def _own_imports(path: Path, known: set[str]) -> set[str]:
    """The modules of the package that ``path`` imports (``__init__`` for the package itself)."""
    found: set[str] = set()

    def add(dotted: str) -> None:
        if dotted == PACKAGE:
            found.add("__init__")
        elif dotted.startswith(PACKAGE + "."):
            found.add(dotted.removeprefix(PACKAGE + "."))

    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name)
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{path.name}: relative import (the package imports absolutely)"
            module = node.module or ""
            for alias in node.names:
                sub = f"{module}.{alias.name}"
                add(sub if sub.removeprefix(PACKAGE + ".") in known else module)
    return found


MODULES = _modules()


def test_every_module_has_its_place():
    assert sorted(MODULES) == sorted(ORDER) == sorted(MAY_IMPORT)


def test_each_module_may_import_only_modules_below_it():
    # ORDER is then a topological order of MAY_IMPORT: the allowed graph has no cycle.
    for name, allowed in MAY_IMPORT.items():
        above = set(allowed) - set(ORDER[: ORDER.index(name)])
        assert not above, f"{name} may import {sorted(above)}, which stand above it in ORDER"


@pytest.mark.parametrize("name", ORDER)
def test_imports_follow_the_module_order(name: str):
    found = _own_imports(MODULES[name], set(MODULES))
    assert found <= MAY_IMPORT[name], f"{name} imports {sorted(found - MAY_IMPORT[name])}"


def test_the_mission_runner_walks_down_through_the_simulator():
    # Every step of the walk from tuner/mission.py's imports goes to a module lower in ORDER.
    known = set(MODULES)
    todo = sorted(_own_imports(ROOT / "tuner" / "mission.py", known))
    assert "simulator" in todo
    seen: set[str] = set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        for below in _own_imports(MODULES[name], known):
            assert ORDER.index(below) < ORDER.index(name), f"{name} -> {below} goes up"
            todo.append(below)
    assert {"simulator", "trim", "plant", "dynamics", "vehicle", "errors"} <= seen
