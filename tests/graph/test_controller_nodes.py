"""Controller nodes in a real lockstep graph: one command per tick, retune, bumpless swap."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from graph_helpers import spin_until
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from auv_contract.interface import ODOM_NED, REFERENCE, RUDDER_CMD, STERN_CMD
from auv_contract.ros.qos import msg_class, qos_profile
from auv_control_node.paramfile import packaged_param_file
from auv_control_node.ros.node import DepthControllerNode, HeadingControllerNode
from auv_control_node.sifoflc import Sifoflc, SifoflcConfig
from auv_sim_node.ros.node import SimNode
from guidance_node.ros.node import GuidanceNode

pytestmark = pytest.mark.graph


class CommandLog(Node):
    """Records every fin command, and the depth and depth reference of every tick."""

    def __init__(self, **kw):
        super().__init__("command_log", **kw)
        self.rudder: list = []
        self.stern: list = []
        self.depth: dict[int, float] = {}
        self.depth_ref: dict[int, float] = {}
        for topic, store in ((RUDDER_CMD, self.rudder), (STERN_CMD, self.stern)):
            self.create_subscription(msg_class(topic), topic.name, store.append, qos_profile(topic))
        self.create_subscription(
            msg_class(ODOM_NED),
            ODOM_NED.name,
            lambda m: self.depth.setdefault(_ns(m), m.pose.pose.position.z),
            qos_profile(ODOM_NED),
        )
        self.create_subscription(
            msg_class(REFERENCE),
            REFERENCE.name,
            lambda m: self.depth_ref.setdefault(_ns(m), m.position[0]),
            qos_profile(REFERENCE),
        )


def _ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def _graph(ctx, end_time, ctrl_type="sifoflc", *, also=(), **ctrl):
    p = [Parameter(k, value=v) for k, v in ctrl.items()]
    files = ["--ros-args"]
    for t in (*also, ctrl_type):  # the last file sets controller_type
        files += ["--params-file", str(packaged_param_file(t))]
    sim = SimNode(
        context=ctx,
        parameter_overrides=[
            Parameter("end_time", value=end_time),
            Parameter("min_subscribers", value=3),
        ],
    )
    nodes = [
        sim,
        GuidanceNode(context=ctx),
        HeadingControllerNode(context=ctx, cli_args=files, parameter_overrides=p),
        DepthControllerNode(context=ctx, cli_args=files, parameter_overrides=p),
        CommandLog(context=ctx),
    ]
    ex = EventsExecutor(context=ctx)
    for n in nodes:
        ex.add_node(n)
    return sim, nodes, ex


def test_one_command_per_tick_in_lockstep(ros_context):
    sim, (_, _, head, depth, log), ex = _graph(ros_context, 2.0)
    assert spin_until(ex, lambda: sim.state == "finished", 30.0)
    spin_until(ex, lambda: False, 0.1)
    stamps = [k * 50_000_000 for k in range(41)]  # the final tick (t = 2 s) is answered too
    assert [_ns(m) for m in log.rudder] == stamps
    assert [_ns(m) for m in log.stern] == stamps
    assert head.commands == depth.commands == 41
    assert all(math.isfinite(m.position[0]) for m in log.rudder + log.stern)


def test_slower_controller_answers_every_other_tick(ros_context):
    sim = SimNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("end_time", value=1.0),
            Parameter("stern_period", value=0.1),
            Parameter("min_subscribers", value=3),
        ],
    )
    files = ["--ros-args", "--params-file", str(packaged_param_file("sifoflc"))]
    nodes = [
        sim,
        GuidanceNode(context=ros_context),
        HeadingControllerNode(context=ros_context, cli_args=files),
        DepthControllerNode(
            context=ros_context,
            cli_args=files,
            parameter_overrides=[Parameter("control_period", value=0.1)],
        ),
        CommandLog(context=ros_context),
    ]
    ex = EventsExecutor(context=ros_context)
    for n in nodes:
        ex.add_node(n)
    assert spin_until(ex, lambda: sim.state == "finished", 30.0)
    spin_until(ex, lambda: False, 0.1)
    log = nodes[-1]
    assert [_ns(m) for m in log.stern] == [k * 100_000_000 for k in range(11)]
    assert len(log.rudder) == 21


def test_retune_mid_run_applies_at_a_tick_boundary(ros_context):
    sim, (_, _, head, _, log), ex = _graph(ros_context, 3.0)
    assert spin_until(ex, lambda: len(log.rudder) >= 20, 30.0)
    result = head.set_parameters([Parameter("heading.sifoflc.r", value=5.0)])[0]
    assert result.successful
    assert spin_until(ex, lambda: sim.state == "finished", 30.0)
    spin_until(ex, lambda: False, 0.1)
    assert head.law.config_of("heading", "sifoflc").r == 5.0
    # r = 131 saturates the rudder at start-up; after the retune |u| <= 5 * max|u0| = 5 rad is
    # still above the limit, so check the retune took effect through the law's config, and that
    # the command stream stayed one per tick without a gap.
    assert [_ns(m) for m in log.rudder] == [k * 50_000_000 for k in range(61)]


def test_invalid_parameter_rejected_old_value_kept(ros_context):
    _, (_, _, head, depth, _), _ = _graph(ros_context, 1.0)
    bad = head.set_parameters([Parameter("heading.sifoflc.alpha", value=5.0)])[0]
    assert not bad.successful and "alpha" in bad.reason
    assert head.get_parameter("heading.sifoflc.alpha").value == pytest.approx(1.08)
    unknown = depth.set_parameters([Parameter("controller_type", value="pid")])[0]
    assert not unknown.successful
    assert "pid" in unknown.reason and "sifoflc" in unknown.reason
    ro = depth.set_parameters([Parameter("control_period", value=0.1)])[0]
    assert not ro.successful  # read-only while running


def test_hard_swap_mid_run_uses_the_shadow_history(ros_context):
    """Swap FOPID -> SIFOFLC mid-run with the transfer off (swap_blend_time = 0, shadow mode).
    The first SIFOFLC command equals what a SIFOFLC fed the whole error history commands (it ran
    in shadow), not a cold start's kick. The bumpless transfer: tests/graph/test_swaps.py."""
    gentle = {
        "depth.sifoflc.r": -0.05,
        "depth.fopid.kp": -0.02,
        "depth.fopid.kd": -0.02,
        "swap_blend_time": 0.0,
        "unsafe_gains": True,  # the direct structure is unstable: the gain check would refuse it
    }
    sim, (_, _, _, depth, log), ex = _graph(
        ros_context, 4.0, ctrl_type="sifoflc", also=("fopid",), controller_type="fopid", **gentle
    )
    assert spin_until(ex, lambda: len(log.stern) >= 40, 30.0)
    assert depth.set_parameters([Parameter("controller_type", value="sifoflc")])[0].successful
    assert spin_until(ex, lambda: sim.state == "finished", 30.0)
    spin_until(ex, lambda: False, 0.1)
    assert depth.law.active_type == "sifoflc"
    stamps = [_ns(m) for m in log.stern]
    assert stamps == [k * 50_000_000 for k in range(81)]
    cfg = SifoflcConfig(alpha=1.21, r=-0.05)
    warm, cold = Sifoflc(cfg, 0.05), Sifoflc(cfg, 0.05)
    replay = [-warm.step(log.depth_ref[t] - log.depth[t]) for t in stamps]  # stern = -u (direct)
    sent = [m.position[0] for m in log.stern]
    swap = next(
        k
        for k in range(40, 81)
        if sent[k] == pytest.approx(replay[k], abs=1e-12)
        and sent[k + 1] == pytest.approx(replay[k + 1], abs=1e-12)
    )
    assert all(
        s == pytest.approx(r, abs=1e-12) for s, r in zip(sent[swap:], replay[swap:], strict=True)
    )
    assert all(
        s != pytest.approx(r, abs=1e-9) for s, r in zip(sent[1:swap], replay[1:swap], strict=True)
    )
    e_swap = log.depth_ref[stamps[swap]] - log.depth[stamps[swap]]
    kick = -cold.step(e_swap)  # what a cold-started SIFOFLC would command at the swap tick
    jump, kick_jump = abs(sent[swap] - sent[swap - 1]), abs(kick - sent[swap - 1])
    print(f"swap tick {swap}: jump {jump:.3e} rad, cold-start jump {kick_jump:.3e} rad")
    assert jump < 0.2 * kick_jump


def test_unknown_controller_type_is_a_clear_error(ros_context):
    from auv_contract.errors import ConfigError

    with pytest.raises(ConfigError, match="controller_type = 'lqr' is not one of"):
        HeadingControllerNode(
            context=ros_context, parameter_overrides=[Parameter("controller_type", value="lqr")]
        )


@pytest.mark.parametrize("mode", ["process", "composed"])
def test_a_control_period_that_misses_ticks_is_refused_at_the_first_tick(tmp_path, mode):
    from auv_launch import GraphStatus, launch

    graph = Path(__file__).resolve().parents[2] / "auv_launch" / "graphs" / "spiral_dive.yaml"
    result = launch(graph, mode=mode, without=["recorder"], timeout=60.0, run_dir=tmp_path,
                    overrides={"auv_sim.end_time": 5.0, "auv_sim.min_subscribers": 3,
                               "auv_sim.wait_recorder": False,  # no recorder in this graph
                               "heading_controller.control_period": 0.07})  # fmt: skip
    assert result.status is GraphStatus.NODE_DIED, result.message  # not the sim's timeout fault
    assert result.failed_node == "heading_controller"
    assert result.node_exit_codes()["heading_controller"] == 2
    if mode == "process":  # the node's own line (composed mode: in its log)
        (line,) = result.cause()
        expected = "error: control_period = 0.07 s is not a whole multiple of the simulator's tick"
        assert f"{expected} (0.05 s, from the odometry stamps)" in line, line
