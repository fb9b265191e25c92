"""The metric set as data: names, order, units, measurement, targets (``data/metrics.yaml``).

Pure yaml/numpy (no rclpy). :func:`load_metric_set` reads a metric file (default: the packaged
``auv_score/data/metrics.yaml``); each entry names a metric, its unit, how it is measured
(``kind`` on a ``signal``), where it is defined and whether it is one of the paper's Eq. 12 terms.
The target of a paper metric is read from the paper's Table A2 file (``paper_targets``, kept with
its own ``source:``); any other metric carries its own ``target: {value, source}``, so a metric the
paper does not have needs no invented paper value. :class:`Metrics` is the measured record: a
read-only mapping keyed by the set's names, in the set's order. :attr:`MetricSet.version` (count
and a hash of names, units, measurement and targets) is written into results files; files of
another version are refused, not misread.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from functools import cache
from importlib.resources import files
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from auv_contract.yamlfile import YamlFileError, parse_yaml, read_text_file
from auv_score.errors import MetricsError, ScoringFileError

if TYPE_CHECKING:
    from numpy.typing import NDArray

METRICS_FILE = "metrics.yaml"
SIGNAL_UNITS = {"p": "rad/s", "q": "rad/s", "r": "rad/s", "e_z": "m", "e_psi": "rad"}
"""Signals a metric can be measured on, with their units."""
KIND_UNITS = {"oscillation_count": "1", "settling_time": "s", "itae": "{signal}*s^2"}
"""Measurement kinds and the unit each gives (``{signal}``: the signal's unit)."""


def read_data(name: str, path: str | Path | None) -> tuple[str, dict[str, Any]]:
    """``(where, mapping)`` of a data file (packaged ``auv_score/data/<name>`` if ``path`` is None).

    Raises:
        ScoringFileError: unreadable, malformed, or no ``source:`` string.
    """
    where = str(path) if path is not None else f"auv_score/data/{name}"
    try:
        source = Path(path) if path is not None else files("auv_score") / "data" / name
        data = parse_yaml(read_text_file(source, where=where), where=where)
    except YamlFileError as err:
        raise ScoringFileError(str(err)) from err
    if not isinstance(data, dict) or not isinstance(data.get("source"), str):
        raise ScoringFileError(f"{where}: expected a mapping with a 'source:' string")
    return where, data


@dataclass(frozen=True)
class MetricSpec:
    """One metric of the set (one entry of the metric file).

    Attributes:
        name: Metric name, e.g. ``"p_ts"``.
        unit: Unit of the value, e.g. ``"s"`` (``"1"`` for counts).
        kind: ``oscillation_count`` | ``settling_time`` | ``itae``.
        signal: ``p`` | ``q`` | ``r`` [rad/s] | ``e_z`` [m] | ``e_psi`` [rad].
        paper: One of the paper's Eq. 12 terms (target from Table A2, value in Table 4).
        target: The target x0 [unit], > 0.
        target_source: Where the target comes from (a file, or the entry's ``source``).
        definition: Where the measurement is defined (document section, function).
    """

    name: str
    unit: str
    kind: str
    signal: str
    paper: bool
    target: float
    target_source: str
    definition: str


class Metrics(Mapping[str, float]):
    """Measured (or target, or reported) values keyed by metric name, in metric-set order.

    Args:
        values: ``{name: number}``; every value a finite number >= 0.
        metric_set: The set the names belong to (default: the packaged set).
        partial: Allow a subset of the names (the paper's Table 4 rows lack non-paper metrics).

    Raises:
        MetricsError: unknown or (unless ``partial``) missing names, or a bad value.
    """

    __slots__ = ("_set", "_values")

    def __init__(
        self,
        values: Mapping[str, Any],
        metric_set: MetricSet | None = None,
        *,
        partial: bool = False,
    ) -> None:
        ms = metric_set if metric_set is not None else default_metric_set()
        unknown = [k for k in values if k not in ms.names]
        missing = [n for n in ms.names if n not in values]
        if unknown or (missing and not partial):
            raise MetricsError(
                f"metrics are missing {missing} / have unknown {unknown}; expected "
                f"{list(ms.names)} (metric set {ms.version})"
            )
        out = {}
        for name in ms.names:
            if name not in values:
                continue
            value = values[name]
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise MetricsError(f"{name} = {value!r}: expected a number")
            if not (math.isfinite(value) and value >= 0.0):
                raise MetricsError(f"{name} = {value!r}: expected a finite number >= 0")
            out[name] = float(value)
        self._set, self._values = ms, out

    def __getitem__(self, name: str) -> float:
        return self._values[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        return f"Metrics({self._values!r})"

    @property
    def metric_set(self) -> MetricSet:
        """The metric set the names belong to."""
        return self._set

    def names(self) -> tuple[str, ...]:
        """The names held, in metric-set order."""
        return tuple(self._values)

    def as_array(self) -> NDArray[np.float64]:
        """The values in metric-set order."""
        return np.array(list(self._values.values()), dtype=float)

    def replace(self, **changes: float) -> Metrics:
        """A copy with some values changed (names must exist)."""
        partial = len(self) < len(self._set.specs)
        return Metrics({**self._values, **changes}, self._set, partial=partial)


@dataclass(frozen=True)
class MetricSet:
    """An ordered set of metrics with their targets (from :func:`load_metric_set`).

    Attributes:
        specs: The metrics in order (the order of the fitness sum and of every table).
        where: The metric file it was read from.
        paper_file: The Table A2 file the paper metrics' targets were read from.
    """

    specs: tuple[MetricSpec, ...]
    where: str
    paper_file: str

    @property
    def names(self) -> tuple[str, ...]:
        """Metric names in order."""
        return tuple(s.name for s in self.specs)

    @property
    def paper_names(self) -> tuple[str, ...]:
        """Names of the paper's Eq. 12 metrics, in order."""
        return tuple(s.name for s in self.specs if s.paper)

    @property
    def units(self) -> dict[str, str]:
        """Unit by metric name."""
        return {s.name: s.unit for s in self.specs}

    @property
    def version(self) -> str:
        """``m<count>-<12 hex>``: count and SHA-256 of names, units, measurement and targets."""
        data = [[s.name, s.unit, s.kind, s.signal, s.target] for s in self.specs]
        digest = hashlib.sha256(json.dumps(data, separators=(",", ":")).encode()).hexdigest()
        return f"m{len(self.specs)}-{digest[:12]}"

    def targets(self) -> Metrics:
        """The targets x0 as a record."""
        return Metrics({s.name: s.target for s in self.specs}, self)

    def with_paper_targets(self, path: str | Path) -> MetricSet:
        """The set with the paper metrics' targets read from another Table A2 file.

        Raises:
            ScoringFileError: naming the file and key.
        """
        where, values = read_paper_targets(path, {s.name: s.unit for s in self.specs if s.paper})
        return _with_targets(self.specs, self.where, where, values)


def _text(entry: dict[str, Any], key: str, where: str, label: str) -> str:
    value = entry.get(key)
    if not isinstance(value, str) or not value:
        raise ScoringFileError(f"{where}: '{label}.{key}' must be a non-empty string")
    return value


def _spec(entry: Any, where: str, index: int) -> MetricSpec:
    """One checked metric entry; a paper metric's target is left at NaN (from Table A2 later)."""
    label = f"metrics[{index}]"
    if not isinstance(entry, dict):
        raise ScoringFileError(f"{where}: '{label}' must be a mapping")
    name = _text(entry, "name", where, label)
    label = f"metrics.{name}"
    known = {"name", "paper", "unit", "kind", "signal", "target", "definition"}
    if set(entry) - known:
        raise ScoringFileError(f"{where}: '{label}' has unknown keys {sorted(set(entry) - known)}")
    kind, signal = _text(entry, "kind", where, label), _text(entry, "signal", where, label)
    if kind not in KIND_UNITS:
        raise ScoringFileError(f"{where}: '{label}.kind' {kind!r} is not one of {list(KIND_UNITS)}")
    if signal not in SIGNAL_UNITS:
        raise ScoringFileError(
            f"{where}: '{label}.signal' {signal!r} is not one of {list(SIGNAL_UNITS)}"
        )
    unit = _text(entry, "unit", where, label)
    expected = KIND_UNITS[kind].format(signal=SIGNAL_UNITS[signal])
    if unit != expected:
        raise ScoringFileError(f"{where}: '{label}' has unit {unit!r}, expected {expected!r}")
    paper, target = entry.get("paper"), entry.get("target")
    if not isinstance(paper, bool):
        raise ScoringFileError(f"{where}: '{label}.paper' must be true or false")
    definition = _text(entry, "definition", where, label)
    if paper:
        if target is not None:
            raise ScoringFileError(
                f"{where}: '{label}' is a paper metric: its target is in Table A2, not here"
            )
        return MetricSpec(name, unit, kind, signal, True, math.nan, "", definition)
    if not isinstance(target, dict) or set(target) != {"value", "source"}:
        raise ScoringFileError(f"{where}: '{label}.target' must be {{value: .., source: ..}}")
    return MetricSpec(name, unit, kind, signal, False, target["value"], str(target["source"]),
                      definition)  # fmt: skip


def read_paper_targets(
    path: str | Path | None, units: Mapping[str, str], *, name: str = "table_a2_targets.yaml"
) -> tuple[str, dict[str, Any]]:
    """``(where, {metric: x0})`` of the paper metrics from a Table A2 file (entries {value, unit}).

    Args:
        path: The Table A2 file; None = the packaged ``auv_score/data/<name>``.
        units: Unit by paper metric name; entries of other names are ignored.
        name: Packaged file name when ``path`` is None.

    Raises:
        ScoringFileError: naming the file and key.
    """
    where, data = read_data(name, path)
    table = data.get("targets")
    if not isinstance(table, dict):
        raise ScoringFileError(f"{where}: 'targets' must be a mapping of metric entries")
    missing = [n for n in units if n not in table]
    if missing:
        raise ScoringFileError(
            f"{where}: 'targets' is missing {missing}; the metric set needs {list(units)}"
        )
    out = {}
    for metric, unit in units.items():
        entry = table[metric]
        if not isinstance(entry, dict) or "value" not in entry:
            raise ScoringFileError(f"{where}: 'targets.{metric}' must be {{value: .., unit: ..}}")
        if entry.get("unit") != unit:
            raise ScoringFileError(
                f"{where}: 'targets.{metric}' has unit {entry.get('unit')!r}, expected {unit!r}"
            )
        out[metric] = entry["value"]
    return where, out


def _with_targets(
    specs: tuple[MetricSpec, ...], where: str, paper_where: str, paper: Mapping[str, Any]
) -> MetricSet:
    """The set with the paper targets filled in, every target checked (finite, > 0)."""
    for s in specs:
        value = paper[s.name] if s.paper else s.target
        origin = paper_where if s.paper else where
        label = "targets" if s.paper else f"metrics.{s.name}.target"
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ScoringFileError(f"{origin}: '{label}': {s.name} = {value!r}: expected a number")
        if not (math.isfinite(value) and value >= 0.0):
            raise ScoringFileError(
                f"{origin}: '{label}': {s.name} = {value!r}: expected a finite number >= 0"
            )
        if value == 0.0:
            raise ScoringFileError(f"{origin}: '{label}.{s.name}' must be > 0")
    filled = tuple(
        MetricSpec(s.name, s.unit, s.kind, s.signal, s.paper,
                   float(paper[s.name] if s.paper else s.target),
                   paper_where if s.paper else s.target_source, s.definition)
        for s in specs
    )  # fmt: skip
    return MetricSet(filled, where, paper_where)


def load_metric_set(path: str | Path | None = None) -> MetricSet:
    """Read a metric file (default: the packaged ``auv_score/data/metrics.yaml``, read once).

    ``paper_targets`` names the Table A2 file, next to the metric file (packaged:
    ``auv_score/data``).

    Raises:
        ScoringFileError: naming the file and key.
    """
    return default_metric_set() if path is None else _load(Path(path))


@cache
def default_metric_set() -> MetricSet:
    """The packaged metric set."""
    return _load(None)


def _load(path: Path | None) -> MetricSet:
    where, data = read_data(METRICS_FILE, path)
    entries = data.get("metrics")
    if not isinstance(entries, list) or not entries:
        raise ScoringFileError(f"{where}: 'metrics' must be a non-empty list of metric entries")
    specs = tuple(_spec(e, where, i) for i, e in enumerate(entries))
    names = [s.name for s in specs]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ScoringFileError(f"{where}: metric {dup[0]!r} is listed twice")
    paper_file = data.get("paper_targets")
    units = {s.name: s.unit for s in specs if s.paper}
    if not units:
        return _with_targets(specs, where, "", {})
    if not isinstance(paper_file, str) or not paper_file:
        raise ScoringFileError(f"{where}: 'paper_targets' must name the Table A2 file")
    table = None if path is None else path.parent / paper_file
    paper_where, values = read_paper_targets(table, units, name=paper_file)
    return _with_targets(specs, where, paper_where, values)
