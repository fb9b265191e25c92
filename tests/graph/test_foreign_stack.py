"""A stack that knows nothing of the lockstep protocol drives the simulator (paced mode).

The README recipe "Run the simulator against your own stack" is ``examples/foreign_stack.yaml``:
the project's simulator, guidance and depth controller with an ordinary rclpy heading controller
(``examples/foreign_heading_controller.py``: a sim-time timer, its own stamps) in a separate
process started from a ``cmd:`` entry of the graph description.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
from graph_helpers import spin_until
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from auv_bag import open_bag
from auv_contract import convert
from auv_contract.interface import FIN_RUDDER, FIN_STATE, RUDDER_CMD, SIM_STATUS
from auv_contract.ros.qos import msg_class, qos_profile
from auv_launch import GraphError, GraphStatus, launch, load_description
from auv_sim_node.ros.node import SimNode

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "foreign_stack.yaml"


def _values(status: Any) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


def test_readme_recipe_foreign_heading_controller_drives_the_dive(ros_domain, tmp_path: Path):
    end = 20.0
    result = launch(EXAMPLE, overrides={"auv_sim.end_time": end}, run_dir=tmp_path, timeout=120)
    assert result.status is GraphStatus.FINISHED, result.message
    with open_bag(tmp_path / "foreign_stack.mcap") as bag:
        counts = {t.name: t.message_count for t in bag.topics}
        ticks = round(end / 0.05)
        assert counts["/fins/state"] == ticks  # every interval integrated
        assert counts["/fins/rudder_cmd"] >= 0.9 * ticks  # the foreign node answered the ticks
        status = [bag.decode(m) for m in bag.messages("/sim/status")][-1]
        assert _values(status)["state"] == "finished"
        odom = [bag.decode(m) for m in bag.messages("/odom_ned")][-1]
    q = odom.pose.pose.orientation
    yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y**2 + q.z**2))
    target = math.remainder(math.radians(720.0) / 300.0 * end, 2 * math.pi)
    assert abs(math.remainder(yaw - target, 2 * math.pi)) < math.radians(3.0)  # it steers


def test_composed_mode_refuses_an_external_command(tmp_path: Path):
    desc = load_description(EXAMPLE)
    with pytest.raises(GraphError, match="heading_controller run an external 'cmd'"):
        launch(desc, mode="composed", run_dir=tmp_path)


class EveryOtherTick(Node):
    """Publishes a rudder command on a wall timer, stamps 0, only now and then: never an answer
    the lockstep handshake would accept, and not one per tick."""

    def __init__(self, **kw: Any) -> None:
        super().__init__("slow_foreign", **kw)
        self.fins: list[Any] = []
        self.status: list[Any] = []
        self._pub = self.create_publisher(
            msg_class(RUDDER_CMD), RUDDER_CMD.name, qos_profile(RUDDER_CMD)
        )
        self.create_subscription(
            msg_class(FIN_STATE), FIN_STATE.name, self.fins.append, qos_profile(FIN_STATE)
        )
        self.create_subscription(
            msg_class(SIM_STATUS), SIM_STATUS.name, self.status.append, qos_profile(SIM_STATUS)
        )
        self.create_timer(0.2, self._send)

    def _send(self) -> None:
        self._pub.publish(convert.fin_command(FIN_RUDDER, 0.05, convert.time_msg(0)))


def test_paced_mode_never_deadlocks_and_counts_holds(ros_context):
    sim = SimNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("time_mode", value="paced"),
            Parameter("wait_stern", value=False),
            Parameter("pace_timeout", value=0.05),
            Parameter("end_time", value=2.0),
            Parameter("min_subscribers", value=0),
            Parameter("rudder_source", value="slow_foreign"),
        ],
    )
    foreign = EveryOtherTick(context=ros_context)
    ex = EventsExecutor(context=ros_context)
    for n in (sim, foreign):
        ex.add_node(n)
    try:
        assert spin_until(ex, lambda: sim.state == "finished", 60.0), sim.state
        spin_until(ex, lambda: False, 0.2)
    finally:
        ex.shutdown()
        for n in (foreign, sim):
            n.destroy_node()
    values = _values(foreign.status[-1])
    assert values["state"] == "finished" and sim.exit_code == 0
    assert int(values["paced_holds"]) > 0  # ticks without a fresh command were held, not faults
    assert len(foreign.fins) == 40
    assert any(abs(m.position[0] - 0.05) < 1e-12 for m in foreign.fins)  # its command applied
