"""Test-only nodes and helpers for graph tests (real rclpy, real DDS on loopback)."""

from __future__ import annotations

import math
from typing import Any

from rclpy.experimental import EventsExecutor
from rclpy.node import Node

from auv_contract import convert
from auv_contract.interface import (
    FIN_RUDDER,
    FIN_STATE,
    FIN_STERN,
    ODOM,
    ODOM_NED,
    RUDDER_CMD,
    SIM_STATUS,
    STERN_CMD,
)
from auv_contract.ros.qos import msg_class, qos_profile

RESPONDER_SOURCES = {"rudder_source": "responder", "stern_source": "responder"}
"""Simulator parameters that accept the Responder's commands (its node name is ``responder``)."""


class Responder(Node):
    """Answers every odometry tick with fixed fin commands (a trivial lockstep controller).

    Args:
        rudder: Rudder command [rad], or ``None`` to never send one.
        stern: Stern-plane command [rad], or ``None`` to never send one.
    """

    def __init__(self, *, rudder: float | None = 0.0, stern: float | None = 0.0, **kw: Any) -> None:
        super().__init__("responder", **kw)
        self.rudder, self.stern = rudder, stern
        self.odom_ned: list[Any] = []
        self.odom_enu: list[Any] = []
        self.fins: list[Any] = []
        self.status: list[Any] = []
        self._answered: set[int] = set()
        self._pub_r = self.create_publisher(
            msg_class(RUDDER_CMD), RUDDER_CMD.name, qos_profile(RUDDER_CMD)
        )
        self._pub_s = self.create_publisher(
            msg_class(STERN_CMD), STERN_CMD.name, qos_profile(STERN_CMD)
        )
        self.create_subscription(
            msg_class(ODOM_NED), ODOM_NED.name, self._on_odom, qos_profile(ODOM_NED)
        )
        self.create_subscription(
            msg_class(ODOM), ODOM.name, self.odom_enu.append, qos_profile(ODOM)
        )
        self.create_subscription(
            msg_class(FIN_STATE), FIN_STATE.name, self.fins.append, qos_profile(FIN_STATE)
        )
        self.create_subscription(
            msg_class(SIM_STATUS), SIM_STATUS.name, self.status.append, qos_profile(SIM_STATUS)
        )

    def _on_odom(self, msg: Any) -> None:
        stamp = msg.header.stamp
        key = stamp.sec * 1_000_000_000 + stamp.nanosec
        if key in self._answered:  # a re-sent tick: answer again, do not record twice
            self._send(stamp)
            return
        self._answered.add(key)
        self.odom_ned.append(msg)
        self._send(stamp)

    def _send(self, stamp: Any) -> None:
        if self.rudder is not None:
            self._pub_r.publish(convert.fin_command(FIN_RUDDER, self.rudder, stamp))
        if self.stern is not None:
            self._pub_s.publish(convert.fin_command(FIN_STERN, self.stern, stamp))

    def last_status(self) -> dict[str, str]:
        if not self.status:
            return {}
        s = self.status[-1]
        return {
            "message": s.message,
            "level": int.from_bytes(s.level, "little")
            if isinstance(s.level, bytes)
            else int(s.level),
            **{kv.key: kv.value for kv in s.values},
        }


def spin_until(executor: EventsExecutor, cond: Any, timeout: float) -> bool:
    """Spin ``executor`` until ``cond()`` or ``timeout`` [s] (wall) passes."""
    import time

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        executor.spin_once(timeout_sec=0.01)
    return bool(cond())


def odom_state(msg: Any) -> tuple[float, ...]:
    """(x, y, z, qx, qy, qz, qw, u, v, w, p, q, r) of an Odometry message."""
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    lin, ang = msg.twist.twist.linear, msg.twist.twist.angular
    return (p.x, p.y, p.z, o.x, o.y, o.z, o.w, lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)


def finite(values: Any) -> bool:
    return all(math.isfinite(v) for v in values)


def wait_for_line(proc: Any, text: str, timeout: float) -> bool:
    """Read ``proc.stderr`` (text mode) until a line contains ``text`` or ``timeout`` [s] passes."""
    import os
    import selectors
    import time

    sel = selectors.DefaultSelector()
    sel.register(proc.stderr, selectors.EVENT_READ)
    deadline, buf = time.monotonic() + timeout, ""
    fd = proc.stderr.fileno()
    while time.monotonic() < deadline:
        if not sel.select(timeout=max(0.0, deadline - time.monotonic())):
            break
        chunk = os.read(fd, 65536).decode(errors="replace")
        if not chunk:
            break
        buf += chunk
        if text in buf:
            return True
    return False


def run_nodes_until(ctx: Any, nodes: list[Any], cond: Any, timeout: float = 30.0) -> bool:
    """Spin ``nodes`` on one EventsExecutor of ``ctx`` until ``cond()`` or ``timeout`` [s]
    (wall), then shut the executor down and destroy the nodes (newest first)."""
    ex = EventsExecutor(context=ctx)
    for node in nodes:
        ex.add_node(node)
    try:
        return spin_until(ex, cond, timeout)
    finally:
        ex.shutdown(timeout_sec=0.1)
        for node in reversed(nodes):
            node.destroy_node()
