"""Test-only rogue for composed graphs: a node that takes the heading controller's name (it
ignores the launcher's ``__node`` remapping) and answers every odometry tick with its own rudder
command, through an outlet of the graph's bus like the real controller's."""

from __future__ import annotations

from typing import Any

from rclpy.node import Node

from auv_contract import convert
from auv_contract.cdr import decode_odometry
from auv_contract.interface import FIN_RUDDER, ODOM_NED, RUDDER_CMD
from auv_contract.ros.bus import Inlet, Outlet

RUDDER = 0.2
"""The command it sends [rad] (the working controller's rudder stays far below it at start)."""


class NameThief(Node):
    """``heading_controller`` a second time: publishes ``rudder = RUDDER`` for every tick."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("heading_controller", context=node_kwargs["context"])
        self.sent = 0
        self._out = Outlet(self, RUDDER_CMD)
        self._in = Inlet(self, ODOM_NED, self._on_odom)

    def _on_odom(self, data: bytes) -> None:
        stamp = decode_odometry(data)[0]
        self._out.publish(convert.fin_command_bytes(FIN_RUDDER, RUDDER, stamp))
        self.sent += 1
