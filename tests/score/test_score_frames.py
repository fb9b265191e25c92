"""``auv-score`` reads the odometry's frame convention from the bag and never scores ENU as NED.

Bags written by ``rosbags`` (an independent writer, MCAP): the 20 s mission's odometry as
another stack would record it, ENU (``map -> auv/base_link`` on ``/nav/odom``) or NED
(``remus1/odom_ned -> remus1/base_link_fsd``), without references. Each is scored with and
without ``--frame``: the same numbers as the project's own NED record of the run, or an error
that names the option to give; the fallback to the built-in profile is said in the output.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mission_bags import TICK_NS
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from auv_contract.frames import quat_from_euler, state_to_enu
from auv_score.cli import main as score_main
from auv_score.frames import convention

STORE = get_typestore(Stores.ROS2_JAZZY)
ODOMETRY = "nav_msgs/msg/Odometry"


def _odometry(t_ns: int, frame: str, child: str, pos: Any, quat: Any, twist: Any) -> Any:
    t = STORE.types
    sec, nanosec = divmod(t_ns, 1_000_000_000)
    header = t["std_msgs/msg/Header"](t["builtin_interfaces/msg/Time"](sec, nanosec), frame)
    pose = t["geometry_msgs/msg/Pose"](
        t["geometry_msgs/msg/Point"](*pos), t["geometry_msgs/msg/Quaternion"](*quat)
    )
    vec = t["geometry_msgs/msg/Vector3"]
    twist_msg = t["geometry_msgs/msg/Twist"](vec(*twist[:3]), vec(*twist[3:]))
    cov = np.zeros(36)
    return t[ODOMETRY](
        header,
        child,
        t["geometry_msgs/msg/PoseWithCovariance"](pose, cov),
        t["geometry_msgs/msg/TwistWithCovariance"](twist_msg, cov.copy()),
    )


def _write(path: Path, mission: Any, *, topic: str, frames: tuple[str, str], enu: bool) -> Path:
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(topic, ODOMETRY, typestore=STORE)
        for k, state in enumerate(mission.state):
            if enu:
                pos, quat, twist = state_to_enu(state)
            else:
                pos, quat, twist = state[:3], quat_from_euler(*state[3:6]), state[6:]
            msg = _odometry(k * TICK_NS, *frames, pos, quat, twist)
            writer.write(conn, k * TICK_NS, STORE.serialize_cdr(msg, ODOMETRY))
    return path


def _score(capsys: pytest.CaptureFixture, *args: str) -> tuple[int, str, str]:
    code = score_main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def bags(mission: Any, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("frames")
    return {
        "enu": _write(folder / "enu", mission, topic="/nav/odom", frames=("map", "auv/base_link"),
                      enu=True),
        "ned": _write(folder / "ned", mission, topic="/nav/odom",
                      frames=("remus1/odom_ned", "remus1/base_link_fsd"), enu=False),
        "odd": _write(folder / "odd", mission, topic="/nav/odom", frames=("world_fixed", "hull"),
                      enu=True),
    }  # fmt: skip


@pytest.fixture(scope="module")
def truth(mission: Any, tmp_path_factory: pytest.TempPathFactory) -> dict[str, float]:
    """The project's own NED record of the run (``/odom_ned``), scored on the profile."""
    from mission_bags import write_run

    from auv_score.bagdata import load_run
    from auv_score.summary import summarize

    bag = write_run(tmp_path_factory.mktemp("truth") / "run.mcap", mission)
    return summarize(load_run(bag, reference_topic=None)).as_dict()


def _summary(out: str) -> dict[str, Any]:
    (row,) = json.loads(out)
    assert row["summary"] is not None, row
    return row


@pytest.mark.parametrize(("kind", "frame"), [("enu", None), ("enu", "enu"), ("ned", None),
                                             ("ned", "ned"), ("odd", "enu")])  # fmt: skip
def test_every_bag_scores_the_same_run_with_or_without_frame(
    bags, truth, capsys, kind: str, frame: str | None
):
    args = [str(bags[kind]), "--odom-topic", "/nav/odom", "--json"]
    code, out, err = _score(capsys, *args, *(["--frame", frame] if frame else []))
    assert code == 0, err
    row = _summary(out)
    for key in ("final_depth_error_m", "final_yaw_error_deg", "fitness", "cruise_speed_mps"):
        assert abs(row["summary"][key] - truth[key]) < 1e-9, key
    assert row["references"] == "profile"
    said = {"enu": "ENU", "ned": "NED", "odd": "ENU"}[kind]
    how = "from the frame ids" if frame is None else "as stated"
    assert f"/nav/odom: {said} {how}" in row["frame"]


@pytest.mark.parametrize(("kind", "frame", "give"), [("enu", "ned", "--frame enu"),
                                                     ("ned", "enu", "--frame ned")])  # fmt: skip
def test_a_frame_that_contradicts_the_frame_ids_is_an_error_naming_the_right_one(
    bags, capsys, kind: str, frame: str, give: str
):
    code, out, _ = _score(capsys, str(bags[kind]), "--odom-topic", "/nav/odom", "--frame", frame)
    assert code == 2
    assert f"--frame {frame} contradicts its frame ids" in out and f"give {give}" in out
    assert "fitness" not in out  # no number at all


def test_unknown_frame_ids_without_frame_are_an_error_naming_both_options(bags, capsys):
    code, out, _ = _score(capsys, str(bags["odd"]), "--odom-topic", "/nav/odom")
    assert code == 2
    assert "world_fixed -> hull are of no known convention" in out
    assert "give --frame enu or --frame ned" in out and "fitness" not in out


def test_the_table_says_how_frames_and_references_were_read(bags, capsys):
    code, out, err = _score(capsys, str(bags["enu"]), "--odom-topic", "/nav/odom")
    assert code == 0, err
    assert "frames of " in out and "ENU from the frame ids (map -> auv/base_link)" in out
    assert "warning: " in out and "scored against the built-in reference profile" in out


@pytest.mark.parametrize(
    ("frame_id", "child", "expected"),
    [
        ("odom", "base_link", "enu"),
        ("map", "auv/base_link", "enu"),
        ("remus1/odom_ned", "remus1/base_link_fsd", "ned"),
        ("map_ned", "base_link_frd", "ned"),
        ("odom", "base_link_fsd", ""),  # a mix is no convention
        ("odom_ned", "base_link", ""),
        ("", "", ""),
    ],
)
def test_the_convention_of_frame_id_pairs(frame_id: str, child: str, expected: str):
    assert convention(frame_id, child) == expected
