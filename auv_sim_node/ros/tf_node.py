"""The simulator's standard ROS outputs beside its contract topics: ``/tf``, ``/tf_static`` and
``/diagnostics``.

* :class:`TfBroadcaster`: every tick, ``<prefix>odom -> <prefix>base_link`` of each vehicle on
  ``/tf`` (one ``tf2_msgs/TFMessage``, stamped at the tick), and once, at the first tick, the
  fixed ``odom -> odom_ned`` and ``base_link -> base_link_fsd`` on ``/tf_static`` (transient
  local, depth 1: a late rviz or ``tf2`` listener gets them too). The tree per vehicle is
  ``odom_ned <- odom -> base_link -> base_link_fsd``, so ``tf2`` answers ``odom_ned ->
  base_link_fsd`` (the ``odom_ned`` odometry) by composition. Messages are CDR bytes
  (:func:`auv_contract.convert.tf_bytes`), never message objects on the tick path.
* :class:`DiagnosticsOutlet`: the run status the simulator publishes on ``sim/status`` (a
  ``DiagnosticStatus``) also as a ``diagnostic_msgs/DiagnosticArray`` on ``/diagnostics``,
  stamped with the sim time, where ``rqt_robot_monitor`` and the diagnostic aggregator read it.

The pip install has no ``tf2_msgs`` wheel: ``scripts/build_interfaces.py`` builds it (the
install scripts run it once). Where it is missing, :class:`TfBroadcaster` says so once and stays
off; everything else runs as before.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node

from auv_contract import convert
from auv_contract.interface import DIAGNOSTICS, TF, TF_STATIC
from auv_contract.ros.bus import Outlet

MISSING_TF2_MSGS = (
    "tf2_msgs is not installed: no /tf and /tf_static (a pip install builds it with "
    "'python scripts/build_interfaces.py', which needs a C/C++ compiler; a ROS install has "
    "ros-jazzy-tf2-msgs)"
)
"""What the simulator logs once when it cannot publish ``/tf``."""


def tf2_msgs_installed() -> bool:
    """Whether ``tf2_msgs/msg/TFMessage`` can be imported (its type support loads)."""
    try:
        from tf2_msgs.msg import TFMessage  # noqa: F401
    except ImportError:
        return False
    return True


class TfBroadcaster:
    """``/tf`` every tick and ``/tf_static`` once for vehicles with the given frame prefixes.

    Args:
        node: The publishing node.
        prefixes: Frame prefix of each vehicle (``""``, ``"remus1/"``), in message order.
        enabled: ``False``: publish nothing (``publish_tf: false``); no publishers either.
    """

    def __init__(self, node: Node, prefixes: Sequence[str], *, enabled: bool = True) -> None:
        self.prefixes = tuple(prefixes)
        self.enabled = enabled and tf2_msgs_installed()
        self.static_sent = False
        self._tf: Outlet | None = None
        self._static: Outlet | None = None
        if enabled and not self.enabled:
            node.get_logger().warning(MISSING_TF2_MSGS)
        if self.enabled:
            self._tf, self._static = Outlet(node, TF), Outlet(node, TF_STATIC)

    def tick(self, states: Sequence[Sequence[float]], t_ns: int) -> list[tuple[Outlet, bytes]]:
        """The ``/tf`` message of one tick as ``[(outlet, bytes)]`` for the caller to publish
        with the tick's other messages (empty when off); publishes ``/tf_static`` first, at the
        first tick. ``states``: each vehicle's NED/FSD 12-state, as its odometry carries it."""
        if self._tf is None:
            return []
        if not self.static_sent:
            self._static.publish(convert.tf_static_bytes(self.prefixes, t_ns))
            self.static_sent = True
        return [(self._tf, convert.tf_bytes(states, t_ns, self.prefixes))]


class DiagnosticsOutlet:
    """``/diagnostics``: each run status as a one-entry ``DiagnosticArray``."""

    def __init__(self, node: Node) -> None:
        self._out = Outlet(node, DIAGNOSTICS)

    def publish(self, status: DiagnosticStatus, t_ns: int) -> None:
        """Send ``status`` stamped ``t_ns`` [ns, sim time]."""
        self._out.publish(diagnostic_array(status, t_ns))


def diagnostic_array(status: DiagnosticStatus, t_ns: int) -> Any:
    """A ``DiagnosticArray`` holding ``status``, its header stamped ``t_ns`` [ns]."""
    msg = DiagnosticArray(status=[status])
    msg.header.stamp = convert.time_msg(t_ns)
    return msg
