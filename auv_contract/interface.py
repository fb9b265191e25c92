"""The graph's contract: topic names, message types, QoS, frames, units and sign conventions.

This is the one place where these facts live (stdlib only, imported by every package). The README's
topic table is generated from :data:`TOPICS` and a test checks that the two agree.

Conventions
-----------
* Units are SI (REP-103): metres, seconds, radians, m/s, rad/s.
* Primary odometry follows REP-103/105: world frame ``odom`` is ENU (x east, y north, z up), body
  frame ``base_link`` is FLU (x forward, y left, z up).
* The marine twin follows the REP-156 draft: ``odom_ned`` (x north, y east, z down) and
  ``base_link_fsd`` (x forward, y starboard, z down). The vehicle model itself is written in NED/FSD
  (Prestero 2001), so ``odom_ned`` carries the model's state without conversion.
* Yaw in NED is the compass heading psi (0 = north, positive turning to starboard); in ENU the
  yaw is pi/2 - psi. Depth is the NED z coordinate, positive down.
* Fin angles follow Prestero (2001): a positive stern-plane angle (trailing edge down) pitches the
  nose DOWN; a positive rudder angle (trailing edge to port) yaws the nose to PORT (NED yaw rate
  r < 0). Both are limited to +-13.8 deg (the paper's value) by the simulator.
* Lockstep: every message of tick k carries the same ``header.stamp`` (the sim time of tick k). A
  command answers tick k by carrying tick k's stamp.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

FRAME_ODOM = "odom"
"""REP-105 world frame, ENU."""
FRAME_BASE = "base_link"
"""REP-105 body frame, FLU."""
FRAME_ODOM_NED = "odom_ned"
"""REP-156 (draft) world frame, NED; same origin as ``odom``."""
FRAME_BASE_FSD = "base_link_fsd"
"""REP-156 (draft) body frame, forward-starboard-down; same origin as ``base_link`` (the CB)."""

FIN_RUDDER = "rudder"
"""Joint name of the rudder pair in fin command and state messages."""
FIN_STERN = "stern_plane"
"""Joint name of the stern-plane pair in fin command and state messages."""

REF_DEPTH = "depth"
"""Joint name of the depth reference [m, positive down] in the reference message."""
REF_YAW = "yaw"
"""Joint name of the NED yaw reference [rad, unwrapped: 4*pi is two full turns]."""

FIN_LIMIT_DEFAULT = math.radians(13.8)
"""Fin saturation of the paper (Sect. 4: 13.8 deg, 'in accordance with Prestero') [rad]."""


@dataclass(frozen=True)
class Qos:
    """A QoS profile as plain data (the recorder writes it into ``offered_qos_profiles``)."""

    reliability: str = "reliable"  # reliable | best_effort
    durability: str = "volatile"  # volatile | transient_local
    depth: int = 10  # keep_last depth


RELIABLE = Qos()
LATCHED = Qos(durability="transient_local", depth=1)
CLOCK_QOS = Qos(reliability="best_effort", depth=1)


@dataclass(frozen=True)
class Topic:
    """One topic of the graph."""

    name: str
    """Name relative to the node namespace (``/clock`` is absolute)."""
    msg_type: str
    """ROS 2 interface name, e.g. ``nav_msgs/msg/Odometry``."""
    qos: Qos
    publisher: str
    """Which node publishes it."""
    doc: str
    """Meaning, frames, units and sign convention."""

    def __hash__(self) -> int:
        # Nodes key their publishers by topic and look them up every tick: the name alone
        # (equal topics have equal names), not the generated hash of all five fields.
        return hash(self.name)


ODOM = Topic(
    "odom",
    "nav_msgs/msg/Odometry",
    RELIABLE,
    "auv_sim",
    "REP-105 odometry: pose of base_link (FLU) in odom (ENU) [m, quaternion]; twist in base_link "
    "[m/s, rad/s]. One message per tick. Ground truth (the measured state while the simulator's "
    "sensor model is on, see odom/truth): covariances diagonal odom_variance "
    "(default 1e-9); frame ids after the simulator's frame_prefix.",
)
ODOM_NED = Topic(
    "odom_ned",
    "nav_msgs/msg/Odometry",
    RELIABLE,
    "auv_sim",
    "Marine twin (REP-156 draft): pose of base_link_fsd in odom_ned (NED) [m, quaternion]; twist "
    "(u, v, w, p, q, r) in base_link_fsd [m/s, rad/s]; position.z is depth, positive down. "
    "Covariances and frame prefix as odom.",
)
ODOM_TRUTH = Topic(
    "odom/truth",
    "nav_msgs/msg/Odometry",
    RELIABLE,
    "auv_sim",
    "The true state as odom (same frames, stamps and covariances) while the simulator's sensor "
    "model is on (a sensors.* option other than the seed non-zero: odom and odom_ned then carry "
    "the measured state); nothing is published on it otherwise (odom is the truth then). Scoring "
    "reads the truth when a bag has it.",
)
ODOM_NED_TRUTH = Topic(
    "odom_ned/truth",
    "nav_msgs/msg/Odometry",
    RELIABLE,
    "auv_sim",
    "The true state as odom_ned, published as odom/truth (only while the sensor model is on).",
)
FIN_STATE = Topic(
    "fins/state",
    "sensor_msgs/msg/JointState",
    RELIABLE,
    "auv_sim",
    "Fin angles actually applied during the tick that starts at the stamp (after NaN rejection, "
    "saturation and optional fin dynamics): names [rudder, stern_plane], position [rad]. "
    "After a fault, one last message with the centred fins, stamped at the faulted tick.",
)
RUDDER_CMD = Topic(
    "fins/rudder_cmd",
    "sensor_msgs/msg/JointState",
    RELIABLE,
    "heading controller",
    "Rudder command: name [rudder], position [rad]; positive = trailing edge to port (nose to "
    "port). header.stamp = stamp of the odometry tick it answers.",
)
STERN_CMD = Topic(
    "fins/stern_cmd",
    "sensor_msgs/msg/JointState",
    RELIABLE,
    "depth controller",
    "Stern-plane command: name [stern_plane], position [rad]; positive = trailing edge down (nose "
    "down). header.stamp = stamp of the odometry tick it answers.",
)
REFERENCE = Topic(
    "guidance/reference",
    "sensor_msgs/msg/JointState",
    RELIABLE,
    "guidance",
    "References: names [depth, yaw]; position [m positive down, rad NED yaw unwrapped]; velocity "
    "[m/s, rad/s] feed-forward rates.",
)
SIM_STATUS = Topic(
    "sim/status",
    "diagnostic_msgs/msg/DiagnosticStatus",
    LATCHED,
    "auv_sim",
    "Run status: level OK while running/finished, ERROR on a fault (message says which: a "
    "command timeout, another node publishing on a command topic, a second publisher under the "
    "source's name, a non-finite state). Values: state, tick, t [s], tick_period [s], end_time "
    "[s] (0: none; the recorder's clock follows these ticks); command counts rejected "
    "(NaN/inf, held), saturated, timeouts, "
    "paced_holds, stale (older than the tick; realtime: than command_max_age ticks), future "
    "(after the tick; protocol_errors: the lockstep share), rejected_foreign (arrived while the "
    "topic had a publisher other than rudder_source/stern_source; in a composed graph: a command "
    "from another node on the bus), foreign_publishers (composed graph: publishers outside the "
    "graph on a command topic whose source is on the bus, ignored unread; a gauge), "
    "foreign_publishers_seen (how many such publishers appeared in the run, a count that "
    "survives their leaving), malformed_empty, "
    "malformed_joint (fin's joint not named), malformed_length (position not as long as name), "
    "malformed_cdr.",
)
CLOCK = Topic(
    "/clock",
    "rosgraph_msgs/msg/Clock",
    CLOCK_QOS,
    "auv_sim",
    "Sim time for use_sim_time nodes; one message per tick, equal to the tick's stamp.",
)

TF = Topic(
    "/tf",
    "tf2_msgs/msg/TFMessage",
    Qos(depth=100),
    "auv_sim",
    "tf2 (REP-105): per tick, odom -> base_link of each vehicle (the odom pose: ENU position [m], "
    "FLU-in-ENU quaternion), stamped at the tick, frame ids after the frame prefix. The NED twin "
    "odom_ned -> base_link_fsd is the chain through /tf_static. QoS as tf2_ros's broadcaster. "
    "Needs the tf2_msgs package (a pip install builds it: scripts/build_interfaces.py).",
)
TF_STATIC = Topic(
    "/tf_static",
    "tf2_msgs/msg/TFMessage",
    LATCHED,
    "auv_sim",
    "tf2 fixed frames, once at the first tick (transient local: late joiners get it too): "
    "odom -> odom_ned (NED in ENU) and base_link -> base_link_fsd (FSD in FLU, pi about x) of each "
    "vehicle, zero translation, frame prefix as /tf.",
)
DIAGNOSTICS = Topic(
    "/diagnostics",
    "diagnostic_msgs/msg/DiagnosticArray",
    RELIABLE,
    "auv_sim",
    "The run status of sim/status as ROS diagnostics tools read it: one DiagnosticStatus "
    "(name = the simulator's node name) in a DiagnosticArray stamped with the sim time of the "
    "status, sent with every sim/status message.",
)

RECORDER_ACK = Topic(
    "recorder/ack",
    "builtin_interfaces/msg/Time",
    RELIABLE,
    "recorder",
    "Lockstep acknowledgement: the stamp of the last tick whose odometry, /clock and fin state "
    "the recorder has written to its bag. A simulator with wait_recorder publishes tick k+1 only "
    "after the ack of tick k. Not recorded (not in TOPICS).",
)
"""The recorder's part of the lockstep handshake (see ``auv_bag.ros.recorder_node``)."""

TOPICS: tuple[Topic, ...] = (
    ODOM,
    ODOM_NED,
    ODOM_TRUTH,
    ODOM_NED_TRUTH,
    FIN_STATE,
    RUDDER_CMD,
    STERN_CMD,
    REFERENCE,
    SIM_STATUS,
    CLOCK,
    TF,
    TF_STATIC,
    DIAGNOSTICS,
)
"""Every topic of the spiral-dive graph, in README order."""


def stamp_to_ns(sec: int, nanosec: int) -> int:
    """A ``builtin_interfaces/Time`` as integer nanoseconds."""
    return sec * 1_000_000_000 + nanosec


def ns_to_stamp(ns: int) -> tuple[int, int]:
    """Integer nanoseconds as ``(sec, nanosec)`` of a ``builtin_interfaces/Time``."""
    return divmod(ns, 1_000_000_000)


def topic_table_markdown() -> str:
    """The README's topic table, rendered from :data:`TOPICS` (a test keeps the two equal)."""
    rows = [
        "| topic | type | QoS | publisher | meaning, frames, units |",
        "|---|---|---|---|---|",
    ]
    for t in TOPICS:
        qos = f"{t.qos.reliability}, {t.qos.durability}, depth {t.qos.depth}"
        rows.append(f"| `{t.name}` | `{t.msg_type}` | {qos} | {t.publisher} | {t.doc} |")
    return "\n".join(rows)
