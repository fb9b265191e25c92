"""A ROS 2 workspace build of the repository with colcon, checked as ``ros2 run`` would use it.

colcon (``colcon-core`` + ``colcon-ros`` from PyPI, the test extra) builds every package under
``ros_packages/`` into a temporary isolated install space (colcon's default layout, one prefix per
package), exactly as ``colcon build --base-paths <repo>`` does on a ROS Jazzy machine, with the
test's Python playing ``/usr/bin/python3``. The install space is then checked the way ROS tools
read it: the ament resource index marker and ``share/<pkg>/package.xml`` of every package, the
package data under ``share/<pkg>/``, every console script of ``pyproject.toml`` as an executable in
``lib/<pkg>/`` (where ``ros2 run <pkg> <executable>`` looks it up through the ament index), and,
in the environment of the generated ``local_setup.sh``, the executables answering ``--help`` and a
short spiral dive run entirely from the install space.

Marked ``colcon`` (about 15-25 s on two cores): ``pytest -m "not colcon"`` skips it.
"""

from __future__ import annotations

import filecmp
import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

pytestmark = pytest.mark.colcon

ROOT = Path(__file__).resolve().parents[2]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
PIP_ONLY = {"auv_studies"}
"""Installed by pip only, not a ROS package: the studies beyond the paper (their optional extra
``studies``, python-control, has no rosdep key); a ROS install ships the product."""
PACKAGES = sorted(
    p.rstrip("*")
    for p in PYPROJECT["tool"]["setuptools"]["packages"]["find"]["include"]
    if p.rstrip("*") not in PIP_ONLY
)
SCRIPTS: dict[str, str] = PYPROJECT["project"]["scripts"]
PACKAGE_DATA: dict[str, list[str]] = PYPROJECT["tool"]["setuptools"]["package-data"]
BUILD_TIMEOUT = 300


def _owner(target: str) -> str:
    return target.split(":")[0].split(".")[0]


def _colcon(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    code = "import sys; from colcon_core.command import main; sys.exit(main())"
    env = {k: v for k, v in os.environ.items() if not k.startswith(("COLCON", "AMENT"))}
    return subprocess.run(
        [sys.executable, "-c", code, *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=BUILD_TIMEOUT,
    )


@pytest.fixture(scope="module")
def install(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The install space of ``colcon build --base-paths <repo>`` (isolated layout)."""
    ws = tmp_path_factory.mktemp("colcon_ws")
    res = _colcon(
        "--log-base",
        str(ws / "log"),
        "build",
        "--base-paths",
        str(ROOT),
        "--build-base",
        str(ws / "build"),
        "--install-base",
        str(ws / "install"),
        cwd=ws,
    )
    assert res.returncode == 0, res.stdout[-4000:] + res.stderr[-4000:]
    return ws / "install"


def _sourced_env(install: Path) -> dict[str, str]:
    """The environment after ``. install/local_setup.sh`` (from a clean PYTHONPATH)."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "AMENT_PREFIX_PATH")}
    script = f'. "{install}/local_setup.sh" && "{sys.executable}" -c ' + (
        '"import json, os; print(json.dumps(dict(os.environ)))"'
    )
    res = subprocess.run(["sh", "-c", script], env=env, capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1])


def test_colcon_finds_exactly_the_ros_packages(install: Path):
    built = sorted(p.name for p in install.iterdir() if p.is_dir())
    assert built == PACKAGES


@pytest.mark.parametrize("pkg", PACKAGES)
def test_install_space_has_index_marker_manifest_and_data(install: Path, pkg: str):
    prefix = install / pkg
    assert (prefix / "share" / "ament_index" / "resource_index" / "packages" / pkg).is_file()
    manifest = prefix / "share" / pkg / "package.xml"
    assert filecmp.cmp(manifest, ROOT / "ros_packages" / pkg / "package.xml", shallow=False)
    site = next((prefix / "lib").glob("python3*/site-packages"))
    assert (site / pkg / "__init__.py").is_file()
    for pattern in PACKAGE_DATA.get(pkg, []):
        files = sorted((ROOT / pkg).glob(pattern))
        assert files, pattern
        for src in files:
            rel = src.relative_to(ROOT / pkg)
            assert filecmp.cmp(prefix / "share" / pkg / rel, src, shallow=False), rel
            assert (site / pkg / rel).is_file(), rel  # importlib.resources finds it too


@pytest.mark.parametrize("pkg", PACKAGES)
def test_executables_are_where_ros2_run_looks(install: Path, pkg: str):
    expected = sorted(s for s, target in SCRIPTS.items() if _owner(target) == pkg)
    lib = install / pkg / "lib" / pkg
    found = sorted(p.name for p in lib.iterdir()) if lib.is_dir() else []
    assert found == expected
    assert all(os.access(lib / name, os.X_OK) for name in found)


def _ros2_run(env: dict[str, str], pkg: str, executable: str, *args: str):
    """What ``ros2 run pkg executable args`` does: ament index lookup, then exec."""
    lookup = (
        "import os, sys; from ament_index_python.packages import get_package_prefix; "
        "print(os.path.join(get_package_prefix(sys.argv[1]), 'lib', sys.argv[1], sys.argv[2]))"
    )
    res = subprocess.run(
        [sys.executable, "-c", lookup, pkg, executable],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 0, res.stderr
    path = res.stdout.strip()
    return subprocess.run(
        [path, *args], env=env, capture_output=True, text=True, timeout=120, cwd=env["HOME"]
    )


def test_every_installed_executable_answers_help_from_the_install(install: Path, tmp_path: Path):
    env = {**_sourced_env(install), "HOME": str(tmp_path)}
    assert env["AMENT_PREFIX_PATH"].split(os.pathsep)[0].startswith(str(install))
    where = subprocess.run(
        [sys.executable, "-c", "import auv_sim_node, tuner; print(auv_sim_node.__file__)"],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        cwd=tmp_path,  # not the repository: '' on sys.path would find the source tree
    )
    assert where.stdout.strip().startswith(str(install / "auv_sim_node")), where
    for script, target in sorted(SCRIPTS.items()):
        args = ["heading", "--help"] if script == "auv-controller" else ["--help"]
        res = _ros2_run(env, _owner(target), script, *args)
        assert res.returncode == 0, (script, res.stderr)
        assert res.stdout.startswith(f"usage: {script}"), (script, res.stdout[:200])


@pytest.mark.graph
def test_installed_tuner_runs_a_short_dive_from_the_install(install: Path, tmp_path: Path):
    env = {**_sourced_env(install), "HOME": str(tmp_path)}
    res = _ros2_run(
        env,
        "tuner",
        "auv-tuner",
        "run",
        "--end-time",
        "10",
        "--no-plots",
        "--no-progress",
        "--json",
        "--out",
        str(tmp_path),
        "--name",
        "dive",
    )
    assert res.returncode == 0, res.stderr[-3000:]
    record = json.loads(res.stdout)
    assert record["graph_status"] == "finished"
    assert record["param_file"].startswith(str(install / "auv_control_node"))
    log = (tmp_path / "dive" / "launcher.log").read_text()
    assert str(install / "auv_sim_node" / "lib") in log  # pkg:// parameter files from the install


def test_a_package_folder_copied_on_its_own_builds(tmp_path: Path):
    """The folder as a release carries it (the symlinked Python package as real files,
    ``ros_packages/sync.py --export``), alone in a workspace: colcon builds and installs it."""
    sys.path.insert(0, str(ROOT / "ros_packages"))
    try:
        import sync
    finally:
        sys.path.pop(0)
    (folder,) = sync.export(tmp_path / "src", ["guidance_node"])
    assert not [p for p in folder.rglob("*") if p.is_symlink()]
    res = _colcon(
        "--log-base", str(tmp_path / "log"), "build", "--base-paths", str(tmp_path / "src"),
        "--build-base", str(tmp_path / "build"), "--install-base", str(tmp_path / "install"),
        cwd=tmp_path,
    )  # fmt: skip
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    prefix = tmp_path / "install" / "guidance_node"
    assert (prefix / "lib" / "guidance_node" / "auv-guidance").is_file()
    assert (prefix / "share" / "guidance_node" / "params" / "guidance.yaml").is_file()
    site = next((prefix / "lib").glob("python3*/site-packages"))
    assert (site / "guidance_node" / "ros" / "node.py").is_file()
