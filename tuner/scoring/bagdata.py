"""A recorded spiral-dive run as arrays: state, references and fins from any rosbag2 MCAP bag.

Odometry may be the marine twin (``odom_ned``: NED world, FSD body) or REP-105 (``odom``: ENU/FLU);
ENU is converted to NED here. References come from our guidance (``guidance/reference``) or, for a
bag recorded elsewhere without them, from a :class:`~guidance_node.profiles.GuidanceConfig`
profile evaluated at the odometry stamps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from auv_bag import BagError, open_bag
from auv_contract.frames import euler_from_quat, quat_mul
from auv_contract.interface import REF_DEPTH, REF_YAW
from guidance_node.profiles import GuidanceConfig, SpiralReference

_S = math.sqrt(0.5)
_Q_NED_ENU = (-_S, -_S, 0.0, 0.0)  # inverse of the ENU<-NED rotation (its own inverse up to sign)
_Q_FLU_FSD = (1.0, 0.0, 0.0, 0.0)


@dataclass
class RunData:
    """One run on the odometry ticks: NED state, references, applied fins."""

    path: Path
    t: np.ndarray
    """Sim time of each odometry message [s], from its header stamp."""
    state: np.ndarray
    """(N, 12): x, y, z, phi, theta, psi (psi unwrapped), u, v, w, p, q, r [m, rad, m/s, rad/s]."""
    depth_ref: np.ndarray
    yaw_ref: np.ndarray
    rudder: np.ndarray
    """Applied rudder [rad] over the interval starting at each tick (NaN where not recorded)."""
    stern: np.ndarray
    truncated: bool
    reference_source: str

    @property
    def speed(self) -> np.ndarray:
        """Speed over ground |(u, v, w)| [m/s]: the odometry's body velocity is relative to the
        ground, so this is the speed through the water only in still water."""
        return np.linalg.norm(self.state[:, 6:9], axis=1)


def _stamp(obj: object) -> int:
    st = obj.header.stamp  # type: ignore[attr-defined]
    return int(st.sec) * 1_000_000_000 + int(st.nanosec)


def _odometry_row(obj: object, frame: str) -> list[float]:
    pose, twist = obj.pose.pose, obj.twist.twist  # type: ignore[attr-defined]
    p, o = pose.position, pose.orientation
    q = (o.x, o.y, o.z, o.w)
    lin, ang = twist.linear, twist.angular
    if frame == "ned":
        pos = (p.x, p.y, p.z)
        vel = (lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
    else:  # ENU/FLU -> NED/FSD
        pos = (p.y, p.x, -p.z)
        q = quat_mul(quat_mul(_Q_NED_ENU, q), _Q_FLU_FSD)
        vel = (lin.x, -lin.y, -lin.z, ang.x, -ang.y, -ang.z)
    return [*pos, *euler_from_quat(q), *vel]


def load_run(
    path: str | Path,
    *,
    odom_topic: str = "/odom_ned",
    frame: str = "ned",
    reference_topic: str | None = "/guidance/reference",
    profile: GuidanceConfig | None = None,
    fins_topic: str | None = "/fins/state",
) -> RunData:
    """Read a run from a bag.

    Args:
        path: Bag file or rosbag2 directory.
        odom_topic: Odometry topic (``nav_msgs/msg/Odometry``).
        frame: ``ned`` (NED/FSD, e.g. ``/odom_ned``) or ``enu`` (REP-105 ENU/FLU).
        reference_topic: Reference topic (``sensor_msgs/msg/JointState`` with names depth, yaw);
            ``None`` or absent from the bag: use ``profile``.
        profile: Reference profile used when the bag has no references (default: the paper's).
        fins_topic: Applied fins (``sensor_msgs/msg/JointState``), optional.

    Raises:
        BagError: missing topic, wrong type, no odometry, bad frame name.
    """
    if frame not in ("ned", "enu"):
        raise BagError(f"frame = {frame!r}: expected 'ned' or 'enu'")
    bag = open_bag(path)
    names = {t.name: t for t in bag.topics}
    info = names.get(odom_topic)
    if info is None:
        raise BagError(f"{path}: no topic {odom_topic!r}; topics: {', '.join(sorted(names))}")
    if info.msg_type != "nav_msgs/msg/Odometry":
        raise BagError(f"{path}: {odom_topic} is {info.msg_type}, expected nav_msgs/msg/Odometry")
    rows: dict[int, list[float]] = {}
    refs: dict[int, tuple[float, float]] = {}
    fins: dict[int, tuple[float, float]] = {}
    use_ref = reference_topic is not None and reference_topic in names
    use_fins = fins_topic is not None and fins_topic in names
    topics = (
        [odom_topic] + ([reference_topic] if use_ref else []) + ([fins_topic] if use_fins else [])
    )
    for msg, obj in bag.decoded(topics):
        stamp = _stamp(obj)
        if msg.topic == odom_topic:
            rows.setdefault(stamp, _odometry_row(obj, frame))
        elif msg.topic == reference_topic:
            values = dict(zip(obj.name, obj.position, strict=False))
            refs.setdefault(stamp, (values.get(REF_DEPTH, math.nan), values.get(REF_YAW, math.nan)))
        else:
            values = dict(zip(obj.name, obj.position, strict=False))
            fins.setdefault(
                stamp, (values.get("rudder", math.nan), values.get("stern_plane", math.nan))
            )
    if not rows:
        raise BagError(f"{path}: {odom_topic} has no messages")
    stamps = sorted(rows)
    t = np.array(stamps, dtype=float) * 1e-9
    state = np.array([rows[s] for s in stamps])
    state[:, 5] = np.unwrap(state[:, 5])
    if use_ref and all(s in refs for s in stamps):
        ref = np.array([refs[s] for s in stamps])
        source = reference_topic or ""
    else:
        guide = SpiralReference(profile or GuidanceConfig())
        ref = np.array([(r.depth, r.yaw) for r in (guide.at(x) for x in t)])
        source = "profile"
    fin = np.array([fins.get(s, (math.nan, math.nan)) for s in stamps])
    return RunData(
        Path(path), t, state, ref[:, 0], ref[:, 1], fin[:, 0], fin[:, 1], bag.truncated, source
    )
