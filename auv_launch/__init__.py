"""The graph launcher: describe a ROS 2 graph in YAML, run it as processes or in one process.

* :func:`load_description` / :class:`GraphDescription` / :class:`NodeSpec`: the graph YAML
  (nodes, ``module:Class``, command, parameter files, overrides, remaps, end node, required).
* :func:`launch`: run it once, ``mode="process"`` (one process per node, the default) or
  ``"composed"`` (one rclpy Context, one EventsExecutor); returns a :class:`GraphResult`.
* :func:`allocate_domain`: a free ``ROS_DOMAIN_ID`` per graph, so graphs run side by side.

Importing this package never imports rclpy (composed mode imports it when it runs).
"""

from __future__ import annotations

from auv_launch.description import (
    GraphDescription,
    NodeSpec,
    load_description,
    parse_description,
)
from auv_launch.domains import DomainLease, allocate_domain
from auv_launch.errors import GraphError, LaunchError, NoFreeDomainError
from auv_launch.launch import launch
from auv_launch.params import format_param_value, parse_override
from auv_launch.result import GraphResult, GraphStatus, NodeResult

__all__ = [
    "DomainLease",
    "GraphDescription",
    "GraphError",
    "GraphResult",
    "GraphStatus",
    "LaunchError",
    "NoFreeDomainError",
    "NodeResult",
    "NodeSpec",
    "allocate_domain",
    "format_param_value",
    "launch",
    "load_description",
    "parse_description",
    "parse_override",
]
