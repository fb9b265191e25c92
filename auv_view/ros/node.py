"""The live-view node: the graph's odometry, references and fin angles to Foxglove.

Subscribes to ``odom_ned`` (raw CDR, decoded with :func:`auv_contract.cdr.decode_odometry`: the
ENU frames are derived from the same pose, so both trees show one state), ``guidance/reference``
and ``fins/state``; the server and every message are :class:`auv_view.live.LiveView`'s. It only
listens: the simulator never waits for it, though a launcher may count its odometry subscription
in ``min_subscribers`` so that it sees tick 0.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

from rclpy.node import Node

from auv_contract import convert
from auv_contract.cdr import decode_odometry
from auv_contract.interface import FIN_RUDDER, FIN_STATE, FIN_STERN, ODOM_NED, REF_DEPTH, REF_YAW
from auv_contract.interface import REFERENCE as REFERENCE_TOPIC
from auv_contract.nodecli import NodeUsage, param_group, render_usage
from auv_contract.ros.declare import ConfigParameters, warn_undeclared_overrides
from auv_contract.ros.qos import msg_class, qos_profile
from auv_contract.ros.spin import run_command_line
from auv_view.config import ViewConfig
from auv_view.live import LiveView


class ViewNode(Node):
    """Serves the live view on ``host:port`` (parameters: :class:`auv_view.config.ViewConfig`)."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("live_view", **node_kwargs)
        self._cfg = ConfigParameters(self, ViewConfig)
        warn_undeclared_overrides(self)
        self.view = LiveView(self._cfg.current)  # ServerError: "error: ..." and exit 2
        self.get_logger().info(f"live view for Foxglove on {self.view.url}: {self.view.app_url}")
        self.create_subscription(
            msg_class(ODOM_NED), ODOM_NED.name, self._on_odom, qos_profile(ODOM_NED), raw=True
        )
        self.create_subscription(
            msg_class(REFERENCE_TOPIC), REFERENCE_TOPIC.name, self._on_reference,
            qos_profile(REFERENCE_TOPIC),
        )  # fmt: skip
        self.create_subscription(
            msg_class(FIN_STATE), FIN_STATE.name, self._on_fins, qos_profile(FIN_STATE)
        )

    def _on_odom(self, data: bytes) -> None:
        cfg = self._cfg.take_pending()
        if cfg is not None:
            self.view.reconfigure(cfg)
        t_ns, pose, _ = decode_odometry(data)
        self.view.odometry(t_ns, pose[0:3], pose[3:7])

    def _on_reference(self, msg: Any) -> None:
        t_ns, values = convert.parse_reference(msg)
        if REF_DEPTH in values and REF_YAW in values:
            self.view.reference(t_ns, values[REF_DEPTH][0], values[REF_YAW][0])

    def _on_fins(self, msg: Any) -> None:
        t_ns, values = convert.parse_reference(msg)  # any JointState: {name: (position, rate)}
        if FIN_RUDDER in values and FIN_STERN in values:
            self.view.fins(t_ns, values[FIN_RUDDER][0], values[FIN_STERN][0])

    def close(self) -> None:
        """Send the final paths and stop the server."""
        self.view.close()


def usage(_: str | None = None) -> str:
    """The ``auv-view --help`` text (parameters rendered from :class:`ViewConfig`)."""
    return render_usage(
        NodeUsage(
            prog="auv-view",
            node_name="live_view",
            summary="Live view for Foxglove: serves the vehicle's frame transforms (odom and "
            "odom_ned trees), a hull model, desired and actual paths, tracking errors and fin "
            "angles over the Foxglove WebSocket protocol (foxglove-sdk), stamped with sim time.",
            subscribes=(ODOM_NED, REFERENCE_TOPIC, FIN_STATE),
            groups=(param_group("view (ViewConfig)", ViewConfig),),
            examples=("auv-view --ros-args -p port:=8765",),
        )
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``auv-view``: ``--help`` without ROS, else run the node."""
    return run_command_line(argv, usage, prog="auv-view", factories=[ViewNode])


if __name__ == "__main__":
    sys.exit(main())
