"""The base error every package of the graph shares (stdlib only)."""

from __future__ import annotations


class ConfigError(ValueError):
    """A parameter value, parameter file or data file is invalid.

    The message names the file, key or value and what was expected. Package errors that a node
    reports as ``error: ...`` at start-up (the vehicle file's, a controller file's) subclass it.
    """
