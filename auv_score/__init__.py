"""Eq. 12 scoring of closed-loop records and of any vehicle's bag (pure cores, no rclpy).

* :mod:`.metrics`: time-response metrics of sampled signals (steady value, settling band and
  time, oscillation count, ITAE).
* :mod:`.metric_set`: the metric set as data (``auv_score/data/metrics.yaml``: names, order,
  units, measurement, targets) and :class:`Metrics`, the measured record.
* :mod:`.fitness`: :class:`ScoringOptions` (every open reading of Eq. 12 is a field), the metrics
  of one record, the fitness ``F = sum ln(1 + x_i / x0_i)``, the paper's Table A2 targets and
  Table 4 rows.
* :mod:`.bagdata`: a recorded run as arrays (:func:`load_run`, any rosbag2 bag, NED or ENU);
  :mod:`.run_status`: how the run ended; :mod:`.summary`: the one run summary
  (:func:`summarize`); :mod:`.plots`: the run figures (matplotlib, imported only when asked).
* :mod:`.command` / :mod:`.cli`: ``auv-score BAG...`` (``python -m auv_score``), also
  ``auv-tuner score``.

Errors: :class:`ScoreError` and the classes under it (:mod:`.errors`).
"""

from __future__ import annotations

from auv_score.bagdata import Gap, RunData, load_run, window_options
from auv_score.errors import MetricsError, ScoreError, ScoringFileError, SignalError
from auv_score.fitness import (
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
from auv_score.metric_set import (
    Metrics,
    MetricSet,
    MetricSpec,
    default_metric_set,
    load_metric_set,
)
from auv_score.metrics import (
    Band,
    Settling,
    itae,
    oscillation_count,
    settling_band,
    settling_time,
    steady_value,
)
from auv_score.run_status import RunStatus, run_status
from auv_score.summary import RunSummary, format_summary, summarize

__all__ = [
    "Band",
    "Gap",
    "MetricSet",
    "MetricSpec",
    "Metrics",
    "MetricsError",
    "MetricsReport",
    "PaperRow",
    "RunData",
    "RunStatus",
    "RunSummary",
    "ScoreError",
    "ScoringFileError",
    "ScoringOptions",
    "Settling",
    "SignalError",
    "compute_metrics",
    "compute_report",
    "default_metric_set",
    "fitness",
    "fitness_terms",
    "format_summary",
    "itae",
    "load_metric_set",
    "load_paper_table4",
    "load_run",
    "load_targets",
    "oscillation_count",
    "run_status",
    "settling_band",
    "settling_time",
    "steady_value",
    "summarize",
    "window_options",
    "wrap_angle",
    "yaw_error",
]
