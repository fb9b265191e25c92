"""Errors of the graph launcher (subclassing builtins, see STYLE.md §6)."""

from __future__ import annotations


class GraphError(ValueError):
    """A graph description is invalid: malformed YAML, unknown key, missing class, bad file.

    The message names the description file and the key (``nodes.auv_sim.param_files[0]``) and
    says what was expected.
    """


class NoFreeDomainError(RuntimeError):
    """Every ROS domain id of the allowed range is taken by another graph on this host."""
