"""Write each ROS package folder's ``setup.cfg`` from its ``package.xml`` and the repository's
``pyproject.toml``, or export the folders as stand-alone copies.

Every ``ros_packages/<pkg>/`` is an ``ament_python`` package that reads nothing outside its
folder: ``setup.py`` is ``setup()``, and ``setup.cfg`` (written here) holds the metadata (from
``package.xml``), the package data and the console scripts (from ``pyproject.toml``: those
whose entry point lives in the package, installed into ``lib/<pkg>/`` where ``ros2 run``
looks), the ament index marker, ``package.xml`` and the package data under ``share/<pkg>/``.
The Python package itself is ``<pkg> -> ../../<pkg>``, a relative symlink to the code the pip
project installs from the repository root; a copy that dereferences it (``cp -rL``, or
``--export``) is a complete package that builds on its own.

Usage (from anywhere)::

    python ros_packages/sync.py              # rewrite every setup.cfg (after editing
                                             # package.xml or pyproject.toml)
    python ros_packages/sync.py --check      # exit 1 if a setup.cfg is out of date
    python ros_packages/sync.py --export DIR # DIR/<pkg>/: real files, no symlink (a release)

``tests/ros_install/test_ros_manifests.py`` checks the files are in sync and builds an exported
package on its own with colcon.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

ROS_PACKAGES = Path(__file__).resolve().parent
REPO = ROS_PACKAGES.parent
HEADER = (
    "# Written by ros_packages/sync.py from package.xml and the repository's pyproject.toml: run\n"
    "# 'python ros_packages/sync.py' after changing either (a test checks this file is in sync).\n"
)


def packages() -> list[str]:
    """The ROS packages: the folders of ``ros_packages/`` that hold a ``package.xml``."""
    return sorted(p.name for p in ROS_PACKAGES.iterdir() if (p / "package.xml").is_file())


def _text(root: ET.Element, tag: str, where: Path) -> str:
    node = root.find(tag)
    if node is None or not (node.text or "").strip():
        raise ValueError(f"{where}: missing <{tag}>")
    return " ".join(node.text.split())


def _lines(key: str, values: list[str]) -> list[str]:
    return [f"{key} =", *(f"    {v}" for v in values)] if values else []


def setup_cfg(name: str, project: dict | None = None) -> str:
    """The ``setup.cfg`` of ROS package ``name`` (text)."""
    project = project or tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))
    where = ROS_PACKAGES / name / "package.xml"
    manifest = ET.parse(where).getroot()
    maintainer = manifest.find("maintainer")
    if maintainer is None or not maintainer.get("email"):
        raise ValueError(f"{where}: missing <maintainer email=...>")
    patterns = project["tool"]["setuptools"].get("package-data", {}).get(name, [])
    share: dict[str, list[str]] = {f"share/{name}": ["package.xml"]}
    for pattern in patterns:
        folder = Path(pattern).parent.as_posix()
        key = f"share/{name}" if folder == "." else f"share/{name}/{folder}"
        share.setdefault(key, []).append(f"{name}/{pattern}")
    scripts = [
        f"{script} = {target}"
        for script, target in sorted(project["project"]["scripts"].items())
        if target.split(":")[0].split(".")[0] == name
    ]
    out = [
        "[metadata]",
        f"name = {name}",
        f"version = {_text(manifest, 'version', where)}",
        f"description = {_text(manifest, 'description', where)}",
        f"license = {_text(manifest, 'license', where)}",
        f"maintainer = {' '.join((maintainer.text or '').split())}",
        f"maintainer_email = {maintainer.get('email')}",
        "",
        "[options]",
        "packages = find:",
        "install_requires = setuptools",
        "zip_safe = false",
        "",
        "[options.packages.find]",
        *_lines("include", [name, f"{name}.*"]),
    ]
    if patterns:
        out += ["", "[options.package_data]", *_lines(name, patterns)]
    out += ["", "[options.data_files]"]
    out += _lines("share/ament_index/resource_index/packages", [f"resource/{name}"])
    for key, files in sorted(share.items()):
        out += _lines(key, files)
    if scripts:
        out += ["", "[options.entry_points]", *_lines("console_scripts", scripts)]
    out += [
        "",
        "[develop]",
        f"script_dir=$base/lib/{name}",
        "[install]",
        f"install_scripts=$base/lib/{name}",
    ]
    return HEADER + "\n".join(out) + "\n"


def stale() -> list[str]:
    """Packages whose ``setup.cfg`` differs from :func:`setup_cfg`."""
    return [n for n in packages() if _read(ROS_PACKAGES / n / "setup.cfg") != setup_cfg(n)]


def _read(path: Path) -> str:
    return path.read_text(encoding="utf-8") if path.is_file() else ""


def export(dest: Path, names: list[str] | None = None) -> list[Path]:
    """Copy the package folders to ``dest/<pkg>/`` with the symlinked Python package as real
    files (no caches): each copy builds on its own."""
    out = []
    for name in names or packages():
        target = dest / name
        if target.exists():
            raise FileExistsError(f"{target} exists")
        shutil.copytree(
            ROS_PACKAGES / name,
            target,
            symlinks=False,
            ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info"),
        )
        out.append(target)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="sync.py", description=__doc__.split("\n\n")[0])
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--check", action="store_true", help="exit 1 if a setup.cfg is stale")
    group.add_argument("--export", metavar="DIR", type=Path, help="stand-alone copies into DIR")
    args = parser.parse_args(argv)
    if args.export is not None:
        for path in export(args.export):
            print(f"exported {path}")
        return 0
    if args.check:
        old = stale()
        for name in old:
            print(f"{name}/setup.cfg is out of date: run python ros_packages/sync.py")
        return 1 if old else 0
    for name in packages():
        (ROS_PACKAGES / name / "setup.cfg").write_text(setup_cfg(name), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
