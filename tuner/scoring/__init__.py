"""Scoring of closed-loop records: the metric set (data), response metrics, Eq. 12 fitness."""

from __future__ import annotations

from tuner.scoring.fitness import (
    MetricsReport,
    PaperRow,
    ScoringOptions,
    compute_metrics,
    compute_report,
    fitness,
    fitness_terms,
    load_paper_table4,
    load_targets,
    wrap_angle,
    yaw_error,
)
from tuner.scoring.metric_set import (
    Metrics,
    MetricsError,
    MetricSet,
    MetricSpec,
    ScoringFileError,
    default_metric_set,
    load_metric_set,
)
from tuner.scoring.metrics import (
    Band,
    Settling,
    SignalError,
    itae,
    oscillation_count,
    settling_band,
    settling_time,
    steady_value,
)

__all__ = [
    "Band",
    "MetricSet",
    "MetricSpec",
    "Metrics",
    "MetricsError",
    "MetricsReport",
    "PaperRow",
    "ScoringFileError",
    "ScoringOptions",
    "Settling",
    "SignalError",
    "compute_metrics",
    "compute_report",
    "default_metric_set",
    "fitness",
    "fitness_terms",
    "itae",
    "load_metric_set",
    "load_paper_table4",
    "load_targets",
    "oscillation_count",
    "settling_band",
    "settling_time",
    "steady_value",
    "wrap_angle",
    "yaw_error",
]
