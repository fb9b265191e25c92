"""The guidance node: publishes the spiral-dive references, in step with the simulator's ticks.

Lockstep: on odometry tick k (stamp t_k) it publishes the references for t_k (unless already sent)
and, ahead of time, for t_k + tick_period, so the controllers normally find tick k+1's references
waiting when tick k+1 arrives (the references are a known function of time; publishing ahead takes
the guidance hop off the tick's critical path). A repeated tick is answered again.
Real time: a timer at ``publish_period`` of the node clock (sim time with ``use_sim_time``).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from rclpy.node import Node

from auv_contract import convert
from auv_contract.interface import ODOM_NED, REFERENCE
from auv_contract.paramspec import check_ranges, param
from auv_contract.ros.declare import ConfigParameters, warn_undeclared_overrides
from auv_contract.ros.qos import msg_class, qos_profile
from auv_contract.ros.spin import run_nodes
from guidance_node.profiles import GuidanceConfig, SpiralReference


@dataclass(frozen=True, kw_only=True)
class GuidanceRunConfig:
    """How the guidance node is clocked."""

    time_mode: str = param(
        "lockstep",
        "lockstep: answer odometry ticks; realtime: own timer",
        choices=("lockstep", "realtime"),
        read_only=True,
    )
    tick_period: float = param(
        0.05, "The simulator's tick period (lockstep look-ahead)", unit="s", lo=1e-3, hi=1.0
    )
    publish_period: float = param(
        0.05,
        "Real-time mode: period of the reference timer",
        unit="s",
        lo=1e-3,
        hi=10.0,
        read_only=True,
    )

    def __post_init__(self) -> None:
        check_ranges(self)


class GuidanceNode(Node):
    """Spiral-dive references on ``guidance/reference``."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("guidance", **node_kwargs)
        self._run = ConfigParameters(self, GuidanceRunConfig)
        self._cfg = ConfigParameters(self, GuidanceConfig)
        warn_undeclared_overrides(self)
        self._ref = SpiralReference(self._cfg.current)
        self._pub = self.create_publisher(
            msg_class(REFERENCE), REFERENCE.name, qos_profile(REFERENCE)
        )
        self._last_tick = self._ahead = -1
        self._msg: Any = None  # reused for every reference
        if self._run.current.time_mode == "lockstep":
            self.create_subscription(
                msg_class(ODOM_NED), ODOM_NED.name, self._on_tick, qos_profile(ODOM_NED), raw=True
            )
        else:
            self.create_timer(self._run.current.publish_period, self._on_timer)

    def _publish(self, t_ns: int) -> None:
        ref = self._ref.at(t_ns * 1e-9)
        self._msg = convert.reference(
            ref.depth, ref.yaw, ref.depth_rate, ref.yaw_rate, convert.time_msg(t_ns), out=self._msg
        )
        self._pub.publish(self._msg)

    def _on_tick(self, msg: Any) -> None:
        self._retune()
        t_ns = convert.ned_pose_bytes(msg)[0]
        repeat = t_ns == self._last_tick  # the first answers may have been lost: send again
        if repeat or t_ns != self._ahead:
            self._publish(t_ns)
        nxt = t_ns + round(self._run.current.tick_period * 1e9)
        if repeat or nxt != self._ahead:
            self._publish(nxt)
        self._last_tick, self._ahead = t_ns, nxt

    def _on_timer(self) -> None:
        self._retune()
        self._publish(self.get_clock().now().nanoseconds)

    def _retune(self) -> None:
        self._run.take_pending()
        cfg = self._cfg.take_pending()
        if cfg is not None:
            self._ref = SpiralReference(cfg)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``auv-guidance``."""
    return run_nodes([GuidanceNode], argv)


if __name__ == "__main__":
    sys.exit(main())
