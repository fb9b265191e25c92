"""Messages <-> plain values for the simulator (common_interfaces types, no rclpy).

The only place where the vehicle state becomes ``nav_msgs/Odometry`` and fin commands become
numbers.
"""

from __future__ import annotations

import functools
import math
import struct
from collections.abc import Sequence

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from auv_contract.cdr import (
    JointStateCodec,
    OdometryCodec,
    TfMessageCodec,
    decode_joint_state,
    decode_joint_state_rates,
    decode_odometry,
    diagonal_covariance,
    time_bytes,
)
from auv_contract.frames import Q_ENU_NED, Q_FSD_FLU, euler_from_quat, quat_from_euler, state_to_enu
from auv_contract.interface import (
    FIN_RUDDER,
    FIN_STERN,
    FRAME_BASE,
    FRAME_BASE_FSD,
    FRAME_ODOM,
    FRAME_ODOM_NED,
    REF_DEPTH,
    REF_YAW,
    ns_to_stamp,
    stamp_to_ns,
)

# JointState arrays are always filled (velocity and effort too): rclpy serializes an empty trailing
# array with extra alignment bytes that the rosbags reader rejects ("CDR message size mismatch").


def time_msg(t_ns: int) -> Time:
    """A ``builtin_interfaces/Time`` for integer nanoseconds."""
    sec, nanosec = ns_to_stamp(t_ns)
    return Time(sec=sec, nanosec=nanosec)


def _fill(
    msg: Odometry,
    pos: Sequence[float],
    quat: Sequence[float],
    twist: Sequence[float],
    variance: float,
) -> None:
    p = msg.pose.pose.position
    p.x, p.y, p.z = float(pos[0]), float(pos[1]), float(pos[2])
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = quat
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    lin.x, lin.y, lin.z = twist[0], twist[1], twist[2]
    ang.x, ang.y, ang.z = twist[3], twist[4], twist[5]
    msg.pose.covariance = msg.twist.covariance = diagonal_covariance(variance)


def odometry_ned(
    state: Sequence[float], stamp: Time, *, frame_prefix: str = "", variance: float = 0.0
) -> Odometry:
    """Odometry of ``base_link_fsd`` in ``odom_ned``: the model state without conversion.

    ``frame_prefix`` is put before both frame ids; ``variance`` is the diagonal of both
    covariances (see :func:`auv_contract.cdr.diagonal_covariance`).
    """
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_prefix + FRAME_ODOM_NED
    msg.child_frame_id = frame_prefix + FRAME_BASE_FSD
    x, y, z, phi, theta, psi, u, v, w, p, q, r = state
    _fill(msg, (x, y, z), quat_from_euler(phi, theta, psi), (u, v, w, p, q, r), variance)
    return msg


def odometry_enu(
    state: Sequence[float], stamp: Time, *, frame_prefix: str = "", variance: float = 0.0
) -> Odometry:
    """REP-105 odometry of ``base_link`` (FLU) in ``odom`` (ENU); options as
    :func:`odometry_ned`."""
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_prefix + FRAME_ODOM
    msg.child_frame_id = frame_prefix + FRAME_BASE
    _fill(msg, *state_to_enu(state), variance)
    return msg


@functools.cache
def odometry_codecs(frame_prefix: str = "", variance: float = 0.0) -> tuple[OdometryCodec, ...]:
    """The ``(odom_ned, odom)`` encoders for a frame prefix and covariance diagonal."""
    return (
        OdometryCodec(frame_prefix + FRAME_ODOM_NED, frame_prefix + FRAME_BASE_FSD, variance),
        OdometryCodec(frame_prefix + FRAME_ODOM, frame_prefix + FRAME_BASE, variance),
    )


def odometry_ned_bytes(
    state: Sequence[float], t_ns: int, *, frame_prefix: str = "", variance: float = 0.0
) -> bytes:
    """:func:`odometry_ned` serialized (CDR), without building the Python message."""
    sec, nanosec = ns_to_stamp(t_ns)
    x, y, z, phi, theta, psi, u, v, w, p, q, r = state
    return odometry_codecs(frame_prefix, variance)[0].encode(
        sec, nanosec, (x, y, z), quat_from_euler(phi, theta, psi), (u, v, w, p, q, r)
    )


def odometry_enu_bytes(
    state: Sequence[float], t_ns: int, *, frame_prefix: str = "", variance: float = 0.0
) -> bytes:
    """:func:`odometry_enu` serialized (CDR), without building the Python message."""
    sec, nanosec = ns_to_stamp(t_ns)
    return odometry_codecs(frame_prefix, variance)[1].encode(sec, nanosec, *state_to_enu(state))


def odometry_pair_bytes(
    state: Sequence[float], t_ns: int, *, frame_prefix: str = "", variance: float = 0.0
) -> tuple[bytes, bytes]:
    """``(odometry_ned_bytes, odometry_enu_bytes)`` of one state, the quaternion computed once
    (the simulator's per-tick path)."""
    sec, nanosec = ns_to_stamp(t_ns)
    x, y, z, phi, theta, psi, u, v, w, p, q, r = state
    quat = quat_from_euler(phi, theta, psi)
    ned, enu = odometry_codecs(frame_prefix, variance)
    return (
        ned.encode(sec, nanosec, (x, y, z), quat, (u, v, w, p, q, r)),
        enu.encode(sec, nanosec, *state_to_enu(state, quat)),
    )


def ned_pose_bytes(
    data: bytes,
) -> tuple[int, tuple[float, float, float], tuple[float, float, float]]:
    """``(stamp [ns], (x, y, z) [m], (phi, theta, psi) [rad])`` of a serialized ``odom_ned``
    message (raw subscription)."""
    stamp, pose, _ = decode_odometry(data)
    return stamp, pose[0:3], euler_from_quat(pose[3:7])


def _joint_state(names: list[str], out: JointState | None) -> JointState:
    if out is not None:  # reuse a message built by this function: only values change per tick
        return out
    msg = JointState()
    msg.name = names
    msg.velocity = msg.effort = [0.0] * len(names)  # unused, but never empty (see above)
    return msg


def fin_state(
    rudder: float, stern: float, stamp: Time, out: JointState | None = None
) -> JointState:
    """The applied fin angles [rad] as ``sensor_msgs/JointState`` (``out``: reuse that message)."""
    msg = _joint_state([FIN_RUDDER, FIN_STERN], out)
    msg.header.stamp = stamp
    msg.position = [float(rudder), float(stern)]
    return msg


def fin_command(name: str, angle: float, stamp: Time, out: JointState | None = None) -> JointState:
    """A one-fin command ``sensor_msgs/JointState`` (``out``: reuse that message)."""
    msg = _joint_state([name], out)
    msg.header.stamp = stamp
    msg.position = [float(angle)]
    return msg


FIN_COMMAND_FAULTS = ("empty", "joint", "length", "cdr")
"""Kinds of malformed fin command (see :func:`fin_command_value`): no name and no position,
the fin's joint name absent (or no names at all), ``position`` not as long as ``name``, bytes
that are not a plain-CDR ``JointState``."""


def fin_command_value(
    stamp_ns: int, names: Sequence[str], positions: Sequence[float], name: str
) -> tuple[int, float] | str:
    """``(stamp [ns], angle [rad])`` of a fin command, or the kind of fault (see
    :data:`FIN_COMMAND_FAULTS`).

    The contract is ``name [<fin>]``, ``position [angle]``: a message must name the fin's joint
    and carry one position per name. The angle is returned as sent (possibly NaN or out of
    range): the simulator core decides what to do with it and counts it.
    """
    if not names and not positions:
        return "empty"
    if len(positions) != len(names):
        return "length" if names else "joint"
    if name not in names:
        return "joint"
    return stamp_ns, float(positions[list(names).index(name)])


def parse_fin_command(msg: JointState, name: str) -> tuple[int, float] | str:
    """:func:`fin_command_value` of a ``sensor_msgs/JointState`` message."""
    stamp = stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec)
    return fin_command_value(stamp, list(msg.name), list(msg.position), name)


def decode_fin_command(data: bytes, name: str) -> tuple[int, float] | str:
    """:func:`fin_command_value` of a serialized ``JointState`` (raw subscription); ``"cdr"``
    if the bytes do not decode."""
    fast = _codec((name,)).decode(data)  # the project's own layout: no parsing of names
    if fast is not None:
        return fast[0], fast[1][0]
    try:
        stamp, names, positions = decode_joint_state(data)
    except (ValueError, struct.error):
        return "cdr"
    return fin_command_value(stamp, names, positions, name)


def clock(stamp: Time) -> Clock:
    """A ``rosgraph_msgs/Clock`` for a stamp."""
    return Clock(clock=stamp)


LEVELS = {"ok": DiagnosticStatus.OK, "warn": DiagnosticStatus.WARN, "error": DiagnosticStatus.ERROR}


def status(level: str, message: str, values: dict[str, object], *, name: str) -> DiagnosticStatus:
    """A ``diagnostic_msgs/DiagnosticStatus`` with stringified key values."""
    msg = DiagnosticStatus(level=LEVELS[level], name=name, message=message, hardware_id="remus100")
    msg.values = [KeyValue(key=k, value=_str(v)) for k, v in values.items()]
    return msg


def _str(v: object) -> str:
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else str(v)
    return str(v)


def reference(
    depth: float,
    yaw: float,
    depth_rate: float,
    yaw_rate: float,
    stamp: Time,
    out: JointState | None = None,
) -> JointState:
    """The guidance references as ``sensor_msgs/JointState`` (names ``depth``, ``yaw``;
    ``out``: reuse that message)."""
    msg = _joint_state([REF_DEPTH, REF_YAW], out)
    msg.header.stamp = stamp
    msg.position = [float(depth), float(yaw)]
    msg.velocity = [float(depth_rate), float(yaw_rate)]
    return msg


def parse_reference(msg: JointState) -> tuple[int, dict[str, tuple[float, float]]]:
    """``(stamp [ns], {name: (value, rate)})`` of a reference message (rates 0 when absent).

    Values are returned as sent (possibly NaN): the consumer decides and counts.
    """
    values = {}
    for i, name in enumerate(msg.name):
        if i < len(msg.position):
            rate = float(msg.velocity[i]) if i < len(msg.velocity) else 0.0
            values[name] = (float(msg.position[i]), rate)
    return stamp_to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec), values


# -- the same messages as raw CDR (the per-tick hot path: no message objects) -------------------


@functools.cache
def _codec(names: tuple[str, ...]) -> JointStateCodec:
    return JointStateCodec(names)


def fin_state_bytes(rudder: float, stern: float, t_ns: int) -> bytes:
    """:func:`fin_state` serialized (CDR) for a stamp [ns]."""
    return _codec((FIN_RUDDER, FIN_STERN)).encode(t_ns, (float(rudder), float(stern)))


def fin_command_bytes(name: str, angle: float, t_ns: int) -> bytes:
    """:func:`fin_command` serialized (CDR) for a stamp [ns]."""
    return _codec((name,)).encode(t_ns, (float(angle),))


def fin_command_codec(name: str) -> JointStateCodec:
    """The encoder of :func:`fin_command_bytes` for one fin (``encode(t_ns, (angle,))``), for a
    node that publishes it every tick."""
    return _codec((name,))


def reference_bytes(
    depth: float, yaw: float, depth_rate: float, yaw_rate: float, t_ns: int
) -> bytes:
    """:func:`reference` serialized (CDR) for a stamp [ns]."""
    return _codec((REF_DEPTH, REF_YAW)).encode(
        t_ns, (float(depth), float(yaw)), (float(depth_rate), float(yaw_rate))
    )


def clock_bytes(t_ns: int) -> bytes:
    """:func:`clock` serialized (CDR) for a stamp [ns] (the bytes of a ``Time`` as well)."""
    return time_bytes(t_ns)


def decode_reference(data: bytes) -> tuple[int, dict[str, tuple[float, float]]]:
    """:func:`parse_reference` of a serialized reference (raw subscription).

    Raises:
        ValueError: Not plain CDR. struct.error: The bytes are too short.
    """
    fast = _codec((REF_DEPTH, REF_YAW)).decode(data)  # the guidance node's own layout
    if fast is not None:
        stamp, (depth, yaw), (depth_rate, yaw_rate), _ = fast
        return stamp, {REF_DEPTH: (depth, depth_rate), REF_YAW: (yaw, yaw_rate)}
    stamp, names, positions, rates = decode_joint_state_rates(data)
    values = {}
    for i, name in enumerate(names):
        if i < len(positions):
            values[name] = (float(positions[i]), float(rates[i]) if i < len(rates) else 0.0)
    return stamp, values


# -- /tf and /tf_static ------------------------------------------------------------------------

DYNAMIC_TRANSFORMS: tuple[tuple[str, str], ...] = ((FRAME_ODOM, FRAME_BASE),)
"""``(parent, child)`` of each vehicle's transform on ``/tf`` every tick: REP-105 ``odom ->
base_link``. The NED twin ``odom_ned -> base_link_fsd`` is the chain through the two static
transforms (a second parent of ``base_link_fsd`` would break the tree: tf2 allows one)."""
STATIC_TRANSFORMS: tuple[tuple[str, str, tuple[float, float, float, float]], ...] = (
    (FRAME_ODOM, FRAME_ODOM_NED, Q_ENU_NED),
    (FRAME_BASE, FRAME_BASE_FSD, Q_FSD_FLU),
)
"""``(parent, child, rotation)`` of each vehicle's fixed transforms on ``/tf_static`` (same
origins): NED in ENU, and forward-starboard-down in forward-left-up (pi about x, its own
inverse)."""
_ORIGIN = (0.0, 0.0, 0.0)


@functools.cache
def _tf_codec(frames: tuple[tuple[str, str], ...]) -> TfMessageCodec:
    return TfMessageCodec(frames)


def tf_frames(prefixes: Sequence[str]) -> tuple[tuple[str, str], ...]:
    """The ``(parent, child)`` pairs of :func:`tf_bytes` for vehicles with these frame
    prefixes, in message order."""
    return tuple((p + a, p + b) for p in prefixes for a, b in DYNAMIC_TRANSFORMS)


def tf_bytes(states: Sequence[Sequence[float]], t_ns: int, prefixes: Sequence[str]) -> bytes:
    """``/tf`` of one tick (``tf2_msgs/TFMessage`` CDR): ``<prefix>odom -> <prefix>base_link``
    (ENU position [m], FLU-in-ENU quaternion) of each vehicle state (NED/FSD 12-state), stamped
    ``t_ns``."""
    poses = [state_to_enu(state)[:2] for state in states]
    return _tf_codec(tf_frames(prefixes)).encode(t_ns, poses)


def tf_static_bytes(prefixes: Sequence[str], t_ns: int = 0) -> bytes:
    """``/tf_static`` (``tf2_msgs/TFMessage`` CDR): each vehicle's :data:`STATIC_TRANSFORMS`
    with its frame prefix, stamped ``t_ns``."""
    frames = tuple((p + a, p + b) for p in prefixes for a, b, _ in STATIC_TRANSFORMS)
    poses = [(_ORIGIN, q) for _ in prefixes for _, _, q in STATIC_TRANSFORMS]
    return _tf_codec(frames).encode(t_ns, poses)
