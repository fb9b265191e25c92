"""Translate the plain-data contract of :mod:`auv_contract.interface` into rclpy objects."""

from __future__ import annotations

import importlib
from functools import cache
from typing import Any

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from auv_contract.interface import Qos, Topic

_RELIABILITY = {
    "reliable": ReliabilityPolicy.RELIABLE,
    "best_effort": ReliabilityPolicy.BEST_EFFORT,
}
_DURABILITY = {
    "volatile": DurabilityPolicy.VOLATILE,
    "transient_local": DurabilityPolicy.TRANSIENT_LOCAL,
}


def qos_profile(spec: Qos | Topic) -> QoSProfile:
    """The rclpy QoS profile of a :class:`Qos` (or of a topic's QoS)."""
    q = spec.qos if isinstance(spec, Topic) else spec
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=q.depth,
        reliability=_RELIABILITY[q.reliability],
        durability=_DURABILITY[q.durability],
    )


@cache
def msg_class(spec: Topic | str) -> Any:
    """The message class of a topic or of an interface name like ``nav_msgs/msg/Odometry``."""
    name = spec.msg_type if isinstance(spec, Topic) else spec
    pkg, kind, cls = name.split("/")
    return getattr(importlib.import_module(f"{pkg}.{kind}"), cls)
