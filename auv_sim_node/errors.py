"""Errors of the simulator package."""

from __future__ import annotations

from auv_contract.errors import ConfigError


class VehicleFileError(ConfigError):
    """The vehicle coefficient file is missing, malformed, or has a wrong unit or value."""
