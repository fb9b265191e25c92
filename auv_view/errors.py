"""Errors of the live view."""

from __future__ import annotations

from auv_contract.errors import AuvError, ConfigError

__all__ = ["ServerError", "ViewError"]


class ViewError(AuvError):
    """The live view's root."""


class ServerError(ViewError, ConfigError):
    """The Foxglove WebSocket server cannot start (port in use, host not on this machine).

    A start-up configuration problem like any other: the node prints ``error: ...`` and exits 2.
    """
