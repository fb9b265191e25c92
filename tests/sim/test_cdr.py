"""The fast Odometry CDR codec agrees with rclpy's serialization both ways."""

from __future__ import annotations

import math

import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message

from auv_contract import convert
from auv_contract.cdr import decode_odometry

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
