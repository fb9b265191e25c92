"""The fast Odometry/JointState CDR codec agrees with rclpy's serialization both ways, and the
fixed layouts it reads are the installed definitions."""

from __future__ import annotations

import math

import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.typesys import Stores, get_typestore
from sensor_msgs.msg import JointState

from auv_bag.schema import flat_fields, message_definition
from auv_contract import convert
from auv_contract.cdr import (
    JOINT_STATE_FIELDS,
    ODOMETRY_FIELDS,
    decode_joint_state,
    decode_odometry,
)

STATES = [
    (1.0, 2.0, 3.0, 0.1, 0.2, 0.3, 1.5, 0.1, 0.1, 0.01, 0.02, 0.03),
    (-40.5, 1e3, 29.9, -0.09, -0.7, 11.0, 1.2, -0.3, 0.05, -0.2, 0.4, 0.04),
]


def _values(msg: Odometry) -> tuple:
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    return (
        msg.header.stamp.sec,
        msg.header.stamp.nanosec,
        msg.header.frame_id,
        msg.child_frame_id,
        p.x,
        p.y,
        p.z,
        o.x,
        o.y,
        o.z,
        o.w,
        lin.x,
        lin.y,
        lin.z,
        ang.x,
        ang.y,
        ang.z,
        tuple(msg.pose.covariance),
        tuple(msg.twist.covariance),
    )


@pytest.mark.parametrize("state", STATES)
@pytest.mark.parametrize("t_ns", [0, 50_000_000, 299_950_000_000])
def test_encoded_bytes_decode_to_the_python_message(state, t_ns):
    stamp = convert.time_msg(t_ns)
    for fast, slow in (
        (convert.odometry_ned_bytes, convert.odometry_ned),
        (convert.odometry_enu_bytes, convert.odometry_enu),
    ):
        data = fast(state, t_ns)
        assert len(data) == len(serialize_message(slow(state, stamp)))
        assert _values(deserialize_message(data, Odometry)) == _values(slow(state, stamp))


@pytest.mark.parametrize("state", STATES)
def test_decoder_reads_rclpy_serialized_messages(state):
    msg = convert.odometry_ned(state, convert.time_msg(1_234_567_890_123))
    stamp, pose, twist = decode_odometry(serialize_message(msg))
    assert stamp == 1_234_567_890_123
    o = msg.pose.pose.orientation
    assert pose == (state[0], state[1], state[2], o.x, o.y, o.z, o.w)
    assert twist == tuple(state[6:12])
    _, pos, (_, theta, psi) = convert.ned_pose_bytes(serialize_message(msg))
    assert pos == tuple(state[0:3])
    assert theta == pytest.approx(state[4], abs=1e-12)
    assert math.cos(psi - state[5]) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("frame_id", ["", "o", "odom", "odom_ned", "world_ned_long_name"])
@pytest.mark.parametrize("child", ["", "b", "base_link_fsd", "remus/base_link"])
def test_odometry_decoder_for_any_frame_id_length(frame_id, child):
    """Strings shift the doubles; they are 8-aligned from the payload start, after the header."""
    msg = convert.odometry_ned(STATES[1], convert.time_msg(1_700_000_000_123_456_789))
    msg.header.frame_id, msg.child_frame_id = frame_id, child
    stamp, pose, twist = decode_odometry(serialize_message(msg))
    back = deserialize_message(serialize_message(msg), Odometry)
    assert stamp == 1_700_000_000_123_456_789
    p, o = back.pose.pose.position, back.pose.pose.orientation
    assert pose == (p.x, p.y, p.z, o.x, o.y, o.z, o.w)
    assert twist == tuple(STATES[1][6:12])


@pytest.mark.parametrize(
    ("frame_id", "names", "position"),
    [
        ("", ["depth", "yaw"], [29.5, 12.25]),
        ("x", ["rudder", "stern_plane"], [0.01, -0.24]),
        ("base_link", ["a"], [1.0]),
        ("", ["stern_plane", "rudder", "extra_joint_name"], [-0.1, 0.2, 3.0]),
        ("fr", [], []),
        ("", ["depth", "yaw"], []),  # names without positions
    ],
)
def test_joint_state_decoder_reads_rclpy_serialized_messages(frame_id, names, position):
    msg = JointState(name=names, position=position)
    msg.velocity = msg.effort = [0.5] * len(position)
    msg.header.frame_id = frame_id
    msg.header.stamp = convert.time_msg(12_345_000_000)
    assert decode_joint_state(serialize_message(msg)) == (
        12_345_000_000,
        tuple(names),
        tuple(position),
    )


def test_decoders_refuse_other_encapsulations():
    data = bytearray(serialize_message(convert.odometry_ned(STATES[0], convert.time_msg(0))))
    data[1] = 0x07  # XCDR2 little endian: other alignment rules
    with pytest.raises(ValueError, match="not plain CDR"):
        decode_odometry(bytes(data))
    with pytest.raises(ValueError, match="not plain CDR"):
        decode_joint_state(b"\x00")


def test_the_fixed_layouts_are_the_installed_definitions():
    for msg_type, fields in (
        ("nav_msgs/msg/Odometry", ODOMETRY_FIELDS),
        ("sensor_msgs/msg/JointState", JOINT_STATE_FIELDS),
    ):
        assert flat_fields(message_definition(msg_type), msg_type) == fields
    root_only = message_definition("nav_msgs/msg/Odometry").split("\n" + "=" * 80)[0]
    assert flat_fields(root_only, "nav_msgs/msg/Odometry") is None  # dependencies missing
    store = get_typestore(Stores.ROS2_JAZZY)  # rosbags writes its own schema text
    text, _ = store.generate_msgdef("nav_msgs/msg/Odometry", ros_version=2)
    assert flat_fields(text, "nav_msgs/msg/Odometry") == ODOMETRY_FIELDS
    other = message_definition("nav_msgs/msg/Odometry").replace(
        "string child_frame_id", "string child_frame_id\nuint8 quality"
    )
    assert flat_fields(other, "nav_msgs/msg/Odometry") != ODOMETRY_FIELDS


def test_joint_state_codec_matches_rclpy_and_reads_only_its_own_layout():
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState

    from auv_contract.cdr import JointStateCodec, decode_joint_state_rates, time_bytes

    codec = JointStateCodec(("depth", "yaw"))
    data = codec.encode(12_000_000_345, (1.5, -2.0), (0.25, 0.5))
    msg = deserialize_message(data, JointState)  # rclpy reads every field back
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (12, 345)
    assert list(msg.name) == ["depth", "yaw"] and list(msg.position) == [1.5, -2.0]
    assert list(msg.velocity) == [0.25, 0.5] and list(msg.effort) == [0.0, 0.0]
    assert codec.decode(data) == (12_000_000_345, (1.5, -2.0), (0.25, 0.5), (0.0, 0.0))
    assert decode_joint_state_rates(data) == (12_000_000_345, ("depth", "yaw"), (1.5, -2.0),
                                              (0.25, 0.5))  # fmt: skip
    assert JointStateCodec(("depth", "roll")).decode(data) is None  # other names: generic path
    assert codec.decode(data[:-8]) is None and codec.decode(b"\x00\x00" + data[2:]) is None
    assert time_bytes(5_000_000_001)[4:] == b"\x05\x00\x00\x00\x01\x00\x00\x00"
