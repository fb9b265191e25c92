"""Errors of the scoring package: one root, :class:`ScoreError`, under which every other sits.

Each class keeps a builtin base as a second one (a signal or a
value that cannot be scored is a ``ValueError``; a bad scoring data file is a
:class:`~auv_contract.errors.ConfigError`), so callers that catch those keep working. Every
message names the signal, metric or file and says what was expected, so a command line can print
``error: <message>`` without a traceback.
"""

from __future__ import annotations

from auv_contract.errors import AuvError, ConfigError

__all__ = ["MetricsError", "ScoreError", "ScoringFileError", "SignalError"]


class ScoreError(AuvError):
    """Root of the errors of :mod:`auv_score`: a record, metric or scoring file is unusable."""


class SignalError(ScoreError, ValueError):
    """A signal cannot be scored: empty, too short, NaN/inf, mismatched or non-increasing times."""


class MetricsError(ScoreError, ValueError):
    """A metric or target value is not a finite number >= 0 (targets: > 0), or names mismatch."""


class ScoringFileError(ScoreError, ConfigError):
    """A scoring data file (metric set, targets, paper table) is missing, malformed or bad."""
