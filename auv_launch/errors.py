"""Errors of the graph launcher (a graph description is configuration: also a ConfigError)."""

from __future__ import annotations

from auv_contract.errors import AuvError, ConfigError

__all__ = ["GraphError", "LaunchError", "NoFreeDomainError"]


class LaunchError(AuvError):
    """The launcher's root: a graph that cannot be described or started."""


class GraphError(LaunchError, ConfigError):
    """A graph description is invalid: malformed YAML, unknown key, missing class, bad file.

    The message names the description file and the key (``nodes.auv_sim.param_files[0]``) and
    says what was expected.
    """


class NoFreeDomainError(LaunchError, RuntimeError):
    """Every ROS domain id of the allowed range is taken by another graph on this host."""
