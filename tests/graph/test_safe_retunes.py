"""Runtime retunes on real controller nodes in a lockstep graph: a zero-gain and an unstable
retune of the active FOPID are refused with a reason, a retune of its kp and kd is bumpless (the
rudder steps no more than the steady p99 step), and the expert override is logged."""

from __future__ import annotations

import importlib.resources
import math

import numpy as np
import pytest
from graph_helpers import spin_until
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from auv_contract.interface import RUDDER_CMD
from auv_contract.ros.qos import msg_class, qos_profile
from auv_control_node.ros.node import DepthControllerNode, HeadingControllerNode
from auv_sim_node.ros.node import SimNode
from guidance_node.ros.node import GuidanceNode

pytestmark = pytest.mark.graph

T_RETUNE, END, H = 40.0, 45.0, 0.05


def _files() -> list[str]:
    f = importlib.resources.files("auv_control_node") / "params" / "fopid_cascade.yaml"
    return ["--ros-args", "--params-file", str(f)]


class RudderLog(Node):
    def __init__(self, **kw):
        super().__init__("rudder_log", **kw)
        self.rudder: dict[int, float] = {}
        self.create_subscription(
            msg_class(RUDDER_CMD), RUDDER_CMD.name, self._on, qos_profile(RUDDER_CMD)
        )

    def _on(self, msg) -> None:
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        self.rudder.setdefault(stamp, msg.position[0])


def test_unsafe_retunes_are_refused_and_a_safe_one_is_bumpless(ros_context):
    sim = SimNode(context=ros_context, parameter_overrides=[
        Parameter("end_time", value=END), Parameter("min_subscribers", value=3)])  # fmt: skip
    head = HeadingControllerNode(context=ros_context, cli_args=_files())
    depth = DepthControllerNode(context=ros_context, cli_args=_files())
    log = RudderLog(context=ros_context)
    ex = EventsExecutor(context=ros_context)
    for n in (sim, GuidanceNode(context=ros_context), head, depth, log):
        ex.add_node(n)
    assert head.law.active_type == "fopid"
    k = round(T_RETUNE / H)
    assert spin_until(ex, lambda: len(log.rudder) >= k, 300.0)
    zero = head.set_parameters_atomically([Parameter(f"heading.fopid.{g}", value=0.0)
                                           for g in ("kp", "ki", "kd")])  # fmt: skip
    assert not zero.successful and "near-zero gains in heading" in zero.reason
    hot = head.set_parameters([Parameter("heading.fopid.kp", value=300.0)])[0]
    assert not hot.successful and "would be unstable" in hot.reason
    assert head.get_parameter("heading.fopid.kp").value == 5.0  # the old value is kept
    good = head.set_parameters_atomically([Parameter("heading.fopid.kp", value=7.5),
                                           Parameter("heading.fopid.kd", value=1.0)])  # fmt: skip
    assert good.successful, good.reason
    assert spin_until(ex, lambda: sim.state == "finished", 300.0)
    spin_until(ex, lambda: False, 0.1)
    assert head.law.config_of("heading", "fopid").kp == 7.5
    stamps = sorted(log.rudder)
    rudder = np.array([log.rudder[s] for s in stamps])
    applied = next(i for i, s in enumerate(stamps) if s * 1e-9 > T_RETUNE + 1e-6 and i >= k)
    steady = np.abs(np.diff(rudder[round(20.0 / H) : applied - 1]))
    p99 = float(np.percentile(steady, 99))
    steps = np.abs(np.diff(rudder[applied - 3 : applied + 20]))
    deg = np.degrees
    print(f"retune: max step {deg(steps.max()):.5f} deg, steady p99 {deg(p99):.5f} deg, "
          f"rudder {deg(rudder[applied]):.3f} deg")  # fmt: skip
    assert steps.max() <= p99
    assert abs(rudder[applied]) > math.radians(0.5)  # the integral share (about 1.3 deg) is kept


def test_the_expert_override_applies_a_refused_retune_and_logs_it(ros_context, capfd):
    head = HeadingControllerNode(context=ros_context, cli_args=_files())
    refused = head.set_parameters([Parameter("heading.fopid.kp", value=300.0)])[0]
    assert not refused.successful
    both = [Parameter("unsafe_gains", value=True), Parameter("heading.fopid.kp", value=300.0)]
    expert = head.set_parameters_atomically(both)
    assert expert.successful
    assert head.get_parameter("heading.fopid.kp").value == 300.0
    err = capfd.readouterr().err
    assert "unsafe_gains override, applied anyway" in err and "would be unstable" in err
