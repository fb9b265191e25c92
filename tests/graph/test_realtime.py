"""Real-time mode: the simulator free-runs at real_time_factor; guidance and controllers (on
use_sim_time) answer its odometry ticks as in lockstep, and the simulator holds their latest
commands."""

from __future__ import annotations

import pytest
from graph_helpers import spin_until
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from auv_contract.interface import FIN_STATE
from auv_contract.ros.qos import msg_class, qos_profile
from auv_control_node.paramfile import packaged_param_file
from auv_control_node.ros.node import DepthControllerNode, HeadingControllerNode
from auv_sim_node.ros.node import SimNode
from guidance_node.ros.node import GuidanceNode

pytestmark = pytest.mark.graph


class FinLog(Node):
    def __init__(self, **kw):
        super().__init__("fin_log", **kw)
        self.fins: list = []
        self.create_subscription(
            msg_class(FIN_STATE), FIN_STATE.name, self.fins.append, qos_profile(FIN_STATE)
        )


def test_realtime_graph_runs_and_applies_held_commands(ros_context):
    rt = [Parameter("use_sim_time", value=True)]
    files = [
        "--ros-args",
        "--params-file",
        str(packaged_param_file("sifoflc").with_name("sifoflc_cascade.yaml")),
    ]
    sim = SimNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("time_mode", value="realtime"),
            Parameter("real_time_factor", value=10.0),
            Parameter("end_time", value=3.0),
        ],
    )
    heading = HeadingControllerNode(context=ros_context, cli_args=files, parameter_overrides=rt)
    depth = DepthControllerNode(context=ros_context, cli_args=files, parameter_overrides=rt)
    nodes = [
        sim,
        GuidanceNode(context=ros_context, parameter_overrides=rt),
        heading,
        depth,
        FinLog(context=ros_context),
    ]
    ex = EventsExecutor(context=ros_context)
    for n in nodes:
        ex.add_node(n)
    assert spin_until(ex, lambda: sim.state == "finished", 30.0)
    spin_until(ex, lambda: False, 0.1)
    fins = nodes[-1].fins
    assert len(fins) == 60  # 3 s of 0.05 s ticks, every one integrated
    assert heading.commands >= 50 and depth.commands >= 50  # nearly every tick answered
    # the controllers' commands were applied (held between their updates), not centred fins
    assert any(abs(m.position[1]) > 1e-4 for m in fins[len(fins) // 2 :])
    assert sim._fleet.rejected == 0
