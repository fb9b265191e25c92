"""Gain sweeps of depth-error-only laws on the direct structure (pure).

Can any law of the paper's form (depth error -> stern plane) stabilise the depth plane? A sweep
evaluates the stability measure of :mod:`auv_studies.linear.loops` (spectral radius, or max Re
in continuous time) over a grid of gains and reports the best point and the share of stable
points: PD laws of both signs (:func:`direct_pd_sweep`) and the small-signal SIFOFLC
(:func:`direct_sifoflc_sweep`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from auv_control_node.linear import StateSpace, backward_difference, controller_ss
from auv_control_node.sifoflc import SifoflcConfig
from auv_studies.linear.cruise import CruiseModel
from auv_studies.linear.loops import direct_depth_measure, longitudinal_plant


@dataclass(frozen=True)
class SweepResult:
    """Best point of a gain sweep and the share of stable points."""

    best: float
    """Smallest stability measure found (spectral radius, or max Re for continuous)."""
    best_point: tuple[float, ...]
    stable_fraction: float
    """Share of the grid with a stable closed loop."""
    n_points: int


def sweep(
    measure: Callable[..., float], grid: Iterable[tuple[float, ...]], h: float | None
) -> SweepResult:
    """Evaluate ``measure(*point)`` over ``grid``; stable = < 1 (discrete) or < 0 (continuous)."""
    limit = 1.0 if h else 0.0
    best, best_pt, n, stable = math.inf, (), 0, 0
    for pt in grid:
        m = measure(*pt)
        n += 1
        stable += m < limit
        if m < best:
            best, best_pt = m, tuple(float(v) for v in pt)
    return SweepResult(best, best_pt, stable / max(n, 1), n)


def signed_log_grid(lo: float, hi: float, num: int, *, zero: bool = True) -> np.ndarray:
    """Values +-logspace(lo, hi, num), plus 0 if ``zero`` (sorted)."""
    mags = np.logspace(lo, hi, num)
    vals = np.concatenate([-mags, mags, [0.0] if zero else []])
    return np.sort(vals)


def pd_ss(kp: float, kd: float, h: float) -> StateSpace:
    """u = kp e + kd (e[n] - e[n-1]) / h."""
    return backward_difference(h).scaled(kd, add_d=kp)


def direct_pd_sweep(model: CruiseModel, h: float | None, num: int = 41) -> SweepResult:
    """Best depth-error-only PD: delta_s = kp e + kd e_dot (both signs, 1e-3..1e3 rad/m, rad s/m).

    Discrete: e_dot is the backward difference at h. Continuous (h = None): an ideal derivative.
    """
    if h is None:
        plant = longitudinal_plant(model, None)
        c, a, b = plant.outputs["z"], plant.a, plant.b

        def measure(kp: float, kd: float) -> float:
            # delta_s = kp e + kd e_dot, e = -z, e_dot = -z_dot = -(c a x + c b delta_s); c b = 0.
            k = -(kp * c + kd * c @ a)
            return float(np.max(np.linalg.eigvals(a + b @ k).real))

    else:
        plant = longitudinal_plant(model, h)

        def measure(kp: float, kd: float) -> float:
            return direct_depth_measure(model, pd_ss(-kp, -kd, h), plant=plant)  # delta_s = -u

    grid = signed_log_grid(-3, 3, num)
    return sweep(measure, ((kp, kd) for kp in grid for kd in grid), h)


def direct_sifoflc_sweep(
    model: CruiseModel,
    h: float | None,
    alphas: Sequence[float],
    rs: Sequence[float],
    lam: float = 1.0,
) -> SweepResult:
    """Best direct SIFOFLC (small-signal) over ``alphas`` x ``rs`` with switching slope ``lam``."""

    plant = longitudinal_plant(model, h)

    def measure(alpha: float, r: float) -> float:
        cfg = SifoflcConfig(alpha=alpha, r=r, lam=lam)
        return direct_depth_measure(model, controller_ss("sifoflc", cfg, h), plant=plant)

    return sweep(measure, ((a, r) for a in alphas for r in rs), h)
