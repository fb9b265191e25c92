"""``/tf``, ``/tf_static`` and ``/diagnostics`` on DDS, as a ROS team's own nodes see them.

The simulator runs as its own process (``python -m auv_sim_node``, namespace ``/remus1``, frame
prefix ``remus1/``); an ordinary rclpy node of the test subscribes to ``/tf`` (every tick:
``remus1/odom -> remus1/base_link``, equal to the odometry's pose), ``/tf_static`` (once, also
for a subscriber that joins after it went out) and ``/diagnostics``. A second run records a bag,
and ``rosbags`` decodes ``/tf`` from the schema the bag carries.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from graph_helpers import RESPONDER_SOURCES, Responder, odom_state, run_nodes_until, spin_until
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosbags.highlevel import AnyReader

from auv_bag.ros.recorder_node import RecorderNode
from auv_contract.frames import Q_ENU_NED, quat_mul
from auv_sim_node.ros.node import SimNode

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
END = 1.0  # [s] of sim time: ticks 0 .. 1.0 s at 20 Hz
TICKS = [k * 50_000_000 for k in range(21)]
LATCHED = QoSProfile(
    depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL
)

try:
    from tf2_msgs.msg import TFMessage
except ImportError:  # the install builds it (scripts/build_interfaces.py); without it: fail
    TFMessage = None


@pytest.fixture(autouse=True)
def _tf2_msgs_installed() -> None:
    assert TFMessage is not None, (
        "tf2_msgs is not installed: run 'python scripts/build_interfaces.py' (scripts/_env.sh "
        "does, once per venv)"
    )


def _ns(stamp: Any) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Listener(Node):
    """A ROS team's node: subscribes to the standard topics and the namespaced odometry."""

    def __init__(self, **kw: Any) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from nav_msgs.msg import Odometry

        super().__init__("team_listener", **kw)
        self.tf: list[Any] = []
        self.static: list[Any] = []
        self.late_static: list[Any] = []
        self.diagnostics: list[Any] = []
        self.odom: dict[int, Any] = {}
        self.create_subscription(TFMessage, "/tf", self.tf.append, 100)
        self.create_subscription(TFMessage, "/tf_static", self.static.append, LATCHED)
        # Depth 100: the simulator (not waiting for commands here) sends its 21 ticks within
        # milliseconds, faster than the executor takes them; a depth-10 reader kept the last 10.
        self.create_subscription(DiagnosticArray, "/diagnostics", self.diagnostics.append, 100)
        self.create_subscription(
            Odometry, "/remus1/odom", lambda m: self.odom.setdefault(_ns(m.header.stamp), m), 100
        )

    def join_late(self) -> None:
        self.create_subscription(TFMessage, "/tf_static", self.late_static.append, LATCHED)


def _pose(t: Any) -> tuple[float, ...]:
    p, q = t.transform.translation, t.transform.rotation
    return (p.x, p.y, p.z, q.x, q.y, q.z, q.w)


def test_an_outside_node_gets_prefixed_tf_every_tick_and_tf_static_once(ros_context):
    sim = subprocess.Popen(
        [
            sys.executable, "-m", "auv_sim_node", "--ros-args", "-r", "__ns:=/remus1",
            "-p", "frame_prefix:=remus1/", "-p", "initial:=cruise", "-p", f"end_time:={END}",
            "-p", "wait_rudder:=false", "-p", "wait_stern:=false", "-p", "min_subscribers:=1",
        ],
        cwd=ROOT, env=os.environ.copy(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    node = Listener(context=ros_context)
    ex = EventsExecutor(context=ros_context)
    ex.add_node(node)
    try:
        finished = lambda: any(  # noqa: E731
            kv.value == "finished" for a in node.diagnostics for s in a.status for kv in s.values
        )
        assert spin_until(ex, lambda: finished() and len(node.odom) == len(TICKS), 30.0)
        node.join_late()
        assert spin_until(ex, lambda: node.late_static, 10.0)
        spin_until(ex, lambda: False, 0.5)  # anything sent twice would be in by now
    finally:
        sim.send_signal(signal.SIGINT)
        _, err = sim.communicate(timeout=30)
        ex.shutdown(timeout_sec=0.1)
        node.destroy_node()
    assert sim.returncode == 0, err[-2000:]
    # /tf_static: once (and once again for the late subscriber, from the durable writer)
    assert len(node.static) == 1 and len(node.late_static) == 1
    static = {(t.header.frame_id, t.child_frame_id): t for t in node.static[0].transforms}
    assert set(static) == {
        ("remus1/odom", "remus1/odom_ned"),
        ("remus1/base_link", "remus1/base_link_fsd"),
    }
    assert _pose(static["remus1/odom", "remus1/odom_ned"]) == (0.0, 0.0, 0.0, *Q_ENU_NED)
    assert _pose(static["remus1/base_link", "remus1/base_link_fsd"]) == (0, 0, 0, 1, 0, 0, 0)
    # /tf: remus1/odom -> remus1/base_link at the ticks, equal to the odometry's pose
    stamps = []
    for msg in node.tf:
        (t,) = msg.transforms
        assert (t.header.frame_id, t.child_frame_id) == ("remus1/odom", "remus1/base_link")
        stamp = _ns(t.header.stamp)
        stamps.append(stamp)
        assert _pose(t) == odom_state(node.odom[stamp])[:7]
    assert stamps == sorted(set(stamps)) and set(stamps) <= set(TICKS)
    assert stamps[-1] == TICKS[-1] and len(stamps) >= len(TICKS) - 2  # discovery may take one
    # /diagnostics: the run status, stamped with sim time
    last = node.diagnostics[-1]
    (status,) = last.status
    assert status.name == "auv_sim" and _ns(last.header.stamp) == TICKS[-1]


def test_the_ned_twin_is_the_chain_through_the_static_transforms():
    """odom_ned -> base_link_fsd = (odom -> odom_ned)^-1 (odom -> base_link) (base_link ->
    base_link_fsd) is the odom_ned odometry's orientation (a tf2 lookup's composition)."""
    from rclpy.serialization import deserialize_message

    from auv_contract import convert
    from auv_contract.cdr import decode_odometry

    state = (3.0, -2.0, 7.5, 0.1, -0.3, 2.2, 1.5, 0.1, 0.05, 0.01, 0.02, 0.03)
    (tf,) = deserialize_message(convert.tf_bytes([state], 0, [""]), TFMessage).transforms
    r = tf.transform.rotation
    q_odom_base = (r.x, r.y, r.z, r.w)
    inv = (-Q_ENU_NED[0], -Q_ENU_NED[1], -Q_ENU_NED[2], Q_ENU_NED[3])
    q = quat_mul(quat_mul(inv, q_odom_base), (1.0, 0.0, 0.0, 0.0))
    _, pose, _ = decode_odometry(convert.odometry_ned_bytes(state, 0))
    expected = pose[3:7]
    sign = 1.0 if q[3] * expected[3] >= 0 else -1.0
    assert max(abs(sign * a - b) for a, b in zip(q, expected, strict=True)) < 1e-12
    # the translation: the NED position is the ENU one through the static rotation
    p = tf.transform.translation
    assert (p.y, p.x, -p.z) == pose[:3]
    assert math.isclose(sum(v * v for v in q), 1.0)


def test_the_bag_holds_tf_and_tf_static_that_rosbags_decodes(ros_context, tmp_path):
    out = tmp_path / "tf.mcap"
    params = {
        "initial": "cruise", "end_time": END, "frame_prefix": "remus1/", "min_subscribers": 4,
        **RESPONDER_SOURCES,
    }  # fmt: skip
    sim = SimNode(
        context=ros_context, parameter_overrides=[Parameter(k, value=v) for k, v in params.items()]
    )
    resp = Responder(context=ros_context)
    rec = RecorderNode(
        context=ros_context, parameter_overrides=[Parameter("output", value=str(out))]
    )
    nodes = [sim, resp, rec]
    assert run_nodes_until(ros_context, nodes, lambda: rec.done)
    with AnyReader([out]) as reader:
        conns = {c.topic: c for c in reader.connections}
        assert conns["/tf"].msgtype == conns["/tf_static"].msgtype == "tf2_msgs/msg/TFMessage"
        decoded: dict[str, list[Any]] = {}
        for conn, _, raw in reader.messages():
            decoded.setdefault(conn.topic, []).append(reader.deserialize(raw, conn.msgtype))
    odom = {_ns(m.header.stamp): m for m in decoded["/odom"]}
    tf = [m.transforms[0] for m in decoded["/tf"]]
    assert [_ns(t.header.stamp) for t in tf] == TICKS == sorted(odom)
    for t in tf:
        assert (t.header.frame_id, t.child_frame_id) == ("remus1/odom", "remus1/base_link")
        assert _pose(t) == odom_state(odom[_ns(t.header.stamp)])[:7]
    (static,) = decoded["/tf_static"]
    assert [t.child_frame_id for t in static.transforms] == [
        "remus1/odom_ned",
        "remus1/base_link_fsd",
    ]
