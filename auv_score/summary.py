"""The one run-summary record: tracking, speed, attitude, fins and the metric set's fitness.

Every figure a run is judged by (the main job's printout, ``auv-score``, the tuner's
results lines, the robustness and stability studies) is a field of :class:`RunSummary`, computed
by :func:`summarize` with these definitions:

* errors: depth e_z = z_ref - z [m]; yaw e_psi = :func:`~auv_score.fitness.yaw_error` (continuous,
  unwrapped) [deg]; final value, max |.| over the finite samples, RMS over the last
  :data:`RMS_WINDOW` s;
* cruise speed: mean |(u, v, w)| from :data:`CRUISE_FROM` s on [m/s] (the odometry's body
  velocity, i.e. relative to the ground: the speed through the water only in still water);
* peak |pitch| and |roll| over the finite samples [deg];
* fin saturation: time with |fin| >= fin_limit - :data:`SAT_TOL` over the recorded intervals
  [s, % of the recorded time];
* the metrics of the metric set (:mod:`auv_score.metric_set`), which rates did not settle,
  and the fitness.

A record that stopped on a non-finite state cannot be scored: ``summarize(..., scored=False)``
gives the figures with no metrics and a NaN fitness.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_score.fitness import ScoringOptions, compute_report, fitness, yaw_error

if TYPE_CHECKING:
    from auv_score.bagdata import RunData

CRUISE_FROM = 30.0
"""Cruise speed is averaged from this sim time on [s] (after the start-up transient)."""
RMS_WINDOW = 200.0
"""RMS errors are taken over the last RMS_WINDOW seconds of the run [s]."""
SAT_TOL = 1e-9
"""A fin counts as saturated at |fin| >= fin_limit - SAT_TOL [rad]."""


@dataclass(frozen=True)
class RunSummary:
    """Headline figures of one run (units in the field names; definitions in the module)."""

    duration_s: float
    final_depth_error_m: float
    final_yaw_error_deg: float
    max_abs_depth_error_m: float
    max_abs_yaw_error_deg: float
    rms_depth_error_last200_m: float
    rms_yaw_error_last200_deg: float
    cruise_speed_mps: float
    peak_abs_pitch_deg: float
    peak_abs_roll_deg: float
    rudder_saturated_s: float
    stern_saturated_s: float
    rudder_saturated_pct: float
    stern_saturated_pct: float
    metrics: dict[str, float]
    """The metric set's values by name, in its order (empty if not scored)."""
    unsettled: tuple[str, ...]
    fitness: float
    """Fitness over the metric set (NaN if not scored)."""
    truncated: bool

    def as_dict(self) -> dict[str, object]:
        """Plain data for ``--json``."""
        return asdict(self)


def saturation(
    t: np.ndarray, angle: np.ndarray, limit: float, *, since: float | None = None
) -> tuple[float, float]:
    """(time [s], share [%]) of the recorded intervals with the fin at its limit.

    Args:
        t: Tick times [s]; ``angle[k]`` holds over [t_k, t_k+1] (the last sample is padding).
        angle: Fin angle [rad], NaN where not recorded.
        limit: Fin limit [rad]; saturated at |angle| >= limit - :data:`SAT_TOL`.
        since: Count only intervals starting at t >= since [s] (default: all).
    """
    dt = np.diff(t)
    ok = np.isfinite(angle[:-1])
    if since is not None:
        ok &= t[:-1] >= since
    sat = ok & (np.abs(angle[:-1]) >= limit - SAT_TOL)
    total = float(dt[ok].sum())
    secs = float(dt[sat].sum())
    return secs, (100.0 * secs / total if total > 0 else math.nan)


def summarize(
    run: RunData,
    *,
    options: ScoringOptions | None = None,
    fin_limit: float = FIN_LIMIT_DEFAULT,
    scored: bool = True,
) -> RunSummary:
    """Summarize a run (metrics with ``options``, default: the documented definitions).

    Args:
        run: The record (a bag's :class:`RunData`, or a mission's ``MissionRecord.to_run()``).
        options: Scoring choices, metric set included.
        fin_limit: Fin limit [rad] for the saturation figures.
        scored: Compute the metrics and fitness (needs a finite record).

    Raises:
        SignalError: ``scored`` and the record cannot be scored (non-finite, too short).
    """
    t, s = run.t, run.state
    e_z = run.depth_ref - s[:, 2]
    e_psi = yaw_error(run.yaw_ref, s[:, 5])
    fin = np.isfinite(s).all(axis=1)
    late = t >= t[-1] - RMS_WINDOW
    cruise = t >= min(CRUISE_FROM, t[-1])
    r_sat = saturation(t, run.rudder, fin_limit)
    s_sat = saturation(t, run.stern, fin_limit)
    metrics, unsettled, fit = {}, (), math.nan
    if scored:
        report = compute_report(t, s[:, 9], s[:, 10], s[:, 11], e_z, e_psi, options)
        m = report.metrics
        metrics, unsettled = dict(m), tuple(report.unsettled)
        fit = float(fitness(m, m.metric_set.targets()))
    return RunSummary(
        duration_s=float(t[-1] - t[0]),
        final_depth_error_m=float(e_z[-1]),
        final_yaw_error_deg=math.degrees(float(e_psi[-1])),
        max_abs_depth_error_m=float(np.max(np.abs(e_z[fin]))),
        max_abs_yaw_error_deg=math.degrees(float(np.max(np.abs(e_psi[fin])))),
        rms_depth_error_last200_m=float(np.sqrt(np.mean(e_z[late] ** 2))),
        rms_yaw_error_last200_deg=math.degrees(float(np.sqrt(np.mean(e_psi[late] ** 2)))),
        cruise_speed_mps=float(np.mean(run.speed[cruise])),
        peak_abs_pitch_deg=math.degrees(float(np.max(np.abs(s[fin, 4])))),
        peak_abs_roll_deg=math.degrees(float(np.max(np.abs(s[fin, 3])))),
        rudder_saturated_s=r_sat[0],
        stern_saturated_s=s_sat[0],
        rudder_saturated_pct=r_sat[1],
        stern_saturated_pct=s_sat[1],
        metrics=metrics,
        unsettled=unsettled,
        fitness=fit,
        truncated=run.truncated,
    )


def format_summary(summary: RunSummary, *, title: str = "") -> str:
    """A human-readable block of the summary."""
    d = summary
    lines = [title] if title else []
    win, cruise = f"rms last {RMS_WINDOW:.0f} s", f"(mean |v| from t = {CRUISE_FROM:.0f} s)"
    lines += [
        f"  duration            {d.duration_s:8.1f} s{'  (bag truncated)' if d.truncated else ''}",
        f"  final depth error   {d.final_depth_error_m:8.3f} m      max |e_z|   "
        f"{d.max_abs_depth_error_m:7.3f} m    {win} {d.rms_depth_error_last200_m:.3f} m",
        f"  final yaw error     {d.final_yaw_error_deg:8.3f} deg    max |e_psi| "
        f"{d.max_abs_yaw_error_deg:7.3f} deg  {win} {d.rms_yaw_error_last200_deg:.3f} deg",
        f"  cruise speed        {d.cruise_speed_mps:8.3f} m/s    {cruise}",
        f"  peak |pitch|        {d.peak_abs_pitch_deg:8.2f} deg    peak |roll| "
        f"{d.peak_abs_roll_deg:.2f} deg",
        f"  fins saturated      rudder {d.rudder_saturated_s:7.1f} s "
        f"({d.rudder_saturated_pct:5.1f} %)   stern {d.stern_saturated_s:7.1f} s "
        f"({d.stern_saturated_pct:5.1f} %)",
        "  Eq. 12 metrics      " + ", ".join(f"{k} {v:.4g}" for k, v in d.metrics.items()),
        f"  fitness (Eq. 12)    {d.fitness:8.3f}"
        + (f"   not settled: {', '.join(d.unsettled)}" if d.unsettled else ""),
    ]
    return "\n".join(lines)
