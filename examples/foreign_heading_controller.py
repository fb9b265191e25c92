"""A heading controller that knows nothing of this project: the kind of node a ROS team has.

It is deliberately ordinary: it subscribes to ``odom_ned`` (``nav_msgs/Odometry``, decoded by
rclpy), runs a timer on its own clock (sim time with ``use_sim_time``), steers the yaw along the
paper's 720 deg ramp with a PD law, and publishes ``fins/rudder_cmd`` (``sensor_msgs/JointState``,
joint ``rudder``) stamped with its own clock. It never echoes an odometry stamp, so it cannot take
part in the simulator's lockstep handshake; the simulator's ``paced`` time mode drives it.

Run: ``python examples/foreign_heading_controller.py --ros-args -p use_sim_time:=true``.
It imports only rclpy and standard messages (no package of this project).
"""

from __future__ import annotations

import math
import sys

import rclpy
from nav_msgs.msg import Odometry
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from sensor_msgs.msg import JointState

YAW_RATE = math.radians(720.0) / 300.0  # the paper's yaw ramp [rad/s]
KP, KD, LIMIT = 3.0, 2.0, math.radians(13.8)  # PD on yaw error [rad/rad, rad/(rad/s)], limit [rad]


def _yaw(msg: Odometry) -> float:
    q = msg.pose.pose.orientation  # base_link_fsd in odom_ned: yaw is the NED heading
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class ForeignHeadingController(Node):
    """PD heading control on a timer (period parameter ``period`` [s])."""

    def __init__(self) -> None:
        super().__init__("foreign_heading")
        self.declare_parameter("period", 0.05)
        self._odom: Odometry | None = None
        self._turns, self._last_yaw = 0, 0.0
        self._pub = self.create_publisher(JointState, "fins/rudder_cmd", 10)
        self.create_subscription(Odometry, "odom_ned", self._on_odom, 10)
        self.create_timer(self.get_parameter("period").value, self._on_timer)

    def _on_odom(self, msg: Odometry) -> None:
        yaw = _yaw(msg)
        if yaw - self._last_yaw < -math.pi:  # unwrap: the ramp makes two full turns
            self._turns += 1
        elif yaw - self._last_yaw > math.pi:
            self._turns -= 1
        self._last_yaw, self._odom = yaw, msg

    def _on_timer(self) -> None:
        if self._odom is None:
            return
        t = self.get_clock().now().nanoseconds * 1e-9
        psi = self._last_yaw + 2.0 * math.pi * self._turns
        error = YAW_RATE * min(t, 300.0) - psi
        rate_error = (YAW_RATE if t < 300.0 else 0.0) - self._odom.twist.twist.angular.z
        # Prestero's sign: positive rudder turns the nose to port, so steer with -u.
        u = -(KP * error + KD * rate_error)
        cmd = JointState()
        cmd.header.stamp = self.get_clock().now().to_msg()
        cmd.name, cmd.position = ["rudder"], [max(-LIMIT, min(LIMIT, u))]
        cmd.velocity, cmd.effort = [0.0], [0.0]
        self._pub.publish(cmd)


def main() -> int:
    rclpy.init(args=sys.argv)
    node = ForeignHeadingController()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
