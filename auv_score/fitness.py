"""The paper's Eq. 12 fitness ``F = sum ln(1 + x_i / x0_i)`` over the metric set.

Pure numpy/yaml (no rclpy). The metrics, their order and their targets are data
(:mod:`auv_score.metric_set`, ``auv_score/data/metrics.yaml``). :func:`compute_metrics` turns one
closed-loop record (body rates and tracking errors on a common time grid) into :class:`Metrics`
of that set; :func:`fitness` scores them against the targets from :func:`load_targets` (the
paper's Table A2 for the paper's terms). Every choice the paper leaves open is a field of
:class:`ScoringOptions` with a documented default.

The log is the natural log: it reproduces all three Table 4 fitness values (6.83, 8.39, 7.92) from
the Table 4 metrics and the Table A2 targets; ``log10`` would give about 2.97 / 3.65 / 3.44.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from auv_contract.paramspec import ConfigError, check_ranges, param
from auv_score.errors import MetricsError, ScoringFileError, SignalError
from auv_score.metric_set import Metrics, MetricSet, load_metric_set, read_data
from auv_score.metrics import (
    BAND_BASES,
    OSCILLATION_MODES,
    Band,
    itae,
    oscillation_count,
    settling_band,
    settling_time,
)

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

__all__ = [
    "BAND_BASES",
    "OSCILLATION_MODES",
    "Metrics",
    "MetricsError",
    "MetricsReport",
    "PaperRow",
    "ScoringFileError",
    "ScoringOptions",
    "compute_metrics",
    "compute_report",
    "fitness",
    "fitness_terms",
    "load_paper_table4",
    "load_targets",
    "wrap_angle",
    "yaw_error",
]

TABLE4_FILE = "table4_paper.yaml"


@dataclass(frozen=True, kw_only=True)
class ScoringOptions:
    """How a record is turned into :class:`Metrics` (every open reading of Eq. 12 is a field)."""

    metric_file: str = param(
        "", "Metric set file (shape of auv_score/data/metrics.yaml); empty = the packaged set"
    )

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

    def metric_set(self) -> MetricSet:
        """The metric set these options score with (:func:`load_metric_set`)."""
        return load_metric_set(self.metric_file or None)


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
    """:class:`Metrics` plus what the numbers hide.

    Attributes:
        metrics: The metrics of the set.
        unsettled: Signals (e.g. ``"p"``, ``"q"``, ``"r"``) of settling-time metrics still
            outside their band at the end; their settling time is the window length.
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
    """Like :func:`compute_metrics`, also reporting which signals did not settle.

    Each metric of the set is its ``kind`` measured on its ``signal``; the settling band of a
    signal is computed once and shared by its settling time and oscillation count.
    """
    opt = options if options is not None else ScoringOptions()
    ms = opt.metric_set()
    end = opt.window_end()
    signals = {"p": p, "q": q, "r": r, "e_z": e_z, "e_psi": e_psi}
    last = end if end is not None else float(np.asarray(t, dtype=float)[-1])
    itae_end = min(opt.t0 + opt.itae_horizon, last) if opt.itae_horizon else end
    bands: dict[str, Band] = {}
    values, unsettled = {}, []
    for spec in ms.specs:
        x = signals[spec.signal]
        if spec.kind == "itae":
            if spec.signal == "e_psi" and opt.yaw_itae_unit == "deg":
                x = np.degrees(np.asarray(x, dtype=float))
            values[spec.name] = itae(t, x, t0=opt.t0, t_end=itae_end)
            continue
        band = bands.get(spec.signal)
        if band is None:
            band = bands[spec.signal] = settling_band(
                t, x, t0=opt.t0, t_end=end, window=opt.steady_window,
                fraction=opt.band_fraction, floor=opt.band_floor, basis=opt.band_basis,
            )  # fmt: skip
        if spec.kind == "settling_time":
            settle = settling_time(t, x, t0=opt.t0, t_end=end, band=band)
            values[spec.name] = settle.time
            if not settle.settled and spec.signal not in unsettled:
                unsettled.append(spec.signal)
        else:
            values[spec.name] = oscillation_count(
                t, x, mode=opt.oscillation_mode, t0=opt.t0, t_end=end, band=band
            )
    return MetricsReport(metrics=Metrics(values, ms), unsettled=tuple(unsettled))


def fitness(metrics: Mapping[str, float], targets: Mapping[str, float]) -> float:
    """Eq. 12 fitness ``F = sum_i ln(1 + x_i / x0_i)`` (natural log, unweighted; lower is better).

    The sum runs over the metrics held, in their order (a paper Table 4 row: the paper's terms).

    Args:
        metrics: The measured values ``x_i`` (:class:`Metrics`).
        targets: The expected values ``x0_i`` (:func:`load_targets`), all > 0.

    Raises:
        MetricsError: a target is missing or 0.
    """
    names = tuple(metrics)
    missing = [n for n in names if n not in targets]
    if missing:
        raise MetricsError(f"no target for {missing}; targets are for {list(targets)}")
    x0 = np.array([targets[n] for n in names], dtype=float)
    if np.any(x0 <= 0.0):
        bad = names[int(np.flatnonzero(x0 <= 0.0)[0])]
        raise MetricsError(f"target {bad} = {targets[bad]}: expected a value > 0")
    x = np.array([metrics[n] for n in names], dtype=float)
    return float(np.sum(np.log1p(x / x0)))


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
        metrics: The reported metrics: the paper metrics of the set (others are absent).
        fitness: The reported fitness value (2 decimals).
    """

    metrics: Metrics
    fitness: float


def load_targets(path: str | Path | None = None, *, metric_set: MetricSet | None = None) -> Metrics:
    """The fitness targets x0 of the metric set, all > 0.

    Args:
        path: A Table A2 file for the paper metrics' targets; default the one the metric set
            names (packaged: ``auv_score/data/table_a2_targets.yaml``). Other metrics' targets come
            from the metric file.
        metric_set: Default: the packaged set.

    Raises:
        ScoringFileError: naming the file and key.
    """
    ms = metric_set if metric_set is not None else load_metric_set()
    return (ms if path is None else ms.with_paper_targets(path)).targets()


def load_paper_table4(
    path: str | Path | None = None, *, metric_set: MetricSet | None = None
) -> dict[str, PaperRow]:
    """The paper's Table 4 rows by controller name, for checks against the reported fitness.

    A row holds exactly the paper metrics of the set; metrics the paper does not have are absent.

    Args:
        path: A table YAML file; default the packaged ``auv_score/data/table4_paper.yaml``.
        metric_set: Default: the packaged set.

    Raises:
        ScoringFileError: naming the file and key.
    """
    ms = metric_set if metric_set is not None else load_metric_set()
    where, data = read_data(TABLE4_FILE, path)
    rows = data.get("controllers")
    if not isinstance(rows, dict) or not rows:
        raise ScoringFileError(f"{where}: expected a non-empty 'controllers:' mapping")
    out = {}
    for name, row in rows.items():
        key = f"controllers.{name}"
        if not isinstance(row, dict):
            raise ScoringFileError(f"{where}: '{key}' must be a mapping")
        value = row.get("fitness")
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ScoringFileError(f"{where}: '{key}.fitness' must be a number")
        values = row.get("metrics")
        if not isinstance(values, dict):
            raise ScoringFileError(f"{where}: '{key}.metrics' must be a mapping of metrics")
        paper = ms.paper_names
        missing = [n for n in paper if n not in values]
        unknown = sorted(set(values) - set(paper))
        if missing or unknown:
            raise ScoringFileError(
                f"{where}: '{key}.metrics' is missing {missing} / has unknown {unknown}; "
                f"expected the paper metrics {list(paper)}"
            )
        try:
            metrics = Metrics(values, ms, partial=True)
        except MetricsError as err:
            raise ScoringFileError(f"{where}: '{key}.metrics': {err}") from err
        out[str(name)] = PaperRow(metrics=metrics, fitness=float(value))
    return out


def fitness_terms(metrics: Metrics, targets: Mapping[str, float]) -> dict[str, float]:
    """The ``ln(1 + x_i / x0_i)`` terms of :func:`fitness` by metric name (for logging)."""
    fitness(metrics, targets)  # validates the targets
    return {n: float(np.log1p(metrics[n] / targets[n])) for n in metrics}
