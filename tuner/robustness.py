"""Robustness of a controller set beyond the paper: ocean currents and coefficient uncertainty.

The off-nominal checks of a set: the results page of ``auv-tuner reproduce`` shows them for the
working sets (:func:`tuner.reproduce.robustness`), and ``python -m auv_studies.robustness``
prints their full distributions. Each case is the spiral dive in the plain loop
(:func:`tuner.mission.run_mission`, identical to the graph) under conditions the paper ignores:

* a constant ocean current (NED, m/s) from several directions and at several speeds, and
  vertical currents. The hydrodynamics see the water-relative velocity, so a uniform horizontal
  current only carries the vehicle along: depth, attitude, rates and hence every Eq. 12 metric
  are exactly those of the still-water run (Galilean invariance; the robustness study shows
  it). The state's body velocity is ground-relative: the cruise speed figure is over ground
  (``MissionRecord.water_speed`` is the speed through the water). A vertical
  current changes the depth loop's task and is the case that tests it;
* Monte Carlo uncertainty of the hydrodynamic coefficients: every drag, added-mass, lift and
  control coefficient of :data:`HYDRODYNAMIC` is multiplied by its own factor drawn uniformly from
  [1 - u, 1 + u] (u = 0.1 or 0.2), from a seeded ``numpy.random.Generator``. Mass, inertia,
  weight, buoyancy, geometry and the propeller stay nominal.

Each case is scored like a bag (:func:`auv_score.summary.summarize`): tracking errors, speed,
pitch, fin saturation and the Eq. 12 fitness.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from auv_score import ScoringOptions
from auv_score.summary import RunSummary, summarize
from auv_sim_node.vehicle import VehicleParams
from tuner.mission import MissionSpec, run_mission

HYDRODYNAMIC = (
    "Xuu", "Xud", "Xwq", "Xqq", "Xvr", "Xrr",
    "Yvv", "Yrr", "Yuv", "Yvd", "Yrd", "Yur", "Ywp", "Ypq", "Yuudr",
    "Zww", "Zqq", "Zuw", "Zwd", "Zqd", "Zuq", "Zvp", "Zrp", "Zuuds",
    "Kpp", "Kpd",
    "Mww", "Mqq", "Muw", "Mwd", "Mqd", "Muq", "Mvp", "Mrp", "Muuds",
    "Nvv", "Nrr", "Nuv", "Nvd", "Nrd", "Nur", "Nwp", "Npq", "Nuudr",
)  # fmt: skip
"""The coefficients perturbed by :func:`perturb_vehicle` (Prestero's names)."""


def coefficient_factors(spread: float, rng: np.random.Generator) -> dict[str, float]:
    """One factor U(1 - spread, 1 + spread) per :data:`HYDRODYNAMIC` coefficient, in that order
    (one ``rng.uniform`` call of ``len(HYDRODYNAMIC)`` draws) [-]."""
    if not 0.0 <= spread < 1.0:
        raise ValueError(f"spread = {spread!r}: expected 0 <= spread < 1")
    factors = rng.uniform(1.0 - spread, 1.0 + spread, size=len(HYDRODYNAMIC))
    return {name: float(f) for name, f in zip(HYDRODYNAMIC, factors, strict=True)}


def perturb_vehicle(
    vehicle: VehicleParams, spread: float, rng: np.random.Generator
) -> VehicleParams:
    """A copy with each :data:`HYDRODYNAMIC` coefficient scaled by U(1 - spread, 1 + spread)."""
    changes = {
        name: getattr(vehicle, name) * f for name, f in coefficient_factors(spread, rng).items()
    }
    return dataclasses.replace(vehicle, **changes)


def current_ned(speed: float, from_deg: float) -> tuple[float, float, float]:
    """Horizontal current [m/s, NED] of ``speed`` coming from the compass bearing ``from_deg``
    [deg], i.e. flowing towards ``from_deg + 180`` (0 = a current from the north, flowing south)."""
    to = math.radians(from_deg + 180.0)
    return (speed * math.cos(to), speed * math.sin(to), 0.0)


@dataclass(frozen=True)
class CaseResult:
    """One robustness case."""

    case: str
    diverged: bool
    summary: RunSummary | None


def run_case(spec: MissionSpec, case: str, options: ScoringOptions | None = None) -> CaseResult:
    """Run and score one case; a diverged run has no summary."""
    rec = run_mission(spec)
    if rec.diverged:
        return CaseResult(case, True, None)
    return CaseResult(case, False, summarize(rec.to_run(case), options=options))


def current_cases(
    base: MissionSpec,
    speeds: Iterable[float],
    directions: Iterable[float],
    vertical: Iterable[float] = (),
) -> list[tuple[str, MissionSpec]]:
    """Specs with a constant horizontal current for every speed [m/s] and 'from' bearing [deg],
    then one with each vertical current [m/s, positive down]."""
    currents = [
        (f"current {v:.2f} m/s from {b:.0f} deg", current_ned(v, b))
        for v in speeds
        for b in directions
    ]
    currents += [(f"vertical current {w:+.2f} m/s (down > 0)", (0.0, 0.0, w)) for w in vertical]
    return [
        (label, dataclasses.replace(base, physics=dataclasses.replace(base.physics, current_ned=c)))
        for label, c in currents
    ]


def uncertainty_cases(
    base: MissionSpec, vehicle: VehicleParams, spreads: Sequence[float], samples: int, seed: int
) -> list[tuple[str, MissionSpec]]:
    """Monte Carlo specs: ``samples`` perturbed vehicles per spread, one seeded generator."""
    rng = np.random.default_rng(seed)
    out = []
    for spread in spreads:
        for k in range(samples):
            perturbed = perturb_vehicle(vehicle, spread, rng)
            out.append(
                (f"coefficients +-{spread:.0%} #{k}", dataclasses.replace(base, vehicle=perturbed))
            )
    return out


def distribution(values: Sequence[float]) -> dict[str, float]:
    """min / median / mean / p90 / max of a sample (NaN-free)."""
    arr = np.asarray(values, dtype=float)
    return {
        "min": float(arr.min()),
        "median": float(np.median(arr)),
        "mean": float(arr.mean()),
        "p90": float(np.percentile(arr, 90)),
        "max": float(arr.max()),
    }
