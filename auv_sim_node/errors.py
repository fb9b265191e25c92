"""Errors of the simulator package: one root, :class:`SimError`, under which every error sits.

Each error keeps the builtin base its callers catch it by as a second base (``ConfigError``, a
``ValueError``, for a bad vehicle file; ``RuntimeError`` for a trim that does not converge), so
``except SimError`` catches all of them and every older ``except`` still works.
"""

from __future__ import annotations

from auv_contract.errors import AuvError, ConfigError


class SimError(AuvError):
    """Root of the simulator package's errors."""


class VehicleFileError(SimError, ConfigError):
    """The vehicle coefficient file is missing, malformed, or has a wrong unit or value."""


class TrimError(SimError, RuntimeError):
    """The trim solver did not find a steady flight condition."""
