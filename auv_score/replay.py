"""Replay scoring: how far a replayed controller's commands are from the recorded ones.

An open-loop replay bag (``auv-tuner replay``, :mod:`auv_bag.replay`) holds the source run as
recorded and, beside it, the replayed commands (``/replay/fins/rudder_cmd`` next to
``/fins/rudder_cmd``; the ``auv_bag/replay`` record names the pairs). For each fin,
:func:`compare_replay` matches the two command streams by stamp and gives the difference
(replayed - recorded) over the matched ticks: RMS and max [deg], the time it exceeds a threshold
[s, matched ticks times the tick period], how many ticks are bit for bit equal, and for each
stream the commands at the fin limit (``|u| >= limit - SAT_TOL``) and the reversals (sign changes
of the tick-to-tick step, steps under :data:`REVERSAL_STEP` ignored). The Eq. 12 score of the
bag is the source run's (its odometry, references and applied fins are the recorded ones); the
score command prints both.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from auv_bag import open_bag
from auv_contract.interface import FIN_LIMIT_DEFAULT, FIN_RUDDER, FIN_STERN
from auv_score.bagdata import _columns
from auv_score.summary import SAT_TOL

__all__ = [
    "DEFAULT_THRESHOLD_DEG",
    "REPLAY_RECORD",
    "REVERSAL_STEP",
    "FinComparison",
    "ReplayComparison",
    "compare_replay",
    "format_comparison",
    "reversals",
]

REPLAY_RECORD = "auv_bag/replay"
"""The replay bag's metadata record (``auv_bag.replay.REPLAY_METADATA``)."""
DEFAULT_THRESHOLD_DEG = 0.1
"""Default threshold of the time above it [deg]."""
REVERSAL_STEP = math.radians(0.01)
"""Command steps smaller than this [rad per tick] do not count as a reversal."""
_JOINTS = {"rudder": FIN_RUDDER, "stern": FIN_STERN}


def reversals(angle: np.ndarray, step: float = REVERSAL_STEP) -> int:
    """Sign changes of a fin signal's tick-to-tick step (steps under ``step`` [rad] ignored)."""
    steps = np.diff(angle[np.isfinite(angle)])
    signs = np.sign(steps[np.abs(steps) > step])
    return int(np.count_nonzero(np.diff(signs)))


@dataclass(frozen=True)
class FinComparison:
    """Replayed against recorded commands of one fin."""

    fin: str
    replayed_topic: str
    recorded_topic: str
    ticks: int
    """Ticks with both a replayed and a recorded command [1]."""
    replayed_only: int
    """Replayed commands at stamps without a recorded one [1]."""
    recorded_only: int
    """Recorded commands at stamps without a replayed one [1]."""
    identical: int
    """Matched ticks whose commands are bit for bit equal [1]."""
    rms_deg: float
    """RMS of replayed - recorded over the matched ticks [deg] (NaN: none matched)."""
    max_deg: float
    """Largest |replayed - recorded| [deg] (NaN: none matched)."""
    threshold_deg: float
    above_s: float
    """Time with |replayed - recorded| > threshold [s]: such ticks times the tick period."""
    saturated_replayed: int
    """Replayed commands at or beyond the fin limit [1]."""
    saturated_recorded: int
    reversals_replayed: int
    """Direction reversals of the replayed command [1] (:func:`reversals`)."""
    reversals_recorded: int

    @property
    def bit_for_bit(self) -> bool:
        """Every recorded command was replayed, and every one equals it bit for bit."""
        return self.ticks > 0 and self.identical == self.ticks and not self.recorded_only


@dataclass(frozen=True)
class ReplayComparison:
    """The replay of one bag."""

    bag: str
    source: str
    """The bag that was replayed (from the replay record; ``""`` if unknown)."""
    state: str
    """How the replay ended (``finished``, ``fault``, or ``""`` if unknown)."""
    fins: tuple[FinComparison, ...]

    def as_dict(self) -> dict[str, Any]:
        return {
            "bag": self.bag,
            "source": self.source,
            "state": self.state,
            "fins": [{**asdict(f), "bit_for_bit": f.bit_for_bit} for f in self.fins],
        }


def _pairs(record: dict[str, str] | None, names: set[str]) -> dict[str, tuple[str, str]]:
    """``fin -> (replayed topic, recorded topic)`` from the record, else from the topic names."""
    if record is not None:
        found = {}
        for key, value in record.items():
            if key.startswith("pair.") and len(value.split()) == 2:
                replayed, recorded = value.split()
                found[key[5:]] = (replayed, recorded)
        return found
    return {
        fin: (f"/replay/fins/{fin}_cmd", f"/fins/{fin}_cmd")
        for fin in _JOINTS
        if f"/replay/fins/{fin}_cmd" in names
    }


def _fin(bag: Any, fin: str, replayed: str, recorded: str, threshold_deg: float,
         limit: float) -> FinComparison:  # fmt: skip
    joint = (_JOINTS.get(fin, fin),)
    counts = {t.name: t.message_count for t in bag.topics}
    present = [t for t in (replayed, recorded) if counts.get(t)]
    tables = bag.tables(present)
    empty = (np.empty(0, np.int64), np.empty((0, 1)))
    rep = _columns(bag, tables[replayed], joint, generic=False) if replayed in tables else empty
    rec = _columns(bag, tables[recorded], joint, generic=False) if recorded in tables else empty
    common, ia, ib = np.intersect1d(rep[0], rec[0], return_indices=True)
    a, b = rep[1][ia, 0], rec[1][ib, 0]
    diff = a - b
    step = float(np.median(np.diff(common))) * 1e-9 if len(common) > 1 else 0.0
    above = int(np.count_nonzero(np.abs(diff) > math.radians(threshold_deg)))
    ok = np.isfinite(diff)
    return FinComparison(
        fin=fin, replayed_topic=replayed, recorded_topic=recorded, ticks=len(common),
        replayed_only=len(rep[0]) - len(common), recorded_only=len(rec[0]) - len(common),
        identical=int(np.count_nonzero(a.view(np.int64) == b.view(np.int64))),
        rms_deg=math.degrees(float(np.sqrt(np.mean(diff[ok] ** 2)))) if ok.any() else math.nan,
        max_deg=math.degrees(float(np.max(np.abs(diff[ok])))) if ok.any() else math.nan,
        threshold_deg=threshold_deg, above_s=above * step,
        saturated_replayed=int(np.count_nonzero(np.abs(rep[1][:, 0]) >= limit - SAT_TOL)),
        saturated_recorded=int(np.count_nonzero(np.abs(rec[1][:, 0]) >= limit - SAT_TOL)),
        reversals_replayed=reversals(rep[1][:, 0]), reversals_recorded=reversals(rec[1][:, 0]),
    )  # fmt: skip


def compare_replay(
    path: str | Path,
    *,
    threshold_deg: float = DEFAULT_THRESHOLD_DEG,
    limit: float = FIN_LIMIT_DEFAULT,
) -> ReplayComparison | None:
    """The replayed-against-recorded figures of a replay bag, ``None`` for any other bag.

    Args:
        path: The bag.
        threshold_deg: Threshold of the time above it [deg].
        limit: Fin limit [rad] of the saturation counts.

    Raises:
        BagError: The bag cannot be read, or a command topic is not ``JointState``.
    """
    bag = open_bag(path)
    names = {t.name for t in bag.topics}
    record = bag.metadata_record(REPLAY_RECORD)
    pairs = _pairs(record, names)
    if not pairs:
        return None
    fins = tuple(
        _fin(bag, fin, rep, rec, threshold_deg, limit) for fin, (rep, rec) in pairs.items()
    )
    record = record or {}
    return ReplayComparison(str(path), record.get("source", ""), record.get("state", ""), fins)


def format_comparison(c: ReplayComparison, label: str) -> list[str]:
    """The replay lines of the score table for one bag."""
    head = f"replay of {Path(c.source).name if c.source else 'a bag'} in {label}"
    lines = [head + (f" ({c.state})" if c.state and c.state != "finished" else "") + ":"]
    for f in c.fins:
        same = "bit for bit" if f.bit_for_bit else f"{f.identical} of {f.ticks} equal"
        lines.append(
            f"  {f.fin:7} {f.ticks} ticks ({same}): replayed - recorded RMS {f.rms_deg:.4g} deg, "
            f"max {f.max_deg:.4g} deg, above {f.threshold_deg:g} deg {f.above_s:.2f} s; "
            f"at the limit {f.saturated_replayed} / {f.saturated_recorded}, reversals "
            f"{f.reversals_replayed} / {f.reversals_recorded} (replayed / recorded)"
        )
        if f.replayed_only or f.recorded_only:
            lines.append(
                f"  {'':7} unmatched: {f.replayed_only} replayed, {f.recorded_only} recorded"
            )
    return lines
