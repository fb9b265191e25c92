"""The numbers a spiral-dive run is judged by: tracking, speed, attitude, fins, Eq. 12 metrics."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from auv_contract.interface import FIN_LIMIT_DEFAULT
from tuner.scoring import ScoringOptions, compute_report, fitness, load_targets, yaw_error
from tuner.scoring.bagdata import RunData

CRUISE_FROM = 30.0
"""Cruise speed is averaged from this sim time on [s] (after the start-up transient)."""


@dataclass(frozen=True)
class RunSummary:
    """Headline figures of one run (units in the field names)."""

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
    unsettled: tuple[str, ...]
    fitness: float
    truncated: bool

    def as_dict(self) -> dict[str, object]:
        """Plain data for ``--json``."""
        return asdict(self)


def _saturated(angle: np.ndarray, dt: np.ndarray, limit: float) -> tuple[float, float]:
    ok = np.isfinite(angle[:-1])
    sat = ok & (np.abs(angle[:-1]) >= limit - 1e-9)
    total = float(dt[ok].sum())
    secs = float(dt[sat].sum())
    return secs, (100.0 * secs / total if total > 0 else math.nan)


def summarize(
    run: RunData, *, options: ScoringOptions | None = None, fin_limit: float = FIN_LIMIT_DEFAULT
) -> RunSummary:
    """Summarize a run (metrics with ``options``, default: the documented definitions)."""
    t, s = run.t, run.state
    e_z = run.depth_ref - s[:, 2]
    e_psi = yaw_error(run.yaw_ref, s[:, 5])
    late = t >= t[-1] - 200.0
    cruise = t >= min(CRUISE_FROM, t[-1])
    dt = np.diff(t)
    r_sat = _saturated(run.rudder, dt, fin_limit)
    s_sat = _saturated(run.stern, dt, fin_limit)
    report = compute_report(t, s[:, 9], s[:, 10], s[:, 11], e_z, e_psi, options)
    m = report.metrics
    return RunSummary(
        duration_s=float(t[-1] - t[0]),
        final_depth_error_m=float(e_z[-1]),
        final_yaw_error_deg=math.degrees(float(e_psi[-1])),
        max_abs_depth_error_m=float(np.max(np.abs(e_z))),
        max_abs_yaw_error_deg=math.degrees(float(np.max(np.abs(e_psi)))),
        rms_depth_error_last200_m=float(np.sqrt(np.mean(e_z[late] ** 2))),
        rms_yaw_error_last200_deg=math.degrees(float(np.sqrt(np.mean(e_psi[late] ** 2)))),
        cruise_speed_mps=float(np.mean(run.speed[cruise])),
        peak_abs_pitch_deg=math.degrees(float(np.max(np.abs(s[:, 4])))),
        peak_abs_roll_deg=math.degrees(float(np.max(np.abs(s[:, 3])))),
        rudder_saturated_s=r_sat[0],
        stern_saturated_s=s_sat[0],
        rudder_saturated_pct=r_sat[1],
        stern_saturated_pct=s_sat[1],
        metrics={k: float(v) for k, v in zip(m.names(), m.as_array(), strict=True)},
        unsettled=tuple(report.unsettled),
        fitness=float(fitness(m, load_targets())),
        truncated=run.truncated,
    )


def format_summary(summary: RunSummary, *, title: str = "") -> str:
    """A human-readable block of the summary."""
    d = summary
    lines = [title] if title else []
    lines += [
        f"  duration            {d.duration_s:8.1f} s{'  (bag truncated)' if d.truncated else ''}",
        f"  final depth error   {d.final_depth_error_m:8.3f} m      max |e_z|   "
        f"{d.max_abs_depth_error_m:7.3f} m    rms last 200 s {d.rms_depth_error_last200_m:.3f} m",
        f"  final yaw error     {d.final_yaw_error_deg:8.3f} deg    max |e_psi| "
        f"{d.max_abs_yaw_error_deg:7.3f} deg  rms last 200 s {d.rms_yaw_error_last200_deg:.3f} deg",
        f"  cruise speed        {d.cruise_speed_mps:8.3f} m/s    (mean |v| from t = 30 s)",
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
