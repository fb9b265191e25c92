"""The tuner's error root (its search, results files, backends and interrupted runs)."""

from __future__ import annotations

from auv_contract.errors import AuvError

__all__ = ["TunerError"]


class TunerError(AuvError):
    """The tuner's root: a search, results file or backend that cannot go on."""
