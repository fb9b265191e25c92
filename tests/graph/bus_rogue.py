"""A test-only rogue on the bus: answers every odometry tick with a NaN rudder command stamped
with the tick (in the DDS-only design such a command could take the tick's slot)."""

from __future__ import annotations

from typing import Any

from rclpy.node import Node

from auv_contract import convert
from auv_contract.cdr import decode_odometry
from auv_contract.interface import FIN_RUDDER, ODOM_NED, RUDDER_CMD
from auv_contract.ros.bus import Inlet, Outlet


class BusRogue(Node):
    """Publishes ``rudder = NaN`` for every odometry stamp, through an outlet of the bus."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("bus_rogue", **node_kwargs)
        self.sent = 0
        self._out = Outlet(self, RUDDER_CMD)
        self._in = Inlet(self, ODOM_NED, self._on_odom)

    def _on_odom(self, data: bytes) -> None:
        stamp = decode_odometry(data)[0]
        self._out.publish(convert.fin_command_bytes(FIN_RUDDER, float("nan"), stamp))
        self.sent += 1
