"""The guidance node: publishes the spiral-dive references, in step with the simulator's ticks.

Event-driven in every time mode of the simulator: on odometry tick k (stamp t_k) it publishes the
references for t_k (unless already sent) and, ahead of time, for t_k + (t_k - t_{k-1}), so the
controllers normally find tick k+1's references waiting when tick k+1 arrives (the references are
a known function of time; publishing ahead takes the guidance hop off the tick's critical path).
The tick period is the simulator's alone: guidance measures it from the stamps (no look-ahead
before the second tick). A repeated tick is answered again. With ``use_sim_time`` or without, the
stamps are the odometry's, so references and commands share the simulator's clock.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

from rclpy.node import Node

from auv_contract import convert
from auv_contract.cdr import decode_time
from auv_contract.interface import ODOM_NED, REFERENCE
from auv_contract.nodecli import NodeUsage, param_group, render_usage
from auv_contract.ros.bus import Inlet, Outlet
from auv_contract.ros.declare import ConfigParameters, warn_undeclared_overrides
from auv_contract.ros.spin import run_command_line
from guidance_node.profiles import GuidanceConfig, SpiralReference


class GuidanceNode(Node):
    """Spiral-dive references on ``guidance/reference``."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("guidance", **node_kwargs)
        self._cfg = ConfigParameters(self, GuidanceConfig)
        warn_undeclared_overrides(self)
        self._ref = SpiralReference(self._cfg.current)
        self._pub = Outlet(self, REFERENCE)  # raw CDR (on the composed graph's bus)
        self._last_tick = self._ahead = -1
        # late: on a bus the controllers answer the tick before the reference ahead goes out
        self._odom = Inlet(self, ODOM_NED, self._on_tick, late=True)

    def _publish(self, t_ns: int) -> None:
        ref = self._ref.at(t_ns * 1e-9)
        self._pub.publish(
            convert.reference_bytes(ref.depth, ref.yaw, ref.depth_rate, ref.yaw_rate, t_ns)
        )

    def _on_tick(self, data: bytes) -> None:
        self._retune()
        t_ns = decode_time(data)  # the header stamp leads the Odometry: all guidance needs
        if t_ns is None:
            return
        repeat = t_ns == self._last_tick  # the first answers may have been lost: send again
        if repeat or t_ns != self._ahead:
            self._publish(t_ns)
        if repeat:
            if self._ahead > t_ns:
                self._publish(self._ahead)
            return
        nxt = 2 * t_ns - self._last_tick if 0 <= self._last_tick < t_ns else -1
        if nxt > t_ns:
            self._publish(nxt)
        self._last_tick, self._ahead = t_ns, nxt

    def _retune(self) -> None:
        cfg = self._cfg.take_pending()
        if cfg is not None:
            self._ref = SpiralReference(cfg)


def usage(_: str | None = None) -> str:
    """The ``auv-guidance --help`` text (parameters rendered from the config dataclasses)."""
    return render_usage(
        NodeUsage(
            prog="auv-guidance",
            node_name="guidance",
            summary="The spiral-dive references: depth and yaw with their rates as a known "
            "function of time (the paper's mission: depth 0 -> 30 m, yaw 0 -> 720 deg over "
            "300 s by default). Event-driven in every time mode of the simulator: answers each "
            "odometry tick with the references for its stamp and, ahead of time, for the next "
            "tick (the tick period is measured from the stamps).",
            publishes=(REFERENCE,),
            subscribes=(ODOM_NED,),
            groups=(param_group("reference profile (GuidanceConfig)", GuidanceConfig),),
            examples=(
                "auv-guidance --ros-args --params-file guidance_node/params/guidance.yaml",
                "ros2 run guidance_node auv-guidance --ros-args -p depth_end:=50.0",
            ),
        )
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``auv-guidance``: ``--help`` without ROS, else run the node."""
    return run_command_line(argv, usage, prog="auv-guidance", factories=[GuidanceNode])


if __name__ == "__main__":
    sys.exit(main())
