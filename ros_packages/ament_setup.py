"""``setup()`` of one ROS 2 ``ament_python`` package of this repository.

Each ``ros_packages/<pkg>/setup.py`` calls :func:`setup_package`. The Python package itself stays
at the repository root (``<repo>/<pkg>/``, where the pip project finds it);
``ros_packages/<pkg>/<pkg>`` is a relative symlink to it, so colcon's ``ament_python`` build, which
runs ``setup.py`` in ``ros_packages/<pkg>/`` (and, with ``--symlink-install``, in a build directory
holding symlinks to the same entries), sees the usual ament_python layout. No ``package_dir``
pointing outside the package folder: colcon's symlink install would link (and clean) paths outside
its build directory.

Nothing is written twice: name, version, description, maintainer and license come from
``package.xml``; package data and console scripts from the repository's ``pyproject.toml`` (the
scripts whose entry point lives in this package, installed into ``lib/<pkg>/`` by ``setup.cfg``,
where ``ros2 run`` looks). Package data is also installed into ``share/<pkg>/`` (e.g.
``share/auv_sim_node/params/sim.yaml``), the place ROS launch files and users look for it.
Dependencies are declared in ``package.xml`` only (rosdep installs them); ``install_requires``
names none, so a ROS install never pulls the ``ros-jazzy-*`` wheels from PyPI.
"""

from __future__ import annotations

import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

from setuptools import find_packages, setup

ROS_PACKAGES = Path(__file__).resolve().parent
REPO = ROS_PACKAGES.parent


def _text(root: ET.Element, tag: str) -> str:
    node = root.find(tag)
    if node is None or not (node.text or "").strip():
        raise ValueError(f"package.xml: missing <{tag}>")
    return " ".join(node.text.split())


def _pyproject() -> dict:
    return tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))


def console_scripts(name: str, project: dict) -> list[str]:
    """``[project.scripts]`` entries whose entry point is in package ``name``."""
    scripts = project["project"]["scripts"]
    return [
        f"{script} = {target}"
        for script, target in sorted(scripts.items())
        if target.split(":")[0].split(".")[0] == name
    ]


def share_files(name: str, patterns: list[str], base: Path) -> list[tuple[str, list[str]]]:
    """``data_files`` entries installing the package data under ``share/<name>/``."""
    by_dir: dict[str, list[str]] = {}
    for pattern in patterns:
        for path in sorted((base / name).glob(pattern)):
            rel = path.relative_to(base / name)
            by_dir.setdefault(f"share/{name}/{rel.parent.as_posix()}", []).append(
                f"{name}/{rel.as_posix()}"
            )
    return sorted(by_dir.items())


def setup_package(here: str | Path) -> None:
    """Call ``setuptools.setup`` for the ROS package whose folder is ``here``."""
    here = Path(here).resolve()
    manifest = ET.parse(here / "package.xml").getroot()
    name = _text(manifest, "name")
    maintainer = manifest.find("maintainer")
    if maintainer is None:
        raise ValueError(f"{here / 'package.xml'}: missing <maintainer>")
    project = _pyproject()
    patterns = project["tool"]["setuptools"].get("package-data", {}).get(name, [])
    setup(
        name=name,
        version=_text(manifest, "version"),
        description=_text(manifest, "description"),
        license=_text(manifest, "license"),
        maintainer=" ".join((maintainer.text or "").split()),
        maintainer_email=maintainer.get("email", ""),
        packages=find_packages(include=[name, f"{name}.*"]),
        package_data={name: patterns} if patterns else {},
        data_files=[
            ("share/ament_index/resource_index/packages", [f"resource/{name}"]),
            (f"share/{name}", ["package.xml"]),
            *share_files(name, patterns, here),
        ],
        install_requires=["setuptools"],
        zip_safe=False,
        entry_points={"console_scripts": console_scripts(name, project)},
    )
