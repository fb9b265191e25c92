"""One error root: every exception class the project defines derives from ``AuvError``."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

from auv_contract.errors import AuvError, ConfigError

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = sorted(
    p.parent.name for p in ROOT.glob("*/__init__.py") if p.parent.name not in ("tests", "bench")
)


def _exception_classes() -> list[tuple[str, str]]:
    """``(module, class)`` of every class whose name ends in Error, Exception or Interrupted."""
    found = []
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            module = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(
                ".__init__"
            )
            for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
                if isinstance(node, ast.ClassDef) and node.name.endswith(
                    ("Error", "Exception", "Interrupted")
                ):
                    found.append((module, node.name))
    return found


CLASSES = _exception_classes()


def test_the_scan_finds_the_package_roots():
    names = {name for _, name in CLASSES}
    assert {"ConfigError", "BagError", "LaunchError", "SimError", "TunerError"} <= names


@pytest.mark.parametrize(("module", "name"), CLASSES, ids=[f"{m}.{n}" for m, n in CLASSES])
def test_every_project_error_derives_from_the_root(module: str, name: str):
    cls = getattr(importlib.import_module(module), name)
    assert issubclass(cls, AuvError), f"{module}.{name} does not derive from AuvError"


def test_configuration_errors_are_a_branch_of_the_root():
    assert issubclass(ConfigError, AuvError) and issubclass(ConfigError, ValueError)
