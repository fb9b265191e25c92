"""Errors raised by the simulator package (and reused by the other packages)."""

from __future__ import annotations


class ConfigError(ValueError):
    """A parameter value or parameter file is invalid; the message names key, value and range."""


class VehicleFileError(ValueError):
    """The vehicle coefficient file is missing, malformed, or has a wrong unit or value."""


class LockstepTimeout(RuntimeError):
    """A required command did not arrive for a lockstep tick within the timeout."""
