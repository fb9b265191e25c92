"""The live-view node: the graph's odometry, references and fin angles to Foxglove.

Subscribes to ``odom_ned`` (raw CDR, decoded with :func:`auv_contract.cdr.decode_odometry`: the
ENU frames are derived from the same pose, so both trees show one state), ``guidance/reference``
and ``fins/state``; the server and every message are :class:`auv_view.live.LiveView`'s. With
``vehicles: [remus1, remus2]`` (the simulator's list, named as in :mod:`auv_contract.vehicles`)
it subscribes to each vehicle's three topics under its namespace (``/remus1/odom_ned``, ...) and
shows each vehicle in its prefixed frames. It only listens: the simulator never waits for it,
though a launcher may count its odometry subscriptions in ``min_subscribers`` so that it sees
tick 0.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from typing import Any

from rclpy.node import Node

from auv_contract import convert
from auv_contract.cdr import decode_odometry
from auv_contract.interface import (
    FIN_RUDDER,
    FIN_STATE,
    FIN_STERN,
    ODOM_NED,
    REF_DEPTH,
    REF_YAW,
    Topic,
)
from auv_contract.interface import REFERENCE as REFERENCE_TOPIC
from auv_contract.nodecli import NodeUsage, param_group, render_usage
from auv_contract.ros.declare import (
    ConfigParameters,
    declare_vehicles,
    warn_undeclared_overrides,
)
from auv_contract.ros.qos import msg_class, qos_profile
from auv_contract.ros.spin import run_command_line
from auv_contract.vehicles import SINGLE_VEHICLE, VEHICLES_PARAM, VehicleNaming, vehicle_names
from auv_view.config import VEHICLES_DESCRIPTION, ViewConfig
from auv_view.layout import write_layout
from auv_view.live import LiveView


class ViewNode(Node):
    """Serves the live view on ``host:port`` (parameters: :class:`auv_view.config.ViewConfig`)."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("live_view", **node_kwargs)
        self._cfg = ConfigParameters(self, ViewConfig)
        declared = declare_vehicles(self, VEHICLES_DESCRIPTION)
        vehicles = tuple(vehicle_names(n, naming) for n, naming in declared) or (SINGLE_VEHICLE,)
        warn_undeclared_overrides(self)
        # ServerError: "error: ..." and exit 2
        self.view = LiveView(self._cfg.current, vehicles)
        self.get_logger().info(f"live view for Foxglove on {self.view.url}: {self.view.app_url}")
        if self._cfg.current.layout_file:
            path = write_layout(self._cfg.current.layout_file, vehicles)
            self.get_logger().info(f"Foxglove layout (import once): {path}")
        for v in vehicles:
            self._subscribe(ODOM_NED, v.topic(ODOM_NED.name), v.name, self._on_odom, raw=True)
            self._subscribe(REFERENCE_TOPIC, v.topic(REFERENCE_TOPIC.name), v.name, self._on_ref)
            self._subscribe(FIN_STATE, v.topic(FIN_STATE.name), v.name, self._on_fins)

    def _subscribe(
        self, topic: Topic, name: str, vehicle: str, on: Any, *, raw: bool = False
    ) -> None:
        self.create_subscription(
            msg_class(topic), name, lambda msg: on(msg, vehicle), qos_profile(topic), raw=raw
        )

    def _on_odom(self, data: bytes, vehicle: str) -> None:
        cfg = self._cfg.take_pending()
        if cfg is not None:
            self.view.reconfigure(cfg)
        t_ns, pose, _ = decode_odometry(data)
        self.view.odometry(t_ns, pose[0:3], pose[3:7], vehicle=vehicle)

    def _on_ref(self, msg: Any, vehicle: str) -> None:
        t_ns, values = convert.parse_reference(msg)
        if REF_DEPTH in values and REF_YAW in values:
            self.view.reference(t_ns, values[REF_DEPTH][0], values[REF_YAW][0], vehicle=vehicle)

    def _on_fins(self, msg: Any, vehicle: str) -> None:
        t_ns, values = convert.parse_reference(msg)  # any JointState: {name: (position, rate)}
        if FIN_RUDDER in values and FIN_STERN in values:
            self.view.fins(t_ns, values[FIN_RUDDER][0], values[FIN_STERN][0], vehicle=vehicle)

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
            "angles over the Foxglove WebSocket protocol (foxglove-sdk), stamped with sim time; "
            f"with {VEHICLES_PARAM}, each listed vehicle's, from its namespace, in its prefixed "
            "frames.",
            subscribes=(ODOM_NED, REFERENCE_TOPIC, FIN_STATE),
            groups=(
                param_group("view (ViewConfig)", ViewConfig),
                param_group(
                    f"each shown vehicle (VehicleNaming; {VEHICLES_PARAM}: {VEHICLES_DESCRIPTION})",
                    VehicleNaming,
                    prefix="<vehicle>.",
                ),
            ),
            examples=(
                "auv-view --ros-args -p port:=8765",
                "auv-view --ros-args -p 'vehicles:=[remus1, remus2]'",
            ),
        )
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``auv-view``: ``--help`` without ROS, else run the node."""
    return run_command_line(argv, usage, prog="auv-view", factories=[ViewNode])


if __name__ == "__main__":
    sys.exit(main())
