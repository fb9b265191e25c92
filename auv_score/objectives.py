"""Objectives and constraints of a tuning as data (``auv_score/data/objectives.yaml``; pure).

An :class:`Objective` scores one run (lower is better) and names the constraints that make a run
infeasible. Kinds:

* ``eq12``: the paper's Eq. 12 fitness over the metric set (:func:`auv_score.summary.summarize`
  with the caller's :class:`~auv_score.fitness.ScoringOptions`); ``eq12`` without constraints is
  the default of every tuning, so the paper's reproduction is untouched;
* ``terms``: ``sum ln(1 + x_i / scale_i)`` over the terms, each a measure of a signal over the
  whole run: nothing is capped or counted in a band, so the score keeps measuring under noise
  (where Eq. 12's settling times reach the window and its vibration counts count the noise).

Measures (signals: ``e_z`` = z_ref - z [m], ``e_psi`` = the continuous yaw error [rad], both on the
true state; ``stern``, ``rudder`` = the applied fin angles [rad], held over each tick's interval):

* ``rms``: sqrt of the mean of x^2 over the samples [unit of x];
* ``mean_abs_rate``: sum |x[k+1] - x[k]| over the intervals / their duration [unit/s];
* ``limit_share``: share of the intervals with the fin at its limit (|x| >= limit - 1e-9 rad,
  :func:`auv_score.summary.saturation`) [-];
* ``reversals``: reversals of the fin's direction of motion by more than ``hysteresis`` (a new
  extreme must be left by more than that the other way), per second [1/s].

Constraints are measured over the steady window (``window``: the last seconds of the run) and are
violated when above their ``max``. An infeasible run scores ``infeasible_offset + objective +
sum ln(x_i / max_i)`` over the violated constraints: above every feasible run, and still graded,
so a search moves towards feasibility. A relay cycle (what the studies count, ``relay:``) is a
fin at its limit for more than ``relay.at_limit`` of the window while it reverses at least
``relay.reversals`` times a second.

Errors: :class:`~auv_score.errors.ScoringFileError` naming the file and key.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_score.errors import ScoringFileError
from auv_score.fitness import ScoringOptions, yaw_error
from auv_score.metric_set import read_data
from auv_score.summary import RunSummary, saturation, summarize

if TYPE_CHECKING:
    from auv_score.bagdata import RunData

OBJECTIVES_FILE = "objectives.yaml"
DEFAULT_OBJECTIVE = "eq12"
KINDS = ("eq12", "terms")
MEASURES = {
    "rms": ("e_z", "e_psi"),
    "mean_abs_rate": ("stern", "rudder"),
    "limit_share": ("stern", "rudder"),
    "reversals": ("stern", "rudder"),
}
"""Each measure and the signals it applies to."""
FINS = ("stern", "rudder")


@dataclass(frozen=True)
class Term:
    """One term ``ln(1 + x / scale)`` of a ``terms`` objective."""

    name: str
    measure: str
    signal: str
    scale: float
    """The value of x that costs ln 2 [unit]."""
    unit: str


@dataclass(frozen=True)
class Constraint:
    """A measure over the steady window that must stay at or below ``max``."""

    name: str
    measure: str
    signal: str
    max: float
    unit: str
    hysteresis: float = 0.0
    """``reversals``: the move that counts as one [rad]."""
    note: str = ""


@dataclass(frozen=True)
class Objective:
    """One objective of the file."""

    name: str
    kind: str
    terms: tuple[Term, ...]
    constraints: tuple[Constraint, ...]
    note: str = ""


@dataclass(frozen=True)
class Relay:
    """What counts as a relay cycle (module docstring)."""

    at_limit: float
    reversals: float
    """[1/s]"""
    hysteresis: float
    """[rad]"""


@dataclass(frozen=True)
class ObjectiveSet:
    """The objectives file: objectives, constraints, window, offset and the relay rule."""

    source: str
    where: str
    objectives: Mapping[str, Objective]
    constraints: Mapping[str, Constraint]
    window: float
    """The steady window of the constraints [s]."""
    infeasible_offset: float
    relay: Relay

    def get(self, name: str) -> Objective:
        """The objective called ``name``.

        Raises:
            ScoringFileError: no such objective (the message lists them).
        """
        if name not in self.objectives:
            raise ScoringFileError(
                f"{self.where}: no objective {name!r}; known: {', '.join(self.objectives)}"
            )
        return self.objectives[name]

    def digest(self, name: str) -> str:
        """SHA-256 (16 hex digits) of one objective with its constraints, window and offset."""
        obj = self.get(name)
        data = {"objective": asdict(obj), "window": self.window,
                "offset": self.infeasible_offset}  # fmt: skip
        text = json.dumps(data, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _number(value: Any, where: str, *, positive: bool = True) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ScoringFileError(f"{where}: expected a finite number, got {value!r}")
    if positive and value <= 0:
        raise ScoringFileError(f"{where}: expected a number > 0, got {value!r}")
    return float(value)


def _measured(entry: Mapping[str, Any], where: str) -> tuple[str, str]:
    measure, signal = entry.get("measure"), entry.get("signal")
    if measure not in MEASURES:
        raise ScoringFileError(f"{where}.measure = {measure!r}; expected one of {list(MEASURES)}")
    if signal not in MEASURES[measure]:
        raise ScoringFileError(
            f"{where}.signal = {signal!r}; {measure} takes {list(MEASURES[measure])}"
        )
    return str(measure), str(signal)


def _keys(entry: Any, where: str, allowed: set[str], required: set[str]) -> Mapping[str, Any]:
    if not isinstance(entry, Mapping):
        raise ScoringFileError(f"{where}: expected a mapping, got {entry!r}")
    unknown, missing = sorted(set(entry) - allowed), sorted(required - set(entry))
    if unknown or missing:
        raise ScoringFileError(f"{where}: unknown key(s) {unknown} / missing {missing}")
    return entry


def _constraint(name: str, entry: Any, where: str) -> Constraint:
    entry = _keys(entry, where, {"measure", "signal", "max", "unit", "hysteresis", "note"},
                  {"measure", "signal", "max", "unit"})  # fmt: skip
    measure, signal = _measured(entry, where)
    if measure not in ("limit_share", "reversals"):
        raise ScoringFileError(f"{where}.measure: a constraint is a limit_share or reversals")
    hyst = _number(entry.get("hysteresis", 0.0), f"{where}.hysteresis", positive=False)
    if measure == "reversals" and hyst <= 0:
        raise ScoringFileError(f"{where}.hysteresis: reversals need a hysteresis > 0 [rad]")
    return Constraint(name, measure, signal, _number(entry["max"], f"{where}.max"),
                      str(entry["unit"]), hyst, str(entry.get("note", "")))  # fmt: skip


def _term(entry: Any, where: str) -> Term:
    entry = _keys(entry, where, {"name", "measure", "signal", "scale", "unit"},
                  {"name", "measure", "signal", "scale", "unit"})  # fmt: skip
    measure, signal = _measured(entry, where)
    if measure not in ("rms", "mean_abs_rate"):
        raise ScoringFileError(f"{where}.measure: a term is an rms or a mean_abs_rate")
    return Term(str(entry["name"]), measure, signal, _number(entry["scale"], f"{where}.scale"),
                str(entry["unit"]))  # fmt: skip


def parse_objectives(data: Mapping[str, Any], where: str) -> ObjectiveSet:
    """An :class:`ObjectiveSet` from the file's mapping (``where`` names the file).

    Raises:
        ScoringFileError: a missing, unknown or bad key (naming ``where`` and the key).
    """
    data = _keys(data, where, {"source", "note", "infeasible_offset", "window", "relay",
                               "objectives", "constraints"},
                 {"source", "infeasible_offset", "window", "relay", "objectives",
                  "constraints"})  # fmt: skip
    cons_raw = data["constraints"]
    if not isinstance(cons_raw, Mapping):
        raise ScoringFileError(f"{where}: constraints: expected a mapping")
    constraints = {str(k): _constraint(str(k), v, f"{where}: constraints.{k}")
                   for k, v in cons_raw.items()}  # fmt: skip
    objs_raw = data["objectives"]
    if not isinstance(objs_raw, Mapping) or DEFAULT_OBJECTIVE not in objs_raw:
        raise ScoringFileError(f"{where}: objectives: a mapping with {DEFAULT_OBJECTIVE!r}")
    objectives = {}
    for name, entry in objs_raw.items():
        here = f"{where}: objectives.{name}"
        entry = _keys(entry, here, {"kind", "note", "terms", "constraints"},
                      {"kind", "constraints"})  # fmt: skip
        kind = entry["kind"]
        if kind not in KINDS:
            raise ScoringFileError(f"{here}.kind = {kind!r}; expected one of {list(KINDS)}")
        raw_terms = entry.get("terms", [])
        if kind == "terms" and (not isinstance(raw_terms, Sequence) or not raw_terms):
            raise ScoringFileError(f"{here}.terms: a terms objective needs a list of terms")
        if kind == "eq12" and raw_terms:
            raise ScoringFileError(f"{here}.terms: an eq12 objective has no terms")
        terms = tuple(_term(t, f"{here}.terms[{i}]") for i, t in enumerate(raw_terms))
        names = entry["constraints"]
        if not isinstance(names, Sequence) or isinstance(names, str):
            raise ScoringFileError(f"{here}.constraints: expected a list of constraint names")
        missing = [n for n in names if n not in constraints]
        if missing:
            raise ScoringFileError(f"{here}.constraints: unknown {missing}")
        objectives[str(name)] = Objective(str(name), str(kind), terms,
                                          tuple(constraints[n] for n in names),
                                          str(entry.get("note", "")))  # fmt: skip
    relay = _keys(data["relay"], f"{where}: relay", {"at_limit", "reversals", "hysteresis"},
                  {"at_limit", "reversals", "hysteresis"})  # fmt: skip
    rule = [
        _number(relay[k], f"{where}: relay.{k}") for k in ("at_limit", "reversals", "hysteresis")
    ]
    return ObjectiveSet(
        source=str(data["source"]),
        where=where,
        objectives=objectives,
        constraints=constraints,
        window=_number(data["window"], f"{where}: window"),
        infeasible_offset=_number(data["infeasible_offset"], f"{where}: infeasible_offset"),
        relay=Relay(*rule),
    )


@cache
def _load(path: str | None) -> ObjectiveSet:
    where, data = read_data(OBJECTIVES_FILE, path)
    return parse_objectives(data, where)


def load_objectives(path: str | Path | None = None) -> ObjectiveSet:
    """The objectives file (default: the packaged ``auv_score/data/objectives.yaml``)."""
    return _load(None if path is None else str(path))


# -- measures --------------------------------------------------------------------------------------
def reversals(x: np.ndarray, hysteresis: float) -> int:
    """Reversals of the direction of motion of ``x`` by more than ``hysteresis`` (NaN skipped).

    The first move by more than ``hysteresis`` from the running extremes sets the direction; a
    reversal is counted each time ``x`` then leaves its latest extreme by more than that the
    other way.
    """
    values = x[np.isfinite(x)].tolist()
    if len(values) < 2:
        return 0
    count, direction = 0, 0
    lo = hi = extreme = values[0]
    for v in values[1:]:
        if direction == 0:
            lo, hi = min(lo, v), max(hi, v)
            if v - lo > hysteresis:
                direction, extreme = 1, v
            elif hi - v > hysteresis:
                direction, extreme = -1, v
        elif (v - extreme) * direction > 0:
            extreme = v
        elif (extreme - v) * direction > hysteresis:
            count, direction, extreme = count + 1, -direction, v
    return count


@dataclass(frozen=True)
class _Signals:
    t: np.ndarray
    values: dict[str, np.ndarray]
    fin_limit: float

    def measure(self, measure: str, signal: str, *, since: float | None = None,
                hysteresis: float = 0.0) -> float:  # fmt: skip
        t, x = self.t, self.values[signal]
        if measure == "rms":
            keep = np.isfinite(x) & (t >= since if since is not None else True)
            return float(np.sqrt(np.mean(x[keep] ** 2))) if keep.any() else math.nan
        if measure == "limit_share":
            return saturation(t, x, self.fin_limit, since=since)[1] / 100.0
        start = 0 if since is None else int(np.searchsorted(t, since))
        seg, span = x[start:-1], float(t[-1] - t[start])  # fins: the last sample is padding
        if span <= 0:
            return math.nan
        if measure == "mean_abs_rate":
            return float(np.nansum(np.abs(np.diff(seg)))) / span
        return reversals(seg, hysteresis) / span


def _signals(run: RunData, fin_limit: float) -> _Signals:
    e_z = run.depth_ref - run.state[:, 2]
    e_psi = yaw_error(run.yaw_ref, run.state[:, 5])
    values = {"e_z": e_z, "e_psi": e_psi, "stern": run.stern, "rudder": run.rudder}
    return _Signals(run.t, values, fin_limit)


@dataclass(frozen=True)
class ObjectiveResult:
    """One run scored by one objective."""

    objective: str
    value: float
    """What a tuning minimises: ``raw`` if feasible, else the penalised value (module doc)."""
    raw: float
    """The objective's own value (Eq. 12 fitness, or the sum of the terms)."""
    feasible: bool
    terms: dict[str, float]
    """``terms`` objectives: each term's measured x [its unit]."""
    constraints: dict[str, float]
    """Every constraint of the file, measured [its unit] (whether the objective uses it or not)."""
    violations: tuple[str, ...]
    """The objective's constraints above their max, by name, in file order."""
    relay: tuple[str, ...]
    """Fins in a relay cycle (``stern``, ``rudder``)."""
    eq12: float
    """The run's Eq. 12 fitness (whatever the objective)."""

    def describe(self) -> str:
        """One line: value, and the violated constraints with their values and limits."""
        if self.feasible:
            return f"{self.objective} {self.raw:.6g} (feasible)"
        return f"{self.objective} {self.raw:.6g}, infeasible: " + ", ".join(self.violations)

    def as_dict(self) -> dict[str, Any]:
        """Plain data (results files)."""
        return asdict(self)


def score_run(
    run: RunData,
    objective: str = DEFAULT_OBJECTIVE,
    *,
    options: ScoringOptions | None = None,
    summary: RunSummary | None = None,
    fin_limit: float = FIN_LIMIT_DEFAULT,
    objectives: ObjectiveSet | None = None,
) -> ObjectiveResult:
    """Score a finished run by ``objective`` of ``objectives`` (default: the packaged file).

    ``summary``: the run's :func:`~auv_score.summary.summarize` with ``options`` when the caller
    has it (its fitness is the Eq. 12 value).

    Raises:
        ScoringFileError: unknown objective.
        SignalError: the run cannot be scored (non-finite, too short).
    """
    oset = objectives if objectives is not None else load_objectives()
    obj = oset.get(objective)
    if summary is None:
        summary = summarize(run, options=options, fin_limit=fin_limit)
    sig = _signals(run, fin_limit)
    since = float(run.t[-1]) - oset.window
    measured = {c.name: sig.measure(c.measure, c.signal, since=since, hysteresis=c.hysteresis)
                for c in oset.constraints.values()}  # fmt: skip
    terms = {t.name: sig.measure(t.measure, t.signal) for t in obj.terms}
    if obj.kind == "eq12":
        raw = float(summary.fitness)
    else:
        raw = float(sum(math.log1p(terms[t.name] / t.scale) for t in obj.terms))
    bad = [c for c in obj.constraints if not measured[c.name] <= c.max]
    value = raw
    if bad:
        excess = sum(math.log(measured[c.name] / c.max) if measured[c.name] > 0 else 0.0
                     for c in bad)  # fmt: skip
        value = oset.infeasible_offset + raw + excess
    r = oset.relay
    relay = tuple(
        fin for fin in FINS
        if sig.measure("limit_share", fin, since=since) > r.at_limit
        and sig.measure("reversals", fin, since=since, hysteresis=r.hysteresis) >= r.reversals
    )  # fmt: skip
    return ObjectiveResult(obj.name, value, raw, not bad, terms, measured,
                           tuple(c.name for c in bad), relay, float(summary.fitness))  # fmt: skip
