"""Nonlinear closed-loop spiral missions of the paper's and the working controller sets (pure).

Every run is :func:`tuner.mission.run_mission` (the graph's tick loop over the pure cores) with
``tick_period = control_period`` and the physics step ``dt`` = 0.01 s (or the largest divisor of
the tick not above it). A run is judged by :class:`MissionSummary`: the one run-summary record
:class:`~auv_score.summary.RunSummary` (same definitions as the main job and ``auv-tuner
score``: tracking errors, cruise speed, attitude, fin saturation, metric set and fitness) plus
the study's extras (:class:`StudyExtras`), over the last ``window`` seconds:

* fin chatter: sign changes of the fin angle per second, and the mean fin rate
  sum |delta[k+1] - delta[k]| / window [deg/s];
* fin saturation within the window [% of its intervals];
* pitch oscillation: half the peak-to-peak of theta [deg] and the period of the strongest
  spectral line of theta [s];
* ``diverged``: the run stopped on a non-finite state or a depth beyond 1 km (then not scored:
  no metrics, NaN fitness).

Parameter sets: the paper's Table 3 (packaged ``auv_control_node/params/<type>.yaml``, direct
structure) and the working cascade sets (``params/<type>_cascade.yaml``).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_control_node.axis import AxisConfig
from auv_control_node.paramfile import load_param_file
from auv_score.summary import RMS_WINDOW, RunSummary, saturation, summarize
from auv_sim_node.plant import PhysicsConfig
from auv_sim_node.vehicle import VehicleParams
from guidance_node.profiles import GuidanceConfig
from tuner.mission import AxisSetup, MissionRecord, MissionSpec, axis_setup_from_files, run_mission

RATES_HZ = (10, 20, 50, 100)
"""Control rates of the rate study [Hz]."""
WINDOW = RMS_WINDOW
"""Default length of the extras' window at the end of the run [s] (the summary's RMS window)."""
PHYSICS_DT = 0.01
"""Default RK4 step [s]."""


def param_file(name: str) -> Path:
    """Path of a packaged controller parameter file, e.g. ``"sifoflc"`` or ``"sifoflc_cascade"``."""
    return Path(str(resources.files("auv_control_node") / "params" / f"{name}.yaml"))


@dataclass(frozen=True)
class StudyExtras:
    """The study's figures beyond :class:`RunSummary` (definitions in the module docstring)."""

    window_s: float
    """Length of the window at the end of the run [s]."""
    stern_saturated_window_pct: float
    """Share of the window's intervals with the stern plane at the limit [%]."""
    rudder_saturated_window_pct: float
    """Share of the window's intervals with the rudder at the limit [%]."""
    stern_flips: float
    """Stern-plane sign changes per second over the window [1/s]."""
    rudder_flips: float
    """Rudder sign changes per second over the window [1/s]."""
    stern_rate: float
    """Mean |stern-plane rate| over the window [deg/s]."""
    rudder_rate: float
    """Mean |rudder rate| over the window [deg/s]."""
    pitch_oscillation: float
    """Half peak-to-peak of theta over the window [deg]."""
    pitch_period: float
    """Period of the strongest spectral line of theta over the window [s] (nan if < 0.5 deg)."""
    diverged: bool
    """The run stopped on a non-finite state or an absurd depth."""


@dataclass(frozen=True)
class MissionSummary:
    """One spiral mission: the run summary and the study's extras."""

    summary: RunSummary
    extras: StudyExtras

    def as_dict(self) -> dict[str, Any]:
        """Field name -> value, summary fields then extras (metrics left out)."""
        out = {k: v for k, v in asdict(self.summary).items() if k not in ("metrics", "unsettled")}
        return {**out, **asdict(self.extras)}


def _flips(x: np.ndarray) -> int:
    s = np.sign(x)
    s = s[s != 0]
    return int(np.count_nonzero(s[1:] != s[:-1]))


def study_extras(
    rec: MissionRecord, *, window: float = WINDOW, fin_limit: float = FIN_LIMIT_DEFAULT
) -> StudyExtras:
    """The extras of a mission record over its last ``window`` seconds (module docstring)."""
    t = rec.t
    win = t >= t[-1] - window
    start = float(t[win][0])
    span = max(float(t[win][-1] - start), 1e-9)
    wfin = win[:-1]  # fins over the intervals; the last sample is padding
    stern, rudder = rec.stern[:-1][wfin], rec.rudder[:-1][wfin]
    theta = np.degrees(rec.state[win, 4])
    osc = 0.5 * float(np.ptp(theta)) if theta.size else math.nan
    period = math.nan
    if theta.size > 8 and osc > 0.5:
        dt = float(t[1] - t[0])
        spec = np.abs(np.fft.rfft(theta - theta.mean()))
        freq = np.fft.rfftfreq(theta.size, dt)
        k = int(np.argmax(spec[1:])) + 1
        period = 1.0 / freq[k]
    return StudyExtras(
        window_s=float(window),
        stern_saturated_window_pct=saturation(t, rec.stern, fin_limit, since=start)[1],
        rudder_saturated_window_pct=saturation(t, rec.rudder, fin_limit, since=start)[1],
        stern_flips=_flips(stern) / span,
        rudder_flips=_flips(rudder) / span,
        stern_rate=float(np.degrees(np.sum(np.abs(np.diff(stern))))) / span,
        rudder_rate=float(np.degrees(np.sum(np.abs(np.diff(rudder))))) / span,
        pitch_oscillation=osc,
        pitch_period=period,
        diverged=bool(rec.diverged),
    )


def mission_summary(
    rec: MissionRecord, *, window: float = WINDOW, fin_limit: float = FIN_LIMIT_DEFAULT
) -> MissionSummary:
    """:class:`MissionSummary` of a mission record (a diverged record is not scored)."""
    run = rec.to_run()
    summary = summarize(run, fin_limit=fin_limit, scored=not rec.diverged)
    return MissionSummary(summary, study_extras(rec, window=window, fin_limit=fin_limit))


# -- setups ----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ControllerSet:
    """A named controller configuration for one type: parameter files, or in-memory parameters.

    ``params`` (``{stage: {type: values}}``), when given, is used instead of ``files``.
    """

    name: str
    type_name: str
    structure: str
    """Depth structure: ``direct`` or ``cascade``."""
    files: tuple[Path, ...] = ()
    params: Mapping[str, Mapping[str, Any]] | None = None

    def setups(self, control_period: float) -> tuple[AxisSetup, AxisSetup]:
        """(heading, depth) axis setups at ``control_period`` [s]."""
        if self.params is not None:
            return setup_from_params(
                self.type_name, self.params, control_period, structure=self.structure
            )
        run = {"controller_type": self.type_name, "control_period": control_period}
        heading = axis_setup_from_files(*self.files, **run)
        depth = axis_setup_from_files(*self.files, structure=self.structure, **run)
        return heading, depth


def paper_set(type_name: str) -> ControllerSet:
    """The paper's Table 3 gains (packaged file), direct depth structure as in the paper."""
    return ControllerSet(f"paper {type_name}", type_name, "direct", (param_file(type_name),))


def working_set(type_name: str) -> ControllerSet:
    """The working cascade set ``params/<type>_cascade.yaml``."""
    files = (param_file(f"{type_name}_cascade"),)
    return ControllerSet(f"working {type_name}", type_name, "cascade", files)


def aided_set(type_name: str) -> ControllerSet:
    """The working cascade set with the structural aids (``params/aids.yaml`` after it)."""
    files = (param_file(f"{type_name}_cascade"), param_file("aids"))
    return ControllerSet(f"aided {type_name}", type_name, "cascade", files)


TUNED_BESTS = Path("docs/stability_output/study_tuning_params")
"""Where ``python -m auv_studies.tuning`` keeps its tuned bests (its ``--params-out`` default),
relative to the current directory (the repository root)."""


def tuned_best_set(type_name: str, aids: str, folder: Path = TUNED_BESTS) -> ControllerSet:
    """A tuned best of the equal-terms study (``python -m auv_studies.tuning``) on the files it was
    tuned with: the type's working cascade set [+ ``aids.yaml`` for ``aids="aids"``], then
    ``<folder>/<type>_cascade_<aids>_best.yaml``.

    Raises:
        FileNotFoundError: no such tuned set (the study has not been run).
    """
    tuned = folder / f"{type_name}_cascade_{aids}_best.yaml"
    if not tuned.is_file():
        raise FileNotFoundError(f"{tuned}: no tuned set yet (run python -m auv_studies.tuning)")
    base = aided_set(type_name) if aids == "aids" else working_set(type_name)
    label = f"tuned{'+aids' if aids == 'aids' else ''} {type_name}"
    return dataclasses.replace(base, name=label, files=(*base.files, tuned))


DIRECT_CANDIDATE = {"alpha": 1.84, "r": -7.51}
"""The best-found direct-structure SIFOFLC depth law (lam = 1, alpha outside the paper's
[0.1, 1.5] range): linearly stable at 50 and 100 Hz only, with a modulus margin <= 0.09."""


def direct_candidate_set(
    alpha: float = DIRECT_CANDIDATE["alpha"],
    r: float = DIRECT_CANDIDATE["r"],
    name: str = "direct sifoflc*",
) -> ControllerSet:
    """Direct-structure SIFOFLC depth law (lam = 1) with the working SIFOFLC heading law."""
    heading = load_param_file(param_file("sifoflc_cascade"))["heading"]
    params = {"heading": heading, "depth": {"sifoflc": {"alpha": alpha, "r": r}}}
    return ControllerSet(name, "sifoflc", "direct", params=params)


def setup_from_params(
    type_name: str,
    params: Mapping[str, Mapping[str, Any]],
    control_period: float,
    *,
    structure: str,
    pitch_limit: float | None = None,
) -> tuple[AxisSetup, AxisSetup]:
    """(heading, depth) setups from ``{stage: {type: values}}`` (for searches, no file)."""
    extra = {} if pitch_limit is None else {"pitch_limit": pitch_limit}
    heading = AxisSetup(
        AxisConfig(controller_type=type_name, control_period=control_period),
        {"heading": params["heading"]},
    )
    depth_stages = {k: v for k, v in params.items() if k != "heading"}
    depth = AxisSetup(
        AxisConfig(
            controller_type=type_name,
            control_period=control_period,
            structure=structure,
            **extra,
        ),
        depth_stages,
    )
    return heading, depth


def physics_dt(tick: float, dt: float = PHYSICS_DT) -> float:
    """The largest step <= ``dt`` that divides ``tick`` a whole number of times [s]."""
    n = max(1, math.ceil(tick / dt - 1e-9))
    return tick / n


def mission_spec(
    heading: AxisSetup,
    depth: AxisSetup,
    *,
    end_time: float = 300.0,
    guidance: GuidanceConfig | None = None,
    initial_depth: float = 0.0,
    initial_yaw: float = 0.0,
    vehicle: VehicleParams | None = None,
) -> MissionSpec:
    """The spiral mission with ``tick_period = control_period`` of the depth axis
    (``vehicle``: another coefficient set, default the packaged file).

    ``initial_depth`` [m] and ``initial_yaw`` [rad] offset the start from the references'
    start values (0 m, 0 rad): a large initial error tests recovery from saturation.
    """
    tick = depth.cfg.control_period
    if abs(heading.cfg.control_period - tick) > 1e-12:
        raise ValueError("this study runs both axes at the same control period")
    return MissionSpec(
        physics=PhysicsConfig(
            dt=physics_dt(tick), initial_depth=initial_depth, initial_yaw=initial_yaw
        ),
        guidance=guidance if guidance is not None else GuidanceConfig(),
        heading=heading,
        depth=depth,
        tick_period=tick,
        end_time=end_time,
        vehicle=vehicle,
    )


@dataclass(frozen=True)
class RunResult:
    """One mission: the set, the rate, its metrics and the wall time."""

    name: str
    rate_hz: float
    metrics: MissionSummary
    wall: float
    """Wall time of the run [s]."""


def run_set(
    cset: ControllerSet,
    rate_hz: float,
    *,
    end_time: float = 300.0,
    initial_depth: float = 0.0,
    initial_yaw: float = 0.0,
    label: str | None = None,
    window: float | None = None,
    vehicle: VehicleParams | None = None,
) -> RunResult:
    """Run the spiral with one controller set at one control rate [Hz].

    ``window``: length of the extras' window [s] (default min(:data:`WINDOW`, ``end_time``)).
    """
    heading, depth = cset.setups(1.0 / rate_hz)
    spec = mission_spec(
        heading,
        depth,
        end_time=end_time,
        initial_depth=initial_depth,
        initial_yaw=initial_yaw,
        vehicle=vehicle,
    )
    t0 = time.perf_counter()
    rec = run_mission(spec)
    wall = time.perf_counter() - t0
    window = min(WINDOW, end_time) if window is None else window
    name = label if label is not None else cset.name
    return RunResult(name, rate_hz, mission_summary(rec, window=window), wall)


def run_table(
    sets: Iterable[ControllerSet],
    rates: Sequence[float],
    *,
    end_time: float = 300.0,
    vehicle: VehicleParams | None = None,
) -> list[RunResult]:
    """Every set at every rate (on ``vehicle``, default the packaged file)."""
    return [run_set(s, r, end_time=end_time, vehicle=vehicle) for s in sets for r in rates]


def lowest_rate_within(results: Sequence[RunResult], tolerance: float = 0.05) -> dict[str, float]:
    """Per set: the lowest rate whose fitness is within ``tolerance`` (relative) of the
    fitness at the set's highest rate, every higher rate too; NaN if none (or no finite
    reference fitness)."""
    out: dict[str, float] = {}
    for name in dict.fromkeys(r.name for r in results):
        runs = sorted((r for r in results if r.name == name), key=lambda r: r.rate_hz)
        best = runs[-1].metrics.summary.fitness
        lowest = math.nan
        if math.isfinite(best):
            for run in reversed(runs):
                f = run.metrics.summary.fitness
                if not (math.isfinite(f) and abs(f - best) <= tolerance * abs(best)):
                    break
                lowest = run.rate_hz
        out[name] = lowest
    return out


# -- formatting ------------------------------------------------------------------------------------
TABLE_COLUMNS = (
    ("set", "{:<17}", "name"),
    ("Hz", "{:>4.0f}", "rate_hz"),
    ("div", "{:>3}", "diverged"),
    ("ez_end", "{:>7.3f}", "final_depth_error_m"),
    ("ez_rms", "{:>7.3f}", "rms_depth_error_last200_m"),
    ("ez_max", "{:>7.3f}", "max_abs_depth_error_m"),
    ("yaw_rms", "{:>7.3f}", "rms_yaw_error_last200_deg"),
    ("yaw_max", "{:>7.2f}", "max_abs_yaw_error_deg"),
    ("U", "{:>6.3f}", "cruise_speed_mps"),
    ("th_pk", "{:>6.1f}", "peak_abs_pitch_deg"),
    ("th_osc", "{:>6.2f}", "pitch_oscillation"),
    ("T_osc", "{:>6.1f}", "pitch_period"),
    ("satS", "{:>5.1f}", "stern_saturated_pct"),
    ("satR", "{:>5.1f}", "rudder_saturated_pct"),
    ("flipS", "{:>6.2f}", "stern_flips"),
    ("flipR", "{:>6.2f}", "rudder_flips"),
    ("rateS", "{:>7.2f}", "stern_rate"),
    ("rateR", "{:>7.2f}", "rudder_rate"),
    ("F", "{:>6.2f}", "fitness"),
    ("wall", "{:>5.1f}", "wall"),
)
"""(title, format, field) of each column of :func:`format_table`."""
_NAME_WIDTH = 17


TABLE_LEGEND = (
    "ez_* depth error z_ref - z [m] (end; RMS over the last 200 s; max over the run); "
    "yaw_* yaw error [deg] (RMS last 200 s; max over the run); U cruise speed over ground, "
    "mean from t = 30 s [m/s]; th_pk peak |pitch| [deg]; th_osc half peak-to-peak of pitch and "
    "T_osc its dominant period, last 200 s [deg, s]; satS/satR time with the stern/rudder at "
    "13.8 deg [% of the run]; flipS/flipR fin sign changes per s and rateS/rateR mean |fin rate| "
    "[deg/s], last 200 s; F fitness of the metric set; wall: run time [s] "
    "(definitions: auv_score.summary, auv_studies.missions)"
)


def _width(fmt: str) -> int:
    return _NAME_WIDTH if "<" in fmt else len(fmt.format(0.0 if "f" in fmt else ""))


def format_table(results: Sequence[RunResult]) -> str:
    """A compact fixed-width table of run results (``-`` for a NaN figure)."""
    head = " ".join(
        f"{title:<{_width(fmt)}}" if key == "name" else f"{title:>{_width(fmt)}}"
        for title, fmt, key in TABLE_COLUMNS
    )
    lines = [head]
    for res in results:
        row = {"name": res.name, "rate_hz": res.rate_hz, "wall": res.wall, **res.metrics.as_dict()}
        cells = []
        for _, fmt, key in TABLE_COLUMNS:
            val = row[key]
            if key == "diverged":
                val = "yes" if val else "no"
            if isinstance(val, float) and math.isnan(val):
                cells.append(f"{'-':>{_width(fmt)}}")
            else:
                cells.append(fmt.format(val))
        lines.append(" ".join(cells))
    return "\n".join(lines)
