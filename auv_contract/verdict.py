"""How a run ended, carried with its bag so that a scorer never mistakes a broken run for a
complete one (pure, stdlib only).

Who knows how a run ended writes a :class:`Verdict`:

* the **recorder** (``auv_bag.ros.recorder_node``) puts one into the bag as the MCAP metadata
  record :data:`VERDICT_METADATA`: the simulator's final ``sim/status`` (``finished`` or
  ``fault``, its message and sim time), or ``stopped`` when the bag was finished before the
  simulator reported an end (the recorder was stopped, or the status never reached it: a
  recorder held by SIGSTOP past the simulator's exit);
* the **launcher** (:func:`auv_launch.launch`) writes one next to every bag its recorder nodes
  wrote, in :func:`sidecar_path` (``<bag>.verdict.json``): the graph's status (``finished``,
  ``fault``, ``node_died``, ``timeout``, ``interrupted``) and its own summary line with the
  failing node's words, from the exit codes and the end node's state.

A reader takes the worst of what it finds (:func:`combine`): any verdict other than
``finished`` wins, so a run the launcher saw fault is a fault even if the bag's own record is
missing or only says ``stopped``. No verdict at all (a killed recorder, another stack's bag) is
*unknown*: a scorer flags it, since how the run ended cannot be told from the messages.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from auv_contract.errors import AuvError

__all__ = [
    "SIDECAR_SUFFIX",
    "STATES",
    "VERDICT_METADATA",
    "Verdict",
    "VerdictError",
    "combine",
    "read_sidecar",
    "sidecar_path",
    "write_sidecar",
]

VERDICT_METADATA = "auv_bag/verdict"
"""Name of the MCAP metadata record of the bag's own verdict (written by the recorder)."""
SIDECAR_SUFFIX = ".verdict.json"
"""The launcher's verdict file is the bag's path with this suffix (``run.mcap.verdict.json``)."""
STATES = ("finished", "fault", "stopped", "node_died", "timeout", "interrupted")
"""Verdict states: ``finished`` is the only complete run."""


class VerdictError(AuvError):
    """A verdict record or file that cannot be read (not JSON, a field missing, an unknown
    state)."""


@dataclass(frozen=True)
class Verdict:
    """How one run ended."""

    state: str
    """One of :data:`STATES`."""
    reason: str
    """In words: the simulator's final message, or why the end is not the run's."""
    t: float | None
    """Sim time of the end [s]; ``None``: unknown (the launcher does not see sim time)."""
    source: str
    """Who says so: ``recorder: sim/status``, ``recorder``, ``launcher``."""

    def __post_init__(self) -> None:
        if self.state not in STATES:
            raise VerdictError(f"verdict state {self.state!r}; expected one of {', '.join(STATES)}")
        if self.t is not None and not (isinstance(self.t, int | float) and math.isfinite(self.t)):
            raise VerdictError(f"verdict time {self.t!r}: expected a finite number of seconds")

    @property
    def finished(self) -> bool:
        """The run reached its end time without a fault."""
        return self.state == "finished"

    def __str__(self) -> str:
        when = f" at t = {self.t:.3f} s" if self.t is not None else ""
        return f"{self.state}{when}: {self.reason} ({self.source})"

    def as_dict(self) -> dict[str, Any]:
        """Plain data (JSON)."""
        return {"state": self.state, "reason": self.reason, "t": self.t, "source": self.source}

    def as_record(self) -> dict[str, str]:
        """The string pairs of an MCAP metadata record."""
        t = "" if self.t is None else repr(float(self.t))
        return {"state": self.state, "reason": self.reason, "t": t, "source": self.source}

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any], *, where: str) -> Verdict:
        """A verdict from :meth:`as_record` strings or :meth:`as_dict` data.

        Raises:
            VerdictError: a field missing or malformed (``where`` names the record or file).
        """
        try:
            t = data.get("t")
            t = None if t in (None, "") else float(t)
            return cls(str(data["state"]), str(data["reason"]), t, str(data["source"]))
        except (KeyError, TypeError, ValueError, VerdictError) as err:
            raise VerdictError(f"{where}: not a verdict ({err})") from err


def sidecar_path(bag: str | Path) -> Path:
    """Where the launcher's verdict of ``bag`` (a file or a bag directory) is written."""
    path = Path(bag)
    return path.with_name(path.name + SIDECAR_SUFFIX)


def write_sidecar(bag: str | Path, verdict: Verdict) -> Path:
    """Write ``verdict`` next to ``bag`` (replacing an older one); returns the file."""
    path = sidecar_path(bag)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(verdict.as_dict(), indent=2) + "\n", encoding="utf-8")
    tmp.replace(path)
    return path


def read_sidecar(bag: str | Path) -> Verdict | None:
    """The launcher's verdict of ``bag``, or ``None`` if there is no verdict file.

    Raises:
        VerdictError: The file exists but is not a verdict.
    """
    path = sidecar_path(bag)
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise VerdictError(f"{path}: not a verdict file ({err})") from err
    if not isinstance(data, dict):
        raise VerdictError(f"{path}: not a verdict file (expected a JSON object)")
    return Verdict.from_mapping(data, where=str(path))


def combine(own: Verdict | None, launcher: Verdict | None) -> Verdict | None:
    """The verdict that counts, from the bag's own record and the launcher's file: one that is
    not ``finished`` wins over a ``finished`` one; two that are not are merged (the bag's state
    unless it only says ``stopped``, both reasons, the bag's time); ``None``: neither exists
    (how the run ended is unknown)."""
    if own is None or launcher is None:
        return own or launcher
    if own.finished or launcher.finished:
        return launcher if own.finished and not launcher.finished else own
    return Verdict(
        launcher.state if own.state == "stopped" else own.state,
        f"{own.reason}; launcher: {launcher.reason}",
        own.t if own.t is not None else launcher.t,
        f"{own.source} and {launcher.source}",
    )
