"""The ROS package manifests (``ros_packages/<pkg>/``) say what the code really needs.

Each Python package of the repository is one ROS 2 ``ament_python`` package. Its ``package.xml``
is valid format 3 (parsed by catkin_pkg, as colcon and rosdep do), carries the pip project's
version, and its ``exec_depend`` list is exactly what the package imports (an AST scan of its
modules, mapped to rosdep keys), so a ROS install resolves every import with ``rosdep install``.
"""

from __future__ import annotations

import ast
import sys
import tomllib
from pathlib import Path

import pytest
import yaml
from catkin_pkg.package import parse_package

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "ros_packages"))
from sync import setup_cfg

ROOT = Path(__file__).resolve().parents[2]
ROS = ROOT / "ros_packages"
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
PIP_ONLY = {"auv_studies"}
"""Installed by pip only, not a ROS package: the studies beyond the paper (their optional extra
``studies``, python-control, has no rosdep key); a ROS install ships the product."""
PACKAGES = sorted(
    p.rstrip("*")
    for p in PYPROJECT["tool"]["setuptools"]["packages"]["find"]["include"]
    if p.rstrip("*") not in PIP_ONLY
)

ROSDEP_KEYS = {
    # ROS packages (rosdistro jazzy)
    **{
        m: m
        for m in (
            "rclpy",
            "rcl_interfaces",
            "builtin_interfaces",
            "diagnostic_msgs",
            "nav_msgs",
            "rosgraph_msgs",
            "sensor_msgs",
            "std_msgs",
            "std_srvs",
            "tf2_msgs",
        )
    },
    # rosdistro rosdep/python.yaml keys
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    # defined by ros_packages/rosdep.yaml (not in rosdistro)
    "mcap": "python3-mcap-pip",
    "mcap_ros2": "python3-mcap-ros2-support-pip",
    "zstandard": "python3-zstandard",
    "lz4": "python3-lz4",
    "foxglove": "python3-foxglove-sdk-pip",
}
"""Imported top-level module -> rosdep key."""

OPTIONAL = {"dask", "distributed"}
"""Imported lazily for an optional feature (``--backend dask``); documented, not a dependency."""


def _imports(pkg: str) -> set[str]:
    names: set[str] = set()
    for path in (ROOT / pkg).rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.Import):
                names |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names.add(node.module.split(".")[0])
    return names - set(sys.stdlib_module_names) - {pkg, "__future__"}


def _manifest(pkg: str):
    return parse_package(str(ROS / pkg / "package.xml"))  # validates; raises on a bad manifest


def test_every_python_package_is_a_ros_package():
    found = sorted(p.name for p in ROS.iterdir() if (p / "package.xml").is_file())
    assert found == PACKAGES


@pytest.mark.parametrize("pkg", PACKAGES)
def test_manifest_is_format_3_ament_python_with_the_project_version(pkg: str):
    manifest = _manifest(pkg)
    assert manifest.package_format == 3
    assert manifest.name == pkg
    assert manifest.get_build_type() == "ament_python"
    assert manifest.version == PYPROJECT["project"]["version"]
    project = PYPROJECT["project"]["maintainers"]
    assert [(m.name, m.email) for m in manifest.maintainers] == [
        (m["name"], m["email"]) for m in project
    ]  # the project's one maintainer entry, in pyproject.toml
    assert [str(lic) for lic in manifest.licenses] == [PYPROJECT["project"]["license"]["text"]]


@pytest.mark.parametrize("pkg", PACKAGES)
def test_exec_depends_are_what_the_package_imports(pkg: str):
    imported = _imports(pkg) - OPTIONAL
    unknown = sorted(m for m in imported if m not in ROSDEP_KEYS and m not in PACKAGES)
    assert not unknown, f"{pkg} imports {unknown}: map them to rosdep keys (see rosdep.yaml)"
    expected = {ROSDEP_KEYS.get(m, m) for m in imported}
    declared = [d.name for d in _manifest(pkg).exec_depends]
    assert len(declared) == len(set(declared)), declared
    assert set(declared) == expected


def test_keys_missing_from_rosdistro_are_defined_here():
    defined = yaml.safe_load((ROS / "rosdep.yaml").read_text())
    used = {d.name for pkg in PACKAGES for d in _manifest(pkg).exec_depends}
    local = {
        "python3-mcap-pip",
        "python3-mcap-ros2-support-pip",
        "python3-zstandard",
        "python3-lz4",
        "python3-foxglove-sdk-pip",
    }
    assert local <= used
    assert set(defined) == local
    for key, rules in defined.items():
        assert set(rules) == {"debian", "ubuntu"}, key


@pytest.mark.parametrize("pkg", PACKAGES)
def test_package_folder_holds_what_colcon_needs(pkg: str):
    folder = ROS / pkg
    link = folder / pkg
    assert link.is_symlink() and link.resolve() == (ROOT / pkg).resolve()
    assert not Path(str(link.readlink())).is_absolute()  # the clone can live anywhere
    assert (folder / "resource" / pkg).is_file()
    cfg = (folder / "setup.cfg").read_text()
    assert f"script_dir=$base/lib/{pkg}" in cfg and f"install_scripts=$base/lib/{pkg}" in cfg


@pytest.mark.parametrize("pkg", PACKAGES)
def test_package_folder_reads_nothing_outside_itself(pkg: str):
    """setup.py is setup(); setup.cfg (in sync with package.xml and pyproject.toml) names only
    paths inside the folder, so a dereferencing copy of the folder is the whole package."""
    folder = ROS / pkg
    code = (folder / "setup.py").read_text()
    tree = ast.parse(code)
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call)]
    assert [ast.unparse(c) for c in calls] == ["setup()"]
    assert not [n for n in ast.walk(tree) if isinstance(n, ast.Import | ast.ImportFrom)
                and (getattr(n, "module", None) or "") != "setuptools"]  # fmt: skip
    assert (folder / "setup.cfg").read_text() == setup_cfg(pkg)
    assert ".." not in (folder / "setup.cfg").read_text()
    assert [p.name for p in folder.iterdir() if p.is_symlink()] == [pkg]


def test_sync_check_sees_a_stale_setup_cfg(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    import sync

    monkeypatch.setattr(sync, "ROS_PACKAGES", tmp_path)
    (tmp_path / "guidance_node").mkdir()
    (tmp_path / "guidance_node" / "package.xml").write_bytes(
        (ROS / "guidance_node" / "package.xml").read_bytes()
    )
    assert sync.stale() == ["guidance_node"]
    assert sync.main([]) == 0 and sync.stale() == []
    assert sync.main(["--check"]) == 0
