"""The defaults a ROS team meets first: a timer-driven controller against the default lockstep,
the run status on ``/diagnostics``, and a declared foreign topic recorded from the first tick.

* A controller on a ``use_sim_time`` timer never runs in lockstep (sim time stays at 0 until it
  answers): the tick-0 fault names the setting that fixes it, ``time_mode:=paced``, and the
  fault reaches ``/diagnostics`` as an ERROR.
* A topic the recorder is told to record, outside the contract, whose publisher is up when the
  run is about to start: the run waits for the recorder to subscribe it, so the bag holds it
  from tick 0 (it used to lose the ticks before the recorder's discovery poll found it).
"""

from __future__ import annotations

from typing import Any

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from graph_helpers import RESPONDER_SOURCES, Responder, run_nodes_until, spin_until
from nav_msgs.msg import Odometry
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import JointState, Range

from auv_bag.ros.recorder_node import RecorderNode
from auv_sim_node.ros.node import SimNode

pytestmark = pytest.mark.graph

TICKS = [k * 50_000_000 for k in range(41)]  # 0 .. 2.0 s


def _p(**values: object) -> list[Parameter]:
    return [Parameter(k, value=v) for k, v in values.items()]


class TimerController(Node):
    """A team's controller as rclpy tutorials write it: a use_sim_time timer publishes the fins
    (whatever the odometry says), and it listens to /diagnostics."""

    def __init__(self, **kw: Any) -> None:
        super().__init__("team_controller", parameter_overrides=_p(use_sim_time=True), **kw)
        self.diagnostics: list[Any] = []
        self.sent = 0
        self._rudder = self.create_publisher(JointState, "fins/rudder_cmd", 10)
        self._stern = self.create_publisher(JointState, "fins/stern_cmd", 10)
        self.create_subscription(Odometry, "odom_ned", lambda _: None, 10)
        self.create_subscription(DiagnosticArray, "/diagnostics", self.diagnostics.append, 10)
        self.create_timer(0.05, self._tick)

    def _tick(self) -> None:
        for pub, joint in ((self._rudder, "rudder"), (self._stern, "stern_plane")):
            msg = JointState(name=[joint], position=[0.0])
            msg.header.stamp = self.get_clock().now().to_msg()
            pub.publish(msg)
        self.sent += 1


@pytest.fixture(scope="module")
def timer_run() -> dict[str, Any]:
    """A lockstep simulator (the default) against :class:`TimerController`, to its fault."""
    import rclpy
    from conftest import next_domain_id
    from rclpy.context import Context

    ctx = Context()
    rclpy.init(context=ctx, domain_id=next_domain_id(), signal_handler_options=None)
    try:
        params = _p(rudder_source="team_controller", stern_source="team_controller",
                    command_timeout=1.0, min_subscribers=1)  # fmt: skip
        sim = SimNode(context=ctx, parameter_overrides=params)
        team = TimerController(context=ctx)
        ex = EventsExecutor(context=ctx)
        for n in (sim, team):
            ex.add_node(n)
        assert spin_until(ex, lambda: sim.state == "fault", 30.0), sim.state
        spin_until(ex, lambda: any(_errors(team.diagnostics)), 5.0)
        result = {"sim_state": sim.state, "tick": sim._lock.tick, "sent": team.sent,
                  "diagnostics": list(team.diagnostics)}  # fmt: skip
        ex.shutdown(timeout_sec=0.1)
        team.destroy_node()
        sim.destroy_node()
        return result
    finally:
        rclpy.try_shutdown(context=ctx)


def _errors(arrays: list[Any]) -> list[Any]:
    return [s for a in arrays for s in a.status if s.level == DiagnosticStatus.ERROR]


def test_a_timer_controller_against_lockstep_faults_naming_time_mode_paced(timer_run):
    assert timer_run["tick"] == 0 and timer_run["sent"] == 0  # sim time never left 0
    (fault,) = {s.message for s in _errors(timer_run["diagnostics"])}
    assert fault.startswith("timeout: no rudder command from team_controller, stern command")
    assert "for tick 0 (t = 0.000 s)" in fault
    assert "never answered tick 0" in fault and "use_sim_time timer" in fault
    assert "time_mode:=paced" in fault


def test_the_run_status_goes_out_on_diagnostics(timer_run):
    arrays = timer_run["diagnostics"]
    assert arrays and all(len(a.status) == 1 for a in arrays)
    states = [{kv.key: kv.value for kv in a.status[0].values}["state"] for a in arrays]
    assert states[-1] == "fault" and "running" in states
    assert {a.status[0].name for a in arrays} == {"auv_sim"}
    assert all(a.header.stamp.sec == a.header.stamp.nanosec == 0 for a in arrays)  # sim time 0
    assert arrays[states.index("running")].status[0].level == DiagnosticStatus.OK


class TickSensor(Node):
    """A foreign sensor synchronized to the ticks: a Range stamped with each odometry tick."""

    def __init__(self, **kw: Any) -> None:
        super().__init__("tick_sensor", **kw)
        self._pub = self.create_publisher(Range, "sonar/range", 100)
        self.create_subscription(Odometry, "odom_ned", self._on_odom, 100)

    def _on_odom(self, odom: Any) -> None:
        msg = Range(range=float(odom.pose.pose.position.z))
        msg.header.stamp = odom.header.stamp
        self._pub.publish(msg)


def test_a_declared_foreign_topic_is_recorded_from_the_first_tick(ros_context, tmp_path):
    out = tmp_path / "run.mcap"
    sim = SimNode(
        context=ros_context,
        parameter_overrides=_p(initial="cruise", end_time=2.0, min_subscribers=4,
                               **RESPONDER_SOURCES),
    )  # fmt: skip
    rec = RecorderNode(
        context=ros_context,
        parameter_overrides=_p(output=str(out), topics=["odom_ned", "/clock", "sonar/range"]),
    )
    nodes = [sim, Responder(context=ros_context), rec, TickSensor(context=ros_context)]
    assert run_nodes_until(ros_context, nodes, lambda: rec.done)
    stamps: dict[str, list[int]] = {}
    with AnyReader([out]) as reader:
        for conn, t, _ in reader.messages():
            stamps.setdefault(conn.topic, []).append(t)
    assert stamps["/odom_ned"] == TICKS
    assert stamps["/sonar/range"] == TICKS  # tick 0 on: nothing lost to discovery
