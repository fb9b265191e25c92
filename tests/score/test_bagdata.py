"""Scoring other stacks' bags: any epoch, references at any rate, sqlite3 storage, strict JSON,
and the fixed-layout decoding bit-identical to decoding with the bag's schema."""

from __future__ import annotations

import json
import math
import shutil
import sqlite3
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from mcap.writer import Writer
from mission_bags import TICK_NS, joint_bytes, write_run
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Rosbag2Writer
from rosbags.typesys import Stores, get_typestore

from auv_bag import BagError, BagWriter, message_definition, open_bag
from auv_contract.convert import odometry_ned_bytes
from auv_contract.interface import ODOM_NED, REFERENCE
from auv_score import ScoringOptions, cli
from auv_score.bagdata import load_run, uses_fixed_layout, window_options
from auv_score.summary import summarize

EPOCH_NS = 1_700_000_000_123_456_789  # a wall-clock stamp (2023) with every digit used


def score_json(capsys: pytest.CaptureFixture[str], *args: str) -> list[dict]:
    code = cli.main([*args, "--json"])
    out = capsys.readouterr()
    assert code == 0, out.out + out.err
    return json.loads(out.out, parse_constant=_refuse)


def _refuse(name: str) -> float:
    raise AssertionError(f"{name} is not JSON")


def test_a_bag_stamped_from_the_epoch_scores_like_one_from_zero(tmp_path, mission, capsys):
    zero = write_run(tmp_path / "zero.mcap", mission)
    epoch = write_run(tmp_path / "epoch.mcap", mission, origin_ns=EPOCH_NS)
    a, b = load_run(zero), load_run(epoch)
    assert b.t_origin_ns == EPOCH_NS and a.t_origin_ns == 0
    assert np.array_equal(a.t, b.t) and b.t[0] == 0.0 and b.t[1] == 0.05  # exact seconds
    assert np.array_equal(a.state, b.state)
    rows = score_json(capsys, str(zero), str(epoch))
    assert rows[0]["summary"] == rows[1]["summary"]
    assert rows[1]["t_origin_ns"] == EPOCH_NS
    profile = score_json(capsys, str(zero), str(epoch), "--no-reference-topic")
    assert [r["references"] for r in profile] == ["profile", "profile"]
    assert profile[0]["summary"] == profile[1]["summary"]  # the profile starts at the first stamp
    assert profile[1]["summary"]["fitness"] == pytest.approx(rows[1]["summary"]["fitness"])


def test_t0_equal_to_the_first_stamp_is_inside_the_window(tmp_path, mission, capsys):
    epoch = write_run(tmp_path / "epoch.mcap", mission, origin_ns=EPOCH_NS)
    first = EPOCH_NS / 1e9  # 1700000000.1234567: not the stamp to the nanosecond
    default = score_json(capsys, str(epoch), "--t0", "0")
    absolute = score_json(capsys, str(epoch), "--absolute-time", "--t0", repr(first))
    assert absolute[0]["summary"] == default[0]["summary"]
    later = score_json(capsys, str(epoch), "--t0", "5", "--t-end", "19.999999999")
    run = load_run(epoch)
    opts = window_options(run, ScoringOptions(t0=5.0, t_end=19.999999999))
    assert opts.t_end == run.t[-1] == 20.0  # within half a sample of the last stamp
    assert later[0]["summary"]["fitness"] == summarize(run, options=opts).fitness


def test_t0_outside_the_record_is_still_an_error(tmp_path, mission, capsys):
    epoch = write_run(tmp_path / "epoch.mcap", mission, origin_ns=EPOCH_NS)
    assert cli.main([str(epoch), "--t0", "-0.5", "--json"]) == 2
    assert "t0" in capsys.readouterr().err


@pytest.mark.parametrize("wrap_yaw", [False, True])
def test_references_at_another_rate_are_resampled_onto_the_odometry(
    tmp_path, mission, capsys, wrap_yaw
):
    full = load_run(write_run(tmp_path / "full.mcap", mission))
    path = write_run(tmp_path / "half.mcap", mission, ref_every=2, wrap_yaw=wrap_yaw)
    half = load_run(path)
    assert full.reference_source == "/guidance/reference"
    assert half.reference_source == "/guidance/reference (resampled)"
    assert "201 messages (10 Hz) linearly interpolated onto 401 odometry stamps (20 Hz)" in (
        half.reference_note
    )
    assert np.array_equal(half.depth_ref[::2], mission.depth_ref[::2])
    # the paper's references are ramps: interpolating every other sample loses nothing
    assert np.allclose(half.depth_ref, full.depth_ref, rtol=0, atol=1e-12)
    assert np.allclose(half.yaw_ref, full.yaw_ref, rtol=0, atol=1e-12)
    assert summarize(half).fitness == pytest.approx(summarize(full).fitness, rel=1e-9)
    assert cli.main([str(path), str(tmp_path / "full.mcap")]) == 0
    table = capsys.readouterr().out
    refs = next(line for line in table.splitlines() if line.startswith("references "))
    assert refs.split()[1:] == ["resampled", "topic"]
    assert "/half.mcap: /guidance/reference: 201 messages (10 Hz) linearly interpolated" in table


@pytest.mark.parametrize(("period_ns", "kind"), [(30_000_000, "resampled"), (25_000_000, "topic")])
def test_references_at_a_higher_or_unrelated_rate(tmp_path, mission, period_ns, kind):
    """33.3 Hz references are interpolated, 40 Hz ones picked at the 20 Hz odometry stamps."""
    from guidance_node.profiles import GuidanceConfig, SpiralReference

    guide = SpiralReference(GuidanceConfig())
    path = tmp_path / "refs.mcap"
    with BagWriter(path) as writer:
        writer.add_topic("/odom_ned", ODOM_NED.msg_type, ODOM_NED.qos)
        writer.add_topic("/guidance/reference", REFERENCE.msg_type, REFERENCE.qos)
        for k, state in enumerate(mission.state):
            writer.write(
                "/odom_ned",
                EPOCH_NS + k * TICK_NS,
                odometry_ned_bytes(state, EPOCH_NS + k * TICK_NS),
            )
        for t_ns in range(0, 20_030_000_001, period_ns):  # to a little past the last tick
            ref = guide.at(t_ns / 1e9)
            data = joint_bytes(["depth", "yaw"], [ref.depth, ref.yaw], EPOCH_NS + t_ns)
            writer.write("/guidance/reference", EPOCH_NS + t_ns, data)
    run = load_run(path)
    assert (kind == "resampled") == run.reference_source.endswith("(resampled)")
    assert np.allclose(run.depth_ref, mission.depth_ref, rtol=0, atol=1e-12)
    assert np.allclose(run.yaw_ref, mission.yaw_ref, rtol=0, atol=1e-12)
    if kind == "topic":
        assert "a message at every odometry stamp (802 messages)" in run.reference_note
    else:
        assert (
            "668 messages (33.33 Hz) linearly interpolated onto 401 odometry stamps (20 Hz)"
            in run.reference_note
        )


def test_a_reference_topic_ending_early_is_held_and_said(tmp_path, mission):
    path = write_run(tmp_path / "r.mcap", mission, ref_every=7)  # last reference at tick 399
    run = load_run(path)
    assert run.depth_ref[-1] == mission.depth_ref[399]
    assert "held at the first/last value for 1 stamps" in run.reference_note


def test_json_is_strict_without_fins(tmp_path, mission, capsys):
    path = write_run(tmp_path / "nofins.mcap", mission, fins=False)
    rows = score_json(capsys, str(path))  # parse_constant refuses NaN / Infinity
    assert rows[0]["summary"]["stern_saturated_pct"] is None
    assert math.isfinite(rows[0]["summary"]["fitness"])
    with_fins = write_run(tmp_path / "fins.mcap", mission)
    other = score_json(capsys, str(with_fins), "--fins-topic", "/no/such/topic")
    assert other[0]["summary"]["stern_saturated_pct"] is None
    assert score_json(capsys, str(with_fins))[0]["summary"]["stern_saturated_pct"] > 0


def rosbags_sqlite3(source: Path, out: Path) -> Path:
    store = get_typestore(Stores.ROS2_JAZZY)
    reader = open_bag(source)
    with Rosbag2Writer(out, version=9, storage_plugin=StoragePlugin.SQLITE3) as writer:
        conns = {t.name: writer.add_connection(t.name, t.msg_type, typestore=store)
                 for t in reader.topics}  # fmt: skip
        for msg in reader.messages():
            writer.write(conns[msg.topic], msg.log_time_ns, msg.data)
    return out


def test_sqlite3_bags_score_like_mcap(tmp_path, mission, capsys):
    mcap = write_run(tmp_path / "run.mcap", mission, origin_ns=EPOCH_NS)
    db = rosbags_sqlite3(mcap, tmp_path / "run_db3")
    rows = score_json(capsys, str(mcap), str(db), "--odom-topic", "/odom", "--frame", "enu")
    assert rows[0]["summary"] == rows[1]["summary"]
    for generic in (False, True):
        a, b = load_run(mcap, generic=generic), load_run(db, generic=generic)
        assert np.array_equal(a.state, b.state) and np.array_equal(a.t, b.t)


@pytest.mark.parametrize(("topic", "frame"), [("/odom_ned", "ned"), ("/odom", "enu")])
def test_fixed_layout_decoding_is_bit_identical_to_the_schema_decoder(
    tmp_path, mission, topic, frame
):
    path = write_run(tmp_path / "run.mcap", mission, origin_ns=EPOCH_NS, ref_every=3)
    fast = load_run(path, odom_topic=topic, frame=frame)
    slow = load_run(path, odom_topic=topic, frame=frame, generic=True)
    for name in ("t", "state", "depth_ref", "yaw_ref", "rudder", "stern"):
        assert np.array_equal(getattr(fast, name), getattr(slow, name), equal_nan=True), name
    assert (fast.reference_source, fast.t_origin_ns) == (slow.reference_source, slow.t_origin_ns)
    assert summarize(fast).fitness == summarize(slow).fitness
    cols = [0, 1, 2, 6, 7, 8, 9, 10, 11]
    assert np.array_equal(fast.state[:, cols], mission.state[:, cols])  # sign flips are exact
    assert np.allclose(fast.state, mission.state, rtol=0, atol=1e-9)


def test_messages_whose_layout_changes_are_read_one_by_one(tmp_path, mission):
    """Frame ids and joint names that change mid-bag (and duplicate stamps: first wins)."""
    from rclpy.serialization import serialize_message

    from auv_contract import convert

    path = tmp_path / "mixed.mcap"
    with BagWriter(path) as writer:
        for name, topic in (("/odom_ned", ODOM_NED), ("/guidance/reference", REFERENCE)):
            writer.add_topic(name, topic.msg_type, topic.qos)
        for k, state in enumerate(mission.state):
            t = EPOCH_NS + k * TICK_NS
            msg = convert.odometry_ned(state, convert.time_msg(t))
            msg.header.frame_id = ("odom_ned", "map", "")[k % 3]
            writer.write("/odom_ned", t, serialize_message(msg))
            if k % 50 == 7:  # a second message with the same stamp, other values: ignored
                msg.pose.pose.position.z += 100.0
                writer.write("/odom_ned", t, serialize_message(msg))
            pair = [("depth", mission.depth_ref[k]), ("yaw", mission.yaw_ref[k])]
            if k % 2:
                pair.reverse()
            extra = [("trim", 0.5)] if k % 5 == 0 else []
            names, values = zip(*(extra + pair), strict=True)
            writer.write("/guidance/reference", t, joint_bytes(list(names), list(values), t))
    fast, slow = load_run(path), load_run(path, generic=True)
    for name in ("t", "state", "depth_ref", "yaw_ref"):
        assert np.array_equal(getattr(fast, name), getattr(slow, name), equal_nan=True), name
    assert np.array_equal(fast.depth_ref, mission.depth_ref)
    assert np.array_equal(fast.state[:, 2], mission.state[:, 2])


def test_a_schema_with_another_layout_is_not_read_with_the_fixed_layout(tmp_path):
    path = tmp_path / "other.mcap"
    text = message_definition("nav_msgs/msg/Odometry")
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2")
        for name, body in (("/std", text), ("/ext", text.replace(
                "string child_frame_id", "string child_frame_id\nuint8 quality"))):  # fmt: skip
            sid = writer.register_schema("nav_msgs/msg/Odometry", "ros2msg", body.encode())
            cid = writer.register_channel(name, "cdr", sid)
            writer.add_message(cid, log_time=0, data=b"\x00\x01\x00\x00", publish_time=0)
        writer.finish()
    bag = open_bag(path)
    assert uses_fixed_layout(bag, "/std") and not uses_fixed_layout(bag, "/ext")


def test_undecodable_odometry_is_a_bag_error(tmp_path):
    path = tmp_path / "bad.mcap"
    with BagWriter(path) as writer:
        writer.add_topic("/odom_ned", ODOM_NED.msg_type, ODOM_NED.qos)
        writer.write("/odom_ned", 0, b"\x00\x01\x00\x00\x01")
    with pytest.raises(BagError, match="cannot decode '/odom_ned'"):
        load_run(path)


def test_wrong_types_and_encodings_are_bag_errors(tmp_path, mission):
    from auv_contract.interface import CLOCK

    path = tmp_path / "types.mcap"
    with BagWriter(path) as writer:
        writer.add_topic("/odom_ned", ODOM_NED.msg_type, ODOM_NED.qos)
        writer.add_topic("/guidance/reference", CLOCK.msg_type, CLOCK.qos)
        writer.write("/odom_ned", 0, odometry_ned_bytes(mission.state[0], 0))
        writer.write("/guidance/reference", 0, b"\x00\x01\x00\x00" + bytes(8))
    with pytest.raises(BagError, match="/guidance/reference is rosgraph_msgs/msg/Clock, expected"):
        load_run(path)
    with pytest.raises(BagError, match="is rosgraph_msgs/msg/Clock, expected nav_msgs"):
        uses_fixed_layout(open_bag(path), "/guidance/reference")
    json_bag = tmp_path / "json.mcap"
    with json_bag.open("wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2")
        sid = writer.register_schema("nav_msgs/msg/Odometry", "jsonschema", b"{}")
        cid = writer.register_channel("/odom_ned", "json", sid)
        writer.add_message(cid, log_time=0, data=b"{}", publish_time=0)
        writer.finish()
    with pytest.raises(BagError, match="/odom_ned is 'json', expected 'cdr'"):
        load_run(json_bag)


def _rewrite_db3(db: Path, topic: str, k: int, change: Any) -> None:
    """Apply ``change(bytes) -> bytes`` to message ``k`` of ``topic`` in a bag's sqlite3 file."""
    with sqlite3.connect(next(db.glob("*.db3"))) as con:
        (tid,) = con.execute("SELECT id FROM topics WHERE name = ?", (topic,)).fetchone()
        rowid, data = con.execute(
            "SELECT id, data FROM messages WHERE topic_id = ? ORDER BY timestamp, id "
            "LIMIT 1 OFFSET ?",
            (tid, k),
        ).fetchone()
        con.execute("UPDATE messages SET data = ? WHERE id = ?", (change(bytes(data)), rowid))


def _flip(offset: int, bit: int) -> Any:
    return lambda data: data[:offset] + bytes([data[offset] ^ (1 << bit)]) + data[offset + 1 :]


def test_integrity_is_stated_per_format_and_sqlite3_checks_what_it_can(tmp_path, mission, capsys):
    """MCAP chunks carry CRC-32s; sqlite3 has none: the scorer says so, and refuses what it can
    see (a stamp that goes back, a count that differs from the stored metadata)."""
    mcap = write_run(tmp_path / "run.mcap", mission)
    db = rosbags_sqlite3(mcap, tmp_path / "run_db3")
    rows = score_json(capsys, str(mcap), str(db))
    assert (
        rows[0]["integrity"].startswith("mcap: CRC-32 of all ")
        and "chunks checked" in (rows[0]["integrity"])
    )
    assert rows[1]["integrity"].startswith("sqlite3: no checksums, cannot be verified")
    assert cli.main([str(db)]) == 0
    assert "/run_db3: sqlite3: no checksums, cannot be verified" in capsys.readouterr().out
    stamp_seconds = 4  # CDR header, then the stamp's int32 seconds
    late = tmp_path / "late_db3"
    shutil.copytree(db, late)
    _rewrite_db3(late, "/odom_ned", 100, _flip(stamp_seconds + 1, 0))  # +256 s on one stamp
    with pytest.raises(BagError, match=r"/odom_ned stamps go back at message 101"):
        load_run(late)
    short = tmp_path / "short_db3"
    shutil.copytree(db, short)
    with sqlite3.connect(next(short.glob("*.db3"))) as con:
        con.execute("DELETE FROM messages WHERE id = (SELECT MAX(id) FROM messages)")
    with pytest.raises(BagError, match=r"its metadata counts \d+ messages on /\S+, the messages"):
        load_run(short)
    # What no reader can see: a flipped bit in a value (position.x of one tick) scores, the
    # same as the bag with the honest value would, unnoticed; hence the integrity line.
    quiet = tmp_path / "quiet_db3"
    shutil.copytree(db, quiet)
    x_offset = len(odometry_ned_bytes(mission.state[0], 0)) - 8 * (6 + 36 + 36 + 7)
    _rewrite_db3(quiet, "/odom_ned", 100, _flip(x_offset + 6, 0))
    a, b = load_run(db), load_run(quiet)
    assert b.integrity.startswith("sqlite3") and not np.array_equal(a.state, b.state)
