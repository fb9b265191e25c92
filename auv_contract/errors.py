"""The project's error root and the configuration branch every package shares (stdlib only).

Every error this project raises on purpose derives from :class:`AuvError`: a bad input, file,
bag, graph or run that the user can fix. Each package has one root under it (``BagError``,
``LaunchError``, ``SimError``, ``ScoreError``, ``TunerError``, ``ViewError``); configuration
errors are the :class:`ConfigError` branch, which a package's own errors may also join. The
command-line tools print an ``AuvError`` as one ``error: ...`` line (exit 2); any other exception
is a bug and shows its traceback.
"""

from __future__ import annotations

__all__ = ["AuvError", "ConfigError"]


class AuvError(Exception):
    """The root of every error the project raises on purpose (the message says what to fix)."""


class ConfigError(AuvError, ValueError):
    """A parameter value, parameter file or data file is invalid.

    The message names the file, key or value and what was expected. Package errors that a node
    reports as ``error: ...`` at start-up (the vehicle file's, a controller file's) subclass it.
    """
