"""Sensors that lie: the spiral dive with noisy, biased, quantized or late odometry (pure).

Every run is :func:`tuner.mission.run_mission` (identical to the graph, sensors included:
``tests/graph/test_sensor_topics.py``) with a :class:`~auv_sim_node.sensors.SensorConfig`: the
controllers see the measured state, the figures come from the true one (as the scorer reads
``odom_ned/truth`` from a bag). Per run (:class:`SensorRun`): depth and yaw RMS error over the
last 200 s, fin activity over the same window (mean |fin rate| [deg/s] and sign reversals per
second, each fin; :func:`auv_studies.missions.study_extras`), the Eq. 12 fitness and whether
it diverged. A condition with noise is flown with several sensor seeds and summarised by the
mean over them (:func:`aggregate`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from auv_sim_node.sensors import SENSOR_PREFIX, SensorConfig
from auv_studies.missions import ControllerSet, mission_summary
from tuner.mission import MissionSpec, run_mission

TICK = 0.05
"""Tick period of the study's missions [s] (20 Hz, the graph's)."""


@dataclass(frozen=True)
class Condition:
    """A named sensor configuration, flown once per seed (once if it has no noise)."""

    name: str
    sensors: SensorConfig | None

    @property
    def random(self) -> bool:
        """Whether the seed matters (some noise is on)."""
        s = self.sensors
        return s is not None and any(std for std, _, _ in s.per_component())

    def with_seed(self, seed: int) -> SensorConfig | None:
        """The configuration with sensor seed ``seed`` (``None`` stays ``None``)."""
        return None if self.sensors is None else dataclasses.replace(self.sensors, seed=seed)


def noise(depth: float = 0.0, heading_deg: float = 0.0, latency: int = 0) -> SensorConfig:
    """Depth noise [m], heading noise [deg] and latency [ticks]."""
    return SensorConfig(
        depth_noise=depth, yaw_noise=math.radians(heading_deg), latency_ticks=latency
    )


def study_conditions(
    depth: Sequence[float] = (0.01, 0.03, 0.05),
    heading_deg: Sequence[float] = (0.1, 0.5, 1.0),
    latency: Sequence[int] = (1, 2),
    mid: tuple[float, float] = (0.03, 0.5),
) -> list[Condition]:
    """The study's conditions: exact; each depth noise; each heading noise; each latency; the
    middle depth and heading noise together, alone and with each latency."""
    out = [Condition("exact", None)]
    out += [Condition(f"depth {d:g} m", noise(depth=d)) for d in depth]
    out += [Condition(f"heading {h:g} deg", noise(heading_deg=h)) for h in heading_deg]
    out += [Condition(f"latency {k} tick ({k * TICK * 1e3:g} ms)", noise(latency=k))
            for k in latency]  # fmt: skip
    d, h = mid
    out.append(Condition(f"{d:g} m + {h:g} deg", noise(d, h)))
    out += [Condition(f"{d:g} m + {h:g} deg + {k} tick", noise(d, h, k)) for k in latency]
    return out


@dataclass(frozen=True)
class SensorRun:
    """One mission under one sensor configuration (figures from the true state)."""

    set_name: str
    condition: str
    seed: int | None
    depth_rms_m: float
    """RMS of z_ref - z over the last 200 s [m]."""
    yaw_rms_deg: float
    """RMS of the yaw error over the last 200 s [deg]."""
    stern_rate: float
    """Mean |stern-plane rate| over the last 200 s [deg/s]."""
    rudder_rate: float
    """Mean |rudder rate| over the last 200 s [deg/s]."""
    stern_flips: float
    """Stern-plane sign reversals per second over the last 200 s [1/s]."""
    rudder_flips: float
    """Rudder sign reversals per second over the last 200 s [1/s]."""
    fitness: float
    """Eq. 12 fitness of the metric set (NaN if diverged)."""
    diverged: bool
    wall: float
    """Run time [s]."""


def run_condition(
    cset: ControllerSet,
    sensors: SensorConfig | None,
    *,
    condition: str = "",
    seed: int | None = None,
    end_time: float = 300.0,
) -> SensorRun:
    """Fly one set under ``sensors`` (its seed as given) at 20 Hz and measure it."""
    heading, depth = cset.setups(TICK)
    spec = MissionSpec(heading=heading, depth=depth, tick_period=TICK, end_time=end_time,
                       sensors=sensors)  # fmt: skip
    t0 = time.perf_counter()
    rec = run_mission(spec)
    wall = time.perf_counter() - t0
    m = mission_summary(rec)
    s, x = m.summary, m.extras
    nan = rec.diverged
    return SensorRun(
        set_name=cset.name,
        condition=condition,
        seed=seed,
        depth_rms_m=math.nan if nan else s.rms_depth_error_last200_m,
        yaw_rms_deg=math.nan if nan else s.rms_yaw_error_last200_deg,
        stern_rate=x.stern_rate,
        rudder_rate=x.rudder_rate,
        stern_flips=x.stern_flips,
        rudder_flips=x.rudder_flips,
        fitness=math.nan if nan else float(s.fitness),
        diverged=bool(rec.diverged),
        wall=wall,
    )


def run_conditions(
    sets: Iterable[ControllerSet],
    conditions: Iterable[Condition],
    seeds: Sequence[int],
    *,
    end_time: float = 300.0,
    progress: bool = False,
) -> list[SensorRun]:
    """Every set under every condition, with each seed where the condition is random."""
    conditions = list(conditions)
    out = []
    for cset in sets:
        for cond in conditions:
            for seed in seeds if cond.random else (None,):
                sensors = cond.with_seed(seed) if seed is not None else cond.sensors
                run = run_condition(cset, sensors, condition=cond.name, seed=seed,
                                    end_time=end_time)  # fmt: skip
                out.append(run)
                if progress:
                    print(f"  {cset.name:24s} {cond.name:28s} seed {seed}: depth "
                          f"{run.depth_rms_m:.4f} m, yaw {run.yaw_rms_deg:.4f} deg, "
                          f"{run.wall:.1f} s", flush=True)  # fmt: skip
    return out


MEANS = ("depth_rms_m", "yaw_rms_deg", "stern_rate", "rudder_rate", "stern_flips",
         "rudder_flips", "fitness")  # fmt: skip
"""The figures :func:`aggregate` averages over seeds (diverged runs left out)."""


@dataclass(frozen=True)
class Aggregate:
    """The runs of one set under one condition: means over the seeds that did not diverge."""

    set_name: str
    condition: str
    runs: int
    diverged: int
    means: Mapping[str, float]
    spread: Mapping[str, float]
    """Half the range (max - min) / 2 over the seeds, per figure (0 for a single run)."""


def aggregate(runs: Sequence[SensorRun]) -> list[Aggregate]:
    """One :class:`Aggregate` per (set, condition), in first-seen order."""
    groups: dict[tuple[str, str], list[SensorRun]] = {}
    for r in runs:
        groups.setdefault((r.set_name, r.condition), []).append(r)
    out = []
    for (name, cond), rs in groups.items():
        ok = [r for r in rs if not r.diverged]
        means, spread = {}, {}
        for key in MEANS:
            vals = np.array([getattr(r, key) for r in ok], float)
            means[key] = float(vals.mean()) if vals.size else math.nan
            spread[key] = 0.5 * float(np.ptp(vals)) if vals.size else math.nan
        out.append(Aggregate(name, cond, len(rs), len(rs) - len(ok), means, spread))
    return out


COLUMNS = (
    ("depth RMS [m]", "depth_rms_m", "{:.4f}"),
    ("yaw RMS [deg]", "yaw_rms_deg", "{:.4f}"),
    ("stern rate [deg/s]", "stern_rate", "{:.2f}"),
    ("rudder rate [deg/s]", "rudder_rate", "{:.2f}"),
    ("stern rev/s", "stern_flips", "{:.3f}"),
    ("rudder rev/s", "rudder_flips", "{:.3f}"),
    ("F", "fitness", "{:.3f}"),
)
"""Columns of :func:`format_table`: header, :data:`MEANS` key, format."""


def format_table(rows: Sequence[Aggregate], *, spread: bool = False) -> str:
    """A markdown table: set, condition, runs, diverged, then the means (``spread``: +- half
    the range over the seeds after the depth and yaw RMS)."""
    head = "| set | condition | runs | div | " + " | ".join(c[0] for c in COLUMNS) + " |"
    lines = [head, "|" + "---|" * (4 + len(COLUMNS))]
    for a in rows:
        cells = []
        for _, key, fmt in COLUMNS:
            text = fmt.format(a.means[key])
            if spread and key in ("depth_rms_m", "yaw_rms_deg") and a.runs > 1:
                text += " +- " + fmt.format(a.spread[key])
            cells.append(text)
        lines.append(f"| {a.set_name} | {a.condition} | {a.runs} | {a.diverged} | "
                     + " | ".join(cells) + " |")  # fmt: skip
    return "\n".join(lines)


def sensor_overrides(cfg: SensorConfig, node: str = "auv_sim") -> dict[str, object]:
    """Graph overrides (``<node>.sensors.<field>``) of the options of ``cfg`` that are not at
    their defaults, and its seed: what a graph or the tuner's mission engine needs."""
    values = cfg.changes()
    return {f"{node}.{SENSOR_PREFIX}{k}": list(v) if isinstance(v, tuple) else v
            for k, v in values.items()}  # fmt: skip
