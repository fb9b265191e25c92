"""Controller swaps on real controller nodes in a lockstep graph: bumpless mid-dive, refusals.

The heading and depth controller nodes get the three shipped cascade files (``--params-file``
three times, SIFOFLC's last so it starts active) and swap ``controller_type`` through
``set_parameters`` mid-dive along sifoflc -> fopid -> ts_flc -> sifoflc -> ts_flc -> fopid ->
sifoflc, every ordered pair once, 15 s apart. Bounds as in ``tests/control/test_swap_missions.py``
(the pure tick loop of the same graph): <= 1 deg of fin change at the swap tick and per tick in
the 10 s after, no fin at the limit, pitch within 6 deg.
"""

from __future__ import annotations

import importlib.resources
import itertools
import math

import pytest
from graph_helpers import spin_until
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from auv_contract.frames import euler_from_quat
from auv_contract.interface import FIN_LIMIT_DEFAULT, ODOM_NED, RUDDER_CMD, STERN_CMD
from auv_contract.ros.qos import msg_class, qos_profile
from auv_control_node.registry import CONTROLLER_TYPES
from auv_control_node.ros.node import DepthControllerNode, HeadingControllerNode
from auv_sim_node.ros.node import SimNode
from guidance_node.ros.node import GuidanceNode

pytestmark = pytest.mark.graph

TOUR = ("sifoflc", "fopid", "ts_flc", "sifoflc", "ts_flc", "fopid", "sifoflc")
"""Every ordered pair of the three types once (an Euler circuit of the complete digraph)."""
FIRST_SWAP, SPACING, WINDOW, H = 60.0, 15.0, 10.0, 0.05


def _ns(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


class FinLog(Node):
    """Fin commands and the pitch of every tick, by stamp."""

    def __init__(self, **kw):
        super().__init__("fin_log", **kw)
        self.fins: dict[str, dict[int, float]] = {"rudder": {}, "stern": {}}
        self.pitch: dict[int, float] = {}
        for topic, store in ((RUDDER_CMD, self.fins["rudder"]), (STERN_CMD, self.fins["stern"])):
            self.create_subscription(
                msg_class(topic),
                topic.name,
                lambda m, s=store: s.setdefault(_ns(m), m.position[0]),
                qos_profile(topic),
            )
        self.create_subscription(
            msg_class(ODOM_NED), ODOM_NED.name, self._on_odom, qos_profile(ODOM_NED)
        )

    def _on_odom(self, msg) -> None:
        q = msg.pose.pose.orientation
        self.pitch.setdefault(_ns(msg), euler_from_quat((q.x, q.y, q.z, q.w))[1])


def _file(name: str) -> str:
    return str(importlib.resources.files("auv_control_node") / "params" / f"{name}.yaml")


def _cascade_files(first: str) -> list[str]:
    order = [t for t in CONTROLLER_TYPES if t != first] + [first]
    args = ["--ros-args"]
    for t in order:
        args += ["--params-file", _file(f"{t}_cascade")]
    return args


def test_every_swap_mid_dive_is_bumpless_on_real_nodes(ros_context):
    end = FIRST_SWAP + SPACING * (len(TOUR) - 1)
    sim = SimNode(
        context=ros_context,
        parameter_overrides=[
            Parameter("end_time", value=end),
            Parameter("min_subscribers", value=4),
        ],
    )
    files = _cascade_files(TOUR[0])
    head = HeadingControllerNode(context=ros_context, cli_args=files)
    depth = DepthControllerNode(context=ros_context, cli_args=files)
    log = FinLog(context=ros_context)
    ex = EventsExecutor(context=ros_context)
    for n in (sim, GuidanceNode(context=ros_context), head, depth, log):
        ex.add_node(n)
    assert depth.law.stages == ("cascade_depth", "cascade_pitch")
    for i, target in enumerate(TOUR[1:]):
        k_swap = round((FIRST_SWAP + SPACING * i) / H)
        assert spin_until(ex, lambda k=k_swap: len(log.fins["stern"]) >= k, 300.0)
        for node in (head, depth):
            result = node.set_parameters([Parameter("controller_type", value=target)])[0]
            assert result.successful, result.reason
    assert spin_until(ex, lambda: sim.state == "finished", 300.0)
    spin_until(ex, lambda: False, 0.1)
    period = round(H * 1e9)
    for node, name in ((head, "rudder"), (depth, "stern")):
        assert [(a, b) for _, a, b in node.swaps] == list(itertools.pairwise(TOUR))
        fin = log.fins[name]
        for stamp, a, b in node.swaps:
            window = [stamp + j * period for j in range(-1, round(WINDOW / H))]
            values = [fin[s] for s in window]
            steps = [abs(y - x) for x, y in itertools.pairwise(values)]
            assert steps[0] <= math.radians(1.0), (a, b, name)  # the swap tick
            assert max(steps) <= math.radians(1.0), (a, b, name)
            assert max(abs(v) for v in values) < FIN_LIMIT_DEFAULT - 1e-6, (a, b, name)
            assert max(abs(log.pitch[s]) for s in window) < math.radians(6.0), (a, b)
            print(
                f"{a}->{b} {name}: swap tick {math.degrees(steps[0]):.4f} deg, max step "
                f"{math.degrees(max(steps)):.4f} deg, max |fin| "
                f"{math.degrees(max(abs(v) for v in values)):.3f} deg"
            )


def test_swap_to_a_type_never_loaded_is_refused_with_how_to_load_it(ros_context):
    files = ["--ros-args", "--params-file", _file("sifoflc_cascade")]
    depth = DepthControllerNode(context=ros_context, cli_args=files)
    head = HeadingControllerNode(context=ros_context, cli_args=files)
    for node, stages in ((depth, ("cascade_depth", "cascade_pitch")), (head, ("heading",))):
        for t in ("fopid", "ts_flc"):
            result = node.set_parameters([Parameter("controller_type", value=t)])[0]
            assert not result.successful
            assert f"controller_type = '{t}' refused" in result.reason
            assert all(f"{stage}.{t}." in result.reason for stage in stages)
            assert f"--params-file auv_control_node/params/{t}_cascade.yaml" in result.reason
            assert node.get_parameter("controller_type").value == "sifoflc"
    one_each = depth.set_parameters(  # one field per stage is not a set of gains
        [
            Parameter("cascade_depth.fopid.kp", value=-1.5),
            Parameter("cascade_pitch.fopid.kp", value=-0.6),
            Parameter("cascade_pitch.fopid.kd", value=-1.4),  # without it: unstable (safety)
            Parameter("cascade_pitch.fopid.mu", value=1.4),
            Parameter("controller_type", value="fopid"),
        ]
    )
    assert all(r.successful for r in one_each[:-1]) and not one_each[-1].successful
    assert "cascade_depth.fopid.{ki, kd, lam, mu}" in one_each[-1].reason
    gains = {"cascade_depth": (-0.1, 0.0, 1.0, 1.0), "cascade_pitch": (0.0, -1.4, 1.0, 1.4)}
    rest = [
        Parameter(f"{stage}.fopid.{name}", value=value)
        for stage, values in gains.items()
        for name, value in zip(("ki", "kd", "lam", "mu"), values, strict=True)
    ]
    atomic = depth.set_parameters_atomically([*rest, Parameter("controller_type", value="fopid")])
    assert atomic.successful  # the set that gives the last gains may carry the swap
    assert depth.get_parameter("controller_type").value == "fopid"
    back = depth.set_parameters([Parameter("controller_type", value="sifoflc")])[0]
    assert back.successful  # loaded from the file


def test_a_node_given_every_file_accepts_every_type(ros_context):
    depth = DepthControllerNode(context=ros_context, cli_args=_cascade_files("ts_flc"))
    assert depth.law.active_type == "ts_flc"  # the last file sets controller_type
    for t in ("fopid", "sifoflc", "ts_flc"):
        assert depth.set_parameters([Parameter("controller_type", value=t)])[0].successful
    assert depth.law.config_of("cascade_pitch", "fopid").kd == -1.4  # fopid_cascade.yaml
