"""The paper's Eq. 12 fitness: eight response metrics and ``F = sum ln(1 + x_i / x0_i)``.

Pure numpy/yaml (no rclpy). :func:`compute_metrics` turns one closed-loop record (body rates and
tracking errors on a common time grid) into :class:`Metrics`; :func:`fitness` scores them against
the Table A2 targets from :func:`load_targets`. Every choice the paper leaves open is a field of
:class:`ScoringOptions` with a documented default.

The log is the natural log: it reproduces all three Table 4 fitness values (6.83, 8.39, 7.92) from
the Table 4 metrics and the Table A2 targets; ``log10`` would give about 2.97 / 3.65 / 3.44.
"""

from __future__ import annotations

import math
from dataclasses import astuple, dataclass, fields
from importlib.resources import files
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from auv_contract.paramspec import ConfigError, check_ranges, param
from auv_contract.yamlfile import YamlFileError, parse_yaml
from tuner.scoring.metrics import (
    BAND_BASES,
    OSCILLATION_MODES,
    SignalError,
    itae,
    oscillation_count,
    settling_band,
    settling_time,
)

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

TARGETS_FILE = "table_a2_targets.yaml"
TABLE4_FILE = "table4_paper.yaml"


class MetricsError(ValueError):
    """A metric or target value is not a finite number >= 0 (targets: > 0)."""


class ScoringFileError(ConfigError):
    """A scoring data file (targets, paper table) is missing, malformed or has a bad value."""


@dataclass(frozen=True)
class Metrics:
    """The eight Eq. 12 quantities, in the paper's order (also used for the Table A2 targets).

    Attributes:
        p_vibration: Oscillation count of the roll rate p [1].
        q_vibration: Oscillation count of the pitch rate q [1].
        r_vibration: Oscillation count of the yaw rate r [1].
        p_ts: Settling time of p after ``t0`` [s].
        q_ts: Settling time of q after ``t0`` [s].
        r_ts: Settling time of r after ``t0`` [s].
        z_itae: ITAE of the depth error e_z [m s^2].
        psi_itae: ITAE of the yaw error e_psi [rad s^2, or deg s^2 with ``yaw_itae_unit="deg"``].
    """

    p_vibration: float
    q_vibration: float
    r_vibration: float
    p_ts: float
    q_ts: float
    r_ts: float
    z_itae: float
    psi_itae: float

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise MetricsError(f"{f.name} = {value!r}: expected a number")
            if not (math.isfinite(value) and value >= 0.0):
                raise MetricsError(f"{f.name} = {value!r}: expected a finite number >= 0")
            object.__setattr__(self, f.name, float(value))

    def as_array(self) -> NDArray[np.float64]:
        """The eight values in Eq. 12 order."""
        return np.array(astuple(self), dtype=float)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """Field names in Eq. 12 order."""
        return tuple(f.name for f in fields(cls))


METRIC_UNITS: dict[str, str] = {
    "p_vibration": "1",
    "q_vibration": "1",
    "r_vibration": "1",
    "p_ts": "s",
    "q_ts": "s",
    "r_ts": "s",
    "z_itae": "m*s^2",
    "psi_itae": "rad*s^2",
}


@dataclass(frozen=True, kw_only=True)
class ScoringOptions:
    """How a record is turned into :class:`Metrics` (every open reading of Eq. 12 is a field)."""

    t0: float = param(0.0, "Manoeuvre start (command time); metrics use t >= t0", unit="s", lo=0.0)
    t_end: float = param(0.0, "End of the scoring window; 0 = end of the record", unit="s", lo=0.0)
    steady_window: float = param(
        10.0, "Window T_w at the end of the scoring window for the steady value", unit="s", lo=1e-3
    )
    band_fraction: float = param(
        0.05, "Settling band half-width relative to the band basis (0.05 = +-5 %)", lo=1e-4, hi=0.5
    )
    band_floor: float = param(
        1e-6, "Smallest settling band half-width, for constant signals", unit="rad/s", lo=0.0
    )
    band_basis: str = param(
        "max",
        "Band scale: max(|x_ss|, max|x - x_ss|) | |x_ss| | max|x - x_ss|",
        choices=BAND_BASES,
    )
    oscillation_mode: str = param(
        "crossings",
        "Count hysteresis crossings of x_ss, or half of them",
        choices=OSCILLATION_MODES,
    )
    itae_horizon: float = param(
        0.0, "ITAE integrates over [t0, t0 + horizon]; 0 = to the window end", unit="s", lo=0.0
    )
    yaw_itae_unit: str = param(
        "rad", "Unit of e_psi inside the yaw ITAE (input is always rad)", choices=("rad", "deg")
    )

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.t_end and self.t_end - self.t0 < self.steady_window:
            raise ConfigError(
                f"t_end = {self.t_end} s leaves less than steady_window = {self.steady_window} s"
                f" after t0 = {self.t0} s"
            )

    def window_end(self) -> float | None:
        """``t_end`` [s], or None for the end of the record."""
        return self.t_end or None


def compute_metrics(
    t: ArrayLike,
    p: ArrayLike,
    q: ArrayLike,
    r: ArrayLike,
    e_z: ArrayLike,
    e_psi: ArrayLike,
    options: ScoringOptions | None = None,
) -> Metrics:
    """The Eq. 12 metrics of one closed-loop record.

    Args:
        t: Sample times [s], strictly increasing, shared by all signals.
        p: Roll rate [rad/s].
        q: Pitch rate [rad/s].
        r: Yaw rate [rad/s].
        e_z: Depth error z_ref - z [m].
        e_psi: Yaw error [rad], continuous (see :func:`yaw_error` for a ramped reference).
        options: Scoring choices; default :class:`ScoringOptions`.

    Raises:
        SignalError: a signal is empty, too short, non-finite or mismatched with ``t``.
    """
    return compute_report(t, p, q, r, e_z, e_psi, options).metrics


@dataclass(frozen=True)
class MetricsReport:
    """:class:`Metrics` plus what the eight numbers hide.

    Attributes:
        metrics: The Eq. 12 metrics.
        unsettled: Names of the rates (``"p"``, ``"q"``, ``"r"``) still outside their band at the
            end; their settling time is the window length.
    """

    metrics: Metrics
    unsettled: tuple[str, ...]


def compute_report(
    t: ArrayLike,
    p: ArrayLike,
    q: ArrayLike,
    r: ArrayLike,
    e_z: ArrayLike,
    e_psi: ArrayLike,
    options: ScoringOptions | None = None,
) -> MetricsReport:
    """Like :func:`compute_metrics`, also reporting which rates did not settle."""
    opt = options if options is not None else ScoringOptions()
    end = opt.window_end()
    band_kw = {
        "window": opt.steady_window,
        "fraction": opt.band_fraction,
        "floor": opt.band_floor,
        "basis": opt.band_basis,
    }
    counts, times, unsettled = [], [], []
    for name, x in (("p", p), ("q", q), ("r", r)):
        band = settling_band(t, x, t0=opt.t0, t_end=end, **band_kw)
        settle = settling_time(t, x, t0=opt.t0, t_end=end, band=band)
        counts.append(
            oscillation_count(t, x, mode=opt.oscillation_mode, t0=opt.t0, t_end=end, band=band)
        )
        times.append(settle.time)
        if not settle.settled:
            unsettled.append(name)
    last = end if end is not None else float(np.asarray(t, dtype=float)[-1])
    itae_end = min(opt.t0 + opt.itae_horizon, last) if opt.itae_horizon else end
    yaw = np.asarray(e_psi, dtype=float)
    if opt.yaw_itae_unit == "deg":
        yaw = np.degrees(yaw)
    metrics = Metrics(
        *counts,
        *times,
        itae(t, e_z, t0=opt.t0, t_end=itae_end),
        itae(t, yaw, t0=opt.t0, t_end=itae_end),
    )
    return MetricsReport(metrics=metrics, unsettled=tuple(unsettled))


def fitness(metrics: Metrics, targets: Metrics) -> float:
    """Eq. 12 fitness ``F = sum_i ln(1 + x_i / x0_i)`` (natural log, unweighted; lower is better).

    Args:
        metrics: The eight measured values ``x_i``.
        targets: The expected values ``x0_i`` (paper Table A2, :func:`load_targets`), all > 0.

    Raises:
        MetricsError: a target is 0.
    """
    x0 = targets.as_array()
    if np.any(x0 <= 0.0):
        bad = Metrics.names()[int(np.flatnonzero(x0 <= 0.0)[0])]
        raise MetricsError(f"target {bad} = {getattr(targets, bad)}: expected a value > 0")
    return float(np.sum(np.log1p(metrics.as_array() / x0)))


def wrap_angle(angle: ArrayLike) -> NDArray[np.float64]:
    """Wrap angles into (-pi, pi] [rad] (so -pi maps to +pi)."""
    a = np.asarray(angle, dtype=float)
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


def yaw_error(psi_ref: ArrayLike, psi: ArrayLike, *, method: str = "unwrap") -> NDArray[np.float64]:
    """Yaw tracking error ``psi_ref - psi`` [rad] without 2 pi jumps, for a ramped reference.

    The paper's yaw reference ramps 0 -> 720 deg while a measured heading is usually wrapped.
    ``method="unwrap"`` (default) unwraps both signals (``np.unwrap``: consecutive samples must
    differ by less than pi, true at any sensible rate) and subtracts, then shifts the whole error by
    a multiple of 2 pi so its first sample lies in (-pi, pi]. The error stays continuous even if the
    vehicle falls more than half a turn behind. ``method="wrap"`` is the pointwise
    ``wrap(psi_ref - psi)`` into (-pi, pi]: identical while ``|error| < pi``, but it jumps by 2 pi
    (and understates the error) beyond that.

    Args:
        psi_ref: Reference yaw [rad], wrapped or not.
        psi: Measured yaw [rad], wrapped or not, same length.
        method: ``"unwrap"`` | ``"wrap"``.

    Raises:
        SignalError: unknown method or mismatched shapes.
    """
    ref, yaw = np.asarray(psi_ref, dtype=float), np.asarray(psi, dtype=float)
    if ref.shape != yaw.shape or ref.ndim != 1:
        raise SignalError(
            f"psi_ref and psi must be 1-D of equal length, got shapes {ref.shape} and {yaw.shape}"
        )
    if method == "wrap":
        return wrap_angle(ref - yaw)
    if method != "unwrap":
        raise SignalError(f"yaw error method {method!r} is not one of: unwrap, wrap")
    err = np.unwrap(ref) - np.unwrap(yaw)
    if err.size == 0:
        return err
    turns = np.round((wrap_angle(err[0]) - err[0]) / (2.0 * np.pi))
    return err + turns * 2.0 * np.pi


@dataclass(frozen=True)
class PaperRow:
    """One controller column of the paper's Table 4.

    Attributes:
        metrics: The eight reported metrics.
        fitness: The reported fitness value (2 decimals).
    """

    metrics: Metrics
    fitness: float


def _read_data(name: str, path: str | Path | None) -> tuple[str, dict[str, Any]]:
    where = str(path) if path is not None else f"tuner/data/{name}"
    try:
        text = (
            Path(path).read_text()
            if path is not None
            else (files("tuner") / "data" / name).read_text()
        )
    except OSError as err:
        raise ScoringFileError(f"{where}: cannot read ({err.strerror or err})") from err
    try:
        data = parse_yaml(text, where=where)
    except YamlFileError as err:
        raise ScoringFileError(str(err)) from err
    if not isinstance(data, dict) or not isinstance(data.get("source"), str):
        raise ScoringFileError(f"{where}: expected a mapping with a 'source:' string")
    return where, data


def _metrics_from(values: Any, where: str, key: str, *, units: bool) -> Metrics:
    """Build :class:`Metrics` from ``{name: number}`` or ``{name: {value, unit}}``."""
    if not isinstance(values, dict):
        raise ScoringFileError(f"{where}: '{key}' must be a mapping of the eight metrics")
    names = Metrics.names()
    missing = [n for n in names if n not in values]
    unknown = sorted(set(values) - set(names))
    if missing or unknown:
        raise ScoringFileError(
            f"{where}: '{key}' is missing {missing} / has unknown {unknown}; expected {list(names)}"
        )
    out = {}
    for name in names:
        entry = values[name]
        if units:
            if not isinstance(entry, dict) or "value" not in entry:
                raise ScoringFileError(f"{where}: '{key}.{name}' must be {{value: .., unit: ..}}")
            if entry.get("unit") != METRIC_UNITS[name]:
                raise ScoringFileError(
                    f"{where}: '{key}.{name}' has unit {entry.get('unit')!r},"
                    f" expected {METRIC_UNITS[name]!r}"
                )
            entry = entry["value"]
        out[name] = entry
    try:
        return Metrics(**out)
    except MetricsError as err:
        raise ScoringFileError(f"{where}: '{key}': {err}") from err


def load_targets(path: str | Path | None = None) -> Metrics:
    """The Eq. 12 target values x0 (paper Table A2), all > 0.

    Args:
        path: A targets YAML file; default the packaged ``tuner/data/table_a2_targets.yaml``.

    Raises:
        ScoringFileError: naming the file and key.
    """
    where, data = _read_data(TARGETS_FILE, path)
    targets = _metrics_from(data.get("targets"), where, "targets", units=True)
    zero = [n for n, v in zip(Metrics.names(), astuple(targets), strict=True) if v <= 0.0]
    if zero:
        raise ScoringFileError(f"{where}: 'targets.{zero[0]}' must be > 0")
    return targets


def load_paper_table4(path: str | Path | None = None) -> dict[str, PaperRow]:
    """The paper's Table 4 rows by controller name, for checks against the reported fitness.

    Args:
        path: A table YAML file; default the packaged ``tuner/data/table4_paper.yaml``.

    Raises:
        ScoringFileError: naming the file and key.
    """
    where, data = _read_data(TABLE4_FILE, path)
    rows = data.get("controllers")
    if not isinstance(rows, dict) or not rows:
        raise ScoringFileError(f"{where}: expected a non-empty 'controllers:' mapping")
    out = {}
    for name, row in rows.items():
        if not isinstance(row, dict):
            raise ScoringFileError(f"{where}: 'controllers.{name}' must be a mapping")
        value = row.get("fitness")
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ScoringFileError(f"{where}: 'controllers.{name}.fitness' must be a number")
        metrics = _metrics_from(
            row.get("metrics"), where, f"controllers.{name}.metrics", units=False
        )
        out[str(name)] = PaperRow(metrics=metrics, fitness=float(value))
    return out


def fitness_terms(metrics: Metrics, targets: Metrics) -> dict[str, float]:
    """The eight ``ln(1 + x_i / x0_i)`` terms of :func:`fitness` by metric name (for logging)."""
    fitness(metrics, targets)  # validates the targets
    terms = np.log1p(metrics.as_array() / targets.as_array()).tolist()
    return dict(zip(Metrics.names(), terms, strict=True))
