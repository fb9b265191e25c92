"""Test-only lockstep controller for launcher tests: answers each odometry tick with fixed fins.

Usable as a class (composed mode, ``launcher_responder:LauncherResponder``) and as a script
(process mode)::

    python tests/graph/launcher_responder.py --ros-args -p rudder:=0.05 -p exit_after:=5

Parameters:
    rudder: Rudder command [rad] sent for every tick.
    stern: Stern-plane command [rad] sent for every tick.
    exit_after: After this many distinct ticks, stop: set ``done`` with ``exit_code`` (process
        mode: the process exits with it) or, with ``raise_exception``, raise in the callback;
        0 = never.
    exit_code: The exit code used by ``exit_after``.
    raise_exception: Raise ``RuntimeError`` instead of stopping cleanly.
    report_file: If set, ``close()`` writes the number of distinct ticks answered to this file.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from rclpy.node import Node

from auv_contract import convert
from auv_contract.interface import (
    FIN_RUDDER,
    FIN_STERN,
    ODOM_NED,
    RUDDER_CMD,
    STERN_CMD,
    stamp_to_ns,
)
from auv_contract.ros.qos import msg_class, qos_profile
from auv_contract.ros.spin import run_nodes


class LauncherResponder(Node):
    """Answers every ``odom_ned`` tick with rudder and stern commands carrying the tick's stamp."""

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("responder", **node_kwargs)
        self.rudder = float(self.declare_parameter("rudder", 0.0).value)
        self.stern = float(self.declare_parameter("stern", 0.0).value)
        self.exit_after = int(self.declare_parameter("exit_after", 0).value)
        self.exit_code = 0
        self._code = int(self.declare_parameter("exit_code", 4).value)
        self._raise = bool(self.declare_parameter("raise_exception", False).value)
        self._report = str(self.declare_parameter("report_file", "").value)
        self.done = False
        self.ticks = 0
        self._last = -1
        self._pub_r = self.create_publisher(
            msg_class(RUDDER_CMD), RUDDER_CMD.name, qos_profile(RUDDER_CMD)
        )
        self._pub_s = self.create_publisher(
            msg_class(STERN_CMD), STERN_CMD.name, qos_profile(STERN_CMD)
        )
        self.create_subscription(
            msg_class(ODOM_NED), ODOM_NED.name, self._on_odom, qos_profile(ODOM_NED)
        )

    def _on_odom(self, msg: Any) -> None:
        stamp = msg.header.stamp
        t_ns = stamp_to_ns(stamp.sec, stamp.nanosec)
        if t_ns != self._last:  # a re-sent tick is answered again but not counted
            self._last = t_ns
            self.ticks += 1
            if self.ticks == 1:
                self.get_logger().info("answered tick 0")
            if self.exit_after and self.ticks > self.exit_after:
                self._stop()
                return
        self._pub_r.publish(convert.fin_command(FIN_RUDDER, self.rudder, stamp))
        self._pub_s.publish(convert.fin_command(FIN_STERN, self.stern, stamp))

    def _stop(self) -> None:
        if self._raise:
            raise RuntimeError(f"responder failing on purpose after {self.exit_after} ticks")
        self.get_logger().error(f"exiting on purpose after {self.exit_after} ticks")
        self.exit_code, self.done = self._code, True

    def close(self) -> None:
        """Write the tick count to ``report_file`` (if set)."""
        if self._report:
            Path(self._report).write_text(f"{self.ticks}\n", encoding="utf-8")


def main() -> int:
    """Process-mode entry point."""
    return run_nodes([LauncherResponder])


if __name__ == "__main__":
    sys.exit(main())
