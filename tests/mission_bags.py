"""Bags of a closed-loop run for the tests that read or score bags (no graph needed).

* :func:`working_mission`: the 20 s plain-loop mission of the working SIFOFLC set (401 ticks of
  :data:`TICK_NS`; the ``mission`` fixture of ``tests/conftest.py``).
* :func:`write_run`: that mission as the bag of another stack (any epoch, references at any rate,
  a wrapped heading, with or without fins).
* :func:`joint_bytes`: a ``sensor_msgs/JointState`` as rclpy serializes it, any names.
"""

from __future__ import annotations

from pathlib import Path

from rclpy.serialization import serialize_message
from sensor_msgs.msg import JointState

from auv_bag import BagWriter
from auv_contract.convert import odometry_enu_bytes, odometry_ned_bytes
from auv_contract.interface import FIN_STATE, ODOM, ODOM_NED, REFERENCE
from auv_control_node.paramfile import packaged_param_file
from auv_score.fitness import wrap_angle
from tuner.mission import MissionRecord, MissionSpec, axis_setup_from_files, run_mission

TICK_NS = 50_000_000
"""The mission's tick [ns] (20 Hz)."""


def joint_bytes(names: list[str], values: list[float], t_ns: int) -> bytes:
    """A JointState with these names and positions (velocities, efforts 0) stamped ``t_ns`` [ns],
    serialized by rclpy (CDR)."""
    msg = JointState(name=names, position=values)
    msg.velocity = msg.effort = [0.0] * len(names)
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(t_ns, 1_000_000_000)
    return serialize_message(msg)


def working_mission() -> MissionRecord:
    """The 20 s mission of the working SIFOFLC set (``sifoflc_cascade.yaml``), plain loop."""
    f = packaged_param_file("sifoflc").with_name("sifoflc_cascade.yaml")
    spec = MissionSpec(
        heading=axis_setup_from_files(f), depth=axis_setup_from_files(f), end_time=20
    )
    return run_mission(spec)


def write_run(
    path: Path,
    rec: MissionRecord,
    *,
    origin_ns: int = 0,
    ref_every: int = 1,
    wrap_yaw: bool = False,
    fins: bool = True,
) -> Path:
    """The mission as a bag of another stack: stamps from ``origin_ns``, references every
    ``ref_every`` ticks (optionally with a wrapped heading)."""
    with BagWriter(path) as writer:
        for name, topic in (("/odom_ned", ODOM_NED), ("/odom", ODOM), ("/fins/state", FIN_STATE),
                            ("/guidance/reference", REFERENCE)):  # fmt: skip
            writer.add_topic(name, topic.msg_type, topic.qos)
        for k, state in enumerate(rec.state):
            t = origin_ns + k * TICK_NS
            writer.write("/odom_ned", t, odometry_ned_bytes(state, t))
            writer.write("/odom", t, odometry_enu_bytes(state, t))
            if k % ref_every == 0:
                yaw = float(wrap_angle(rec.yaw_ref[k])) if wrap_yaw else rec.yaw_ref[k]
                writer.write("/guidance/reference", t,
                             joint_bytes(["depth", "yaw"], [rec.depth_ref[k], yaw], t))  # fmt: skip
            if fins:
                fin = joint_bytes(["rudder", "stern_plane"], [rec.rudder[k], rec.stern[k]], t)
                writer.write("/fins/state", t, fin)
    return path
