"""Schema text and type hashes: rosbag2's LocalMessageDefinitionSource construction, RIHS01."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import pytest
from rosbags.typesys import Stores, get_typestore

from auv_bag import BagError, message_definition, type_hash
from auv_bag.schema import clear_cache, find_interface_file

if TYPE_CHECKING:
    from collections.abc import Iterator

DELIM = "\n" + "=" * 80 + "\n"
TYPES = [
    "nav_msgs/msg/Odometry",
    "sensor_msgs/msg/JointState",
    "rosgraph_msgs/msg/Clock",
    "diagnostic_msgs/msg/DiagnosticStatus",
]


def msg_text(name: str) -> str:
    """Verbatim .msg file of ``pkg/Type`` (the oracle reads the files independently)."""
    package, type_name = name.split("/")
    return (Path(sys.prefix) / "share" / package / "msg" / f"{type_name}.msg").read_text()


def rosbag2_text(root: str, deps: list[str]) -> str:
    """The concatenation rosbag2 writes: root verbatim, then delimiter + MSG line + text each."""
    package, _, type_name = root.split("/")
    return msg_text(f"{package}/{type_name}") + "".join(
        f"{DELIM}MSG: {dep}\n{msg_text(dep)}" for dep in deps
    )


@pytest.mark.parametrize(
    ("root", "deps"),
    [
        # per file: dependencies in lexicographic order, each expanded depth-first before the next
        (
            "nav_msgs/msg/Odometry",
            [
                "geometry_msgs/PoseWithCovariance",
                "geometry_msgs/Pose",  # "Pose pose" inside geometry_msgs
                "geometry_msgs/Point",
                "geometry_msgs/Quaternion",
                "geometry_msgs/TwistWithCovariance",
                "geometry_msgs/Twist",
                "geometry_msgs/Vector3",
                "std_msgs/Header",
                "builtin_interfaces/Time",
            ],
        ),
        ("sensor_msgs/msg/JointState", ["std_msgs/Header", "builtin_interfaces/Time"]),
        ("rosgraph_msgs/msg/Clock", ["builtin_interfaces/Time"]),
        ("diagnostic_msgs/msg/DiagnosticStatus", ["diagnostic_msgs/KeyValue"]),
        # Header is reached first through PoseStamped and is not repeated at the root level
        (
            "nav_msgs/msg/Path",
            [
                "geometry_msgs/PoseStamped",
                "geometry_msgs/Pose",
                "geometry_msgs/Point",
                "geometry_msgs/Quaternion",
                "std_msgs/Header",
                "builtin_interfaces/Time",
            ],
        ),
    ],
)
def test_definition_is_the_rosbag2_concatenation(root: str, deps: list[str]) -> None:
    text = message_definition(root)
    assert text == rosbag2_text(root, deps)
    assert not text.startswith("=")  # no delimiter before the root
    names = [line[5:] for line in text.split("\n") if line.startswith("MSG: ")]
    assert names == deps
    assert text.count(DELIM) == len(deps)


def test_short_type_name_gives_the_same_text() -> None:
    assert message_definition("nav_msgs/Odometry") == message_definition("nav_msgs/msg/Odometry")


@pytest.mark.parametrize("msg_type", TYPES)
def test_type_hash_matches_json_and_rosbags(msg_type: str) -> None:
    package, _, name = msg_type.split("/")
    data = json.loads((Path(sys.prefix) / "share" / package / "msg" / f"{name}.json").read_text())
    expected = next(h["hash_string"] for h in data["type_hashes"] if h["type_name"] == msg_type)
    assert type_hash(msg_type) == expected
    assert type_hash(msg_type) == get_typestore(Stores.ROS2_JAZZY).hash_rihs01(msg_type)


@pytest.mark.parametrize(
    ("msg_type", "match"),
    [
        ("nope_msgs/msg/Nothing", "unknown message type 'nope_msgs/msg/Nothing'"),
        ("nav_msgs/msg/Nothing", "unknown message type 'nav_msgs/msg/Nothing'"),
        ("Odometry", "invalid message type 'Odometry'"),
        ("nav_msgs/msg/Odometry/extra", "invalid message type"),
    ],
)
def test_unknown_or_invalid_types_raise(msg_type: str, match: str) -> None:
    with pytest.raises(BagError, match=match):
        message_definition(msg_type)
    with pytest.raises(BagError, match=match):
        type_hash(msg_type)


@pytest.fixture
def fake_prefix(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    """A prefix with a package whose message needs a type that is not installed."""
    msg_dir = tmp_path / "share" / "fake_msgs" / "msg"
    msg_dir.mkdir(parents=True)
    (msg_dir / "Broken.msg").write_text("fake_msgs/Missing missing\n")
    (msg_dir / "Local.msg").write_text("# no json next to it\nstd_msgs/Header header\n")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path))
    clear_cache()
    yield tmp_path
    monkeypatch.delenv("AMENT_PREFIX_PATH")
    clear_cache()


def test_missing_dependency_names_root_and_dependency(fake_prefix: Path) -> None:
    with pytest.raises(BagError, match=r"'fake_msgs/msg/Broken'.*'fake_msgs/Missing'"):
        message_definition("fake_msgs/msg/Broken")


def test_ament_prefix_path_is_searched_first_and_missing_json_gives_empty_hash(
    fake_prefix: Path,
) -> None:
    local = fake_prefix / "share" / "fake_msgs" / "msg" / "Local.msg"
    assert find_interface_file("fake_msgs/msg/Local") == local
    text = message_definition("fake_msgs/msg/Local")
    assert text.startswith("# no json next to it\n") and f"{DELIM}MSG: std_msgs/Header\n" in text
    assert type_hash("fake_msgs/msg/Local") == ""
    assert type_hash("std_msgs/msg/Header").startswith("RIHS01_")  # still found in sys.prefix


def test_works_without_ament_prefix_path_and_without_rclpy() -> None:
    env = {k: v for k, v in os.environ.items() if k != "AMENT_PREFIX_PATH"}
    code = (
        "import sys; from auv_bag import message_definition, type_hash, BagWriter, open_bag\n"
        "assert 'MSG: std_msgs/Header' in message_definition('nav_msgs/msg/Odometry')\n"
        "assert type_hash('nav_msgs/msg/Odometry').startswith('RIHS01_')\n"
        "assert 'rclpy' not in sys.modules, 'the bag core imported rclpy'\n"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=False
    )
    assert result.returncode == 0, result.stderr


def test_share_dir_is_found_from_site_packages_when_sys_prefix_is_elsewhere(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    expected = find_interface_file("nav_msgs/msg/Odometry")
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    monkeypatch.setattr(sys, "prefix", str(tmp_path))
    monkeypatch.setattr(sys, "base_prefix", str(tmp_path))
    clear_cache()
    try:
        assert find_interface_file("nav_msgs/msg/Odometry") == expected
        assert message_definition("nav_msgs/msg/Odometry").count("\nMSG: ") == 9
    finally:
        monkeypatch.undo()
        clear_cache()
