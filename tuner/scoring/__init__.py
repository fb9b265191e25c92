"""Scoring of closed-loop records: response metrics and the paper's Eq. 12 fitness (no rclpy)."""

from __future__ import annotations

from tuner.scoring.fitness import (
    METRIC_UNITS,
    Metrics,
    MetricsError,
    MetricsReport,
    PaperRow,
    ScoringFileError,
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
    "METRIC_UNITS",
    "Band",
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
    "fitness",
    "fitness_terms",
    "itae",
    "load_paper_table4",
    "load_targets",
    "oscillation_count",
    "settling_band",
    "settling_time",
    "steady_value",
    "wrap_angle",
    "yaw_error",
]
