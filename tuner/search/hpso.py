"""The paper's hybrid particle swarm optimizer (HPSO, Sect. 4.1, Eqs. 10-11, Appendix A), ask/tell.

Pure numpy, no I/O. The optimizer owns a seeded :class:`numpy.random.Generator` and makes every
random draw itself, so a seed gives bit-identical positions whatever evaluates them (worker count,
completion order, a resumed run replaying stored fitnesses). One generation::

    x = opt.ask()                 # (P, D) positions to evaluate; generation 0 = the initial swarm
    opt.tell(fitness)             # (P,) values, lower is better -> the next positions

Update (paper Eqs. 10-11), for update K = 1..G after the initial swarm K = 0::

    V <- w_K V + c1 r1 (p_i - X) + c2 [q r2 (S - X) + (1 - q) r3 (p_iL - X)]
    X <- X + dt V

with r1, r2, r3 ~ U[0, 1) drawn per particle and per dimension (in that order, each a (P, D)
array), ``p_i`` the personal best, ``S`` the swarm best and ``p_iL`` the local best of particle i.
Paper values (Sect. 4.2): 10 particles, 20 evolutions, w linear from 1 to 0.7, c1 = c2 = 2,
q = 0.7, dt = 0.5. ``generations`` counts the updates, so a run evaluates P (G + 1) positions
(10 x 20 + 10 initial = 210); w_K = w_start + (w_end - w_start)(K - 1)/(G - 1), i.e. the first
update uses 1 and the last 0.7.

Neighbourhood (Appendix A, ``Distance_Matrix``): DM(i, j) = sum_d ((X_i,d - X_j,d) /
(xmax_d - xmin_d))^2, the *squared* normalised distance of the current positions; j is a local
particle of i if DM(i, j) < 1 (``neighbour_threshold``). i is always its own neighbour, so the
neighbourhood is never empty. ``p_iL`` is the best *personal best* among the neighbours (the
lbest convention, ``local_best="personal_best"``); the other reading, the neighbour whose
*current* position scored best, is ``local_best="current"``. Ties go to the lower index. For
uniform points in a D-dim box E[DM] = D/6, so with 2-4 dimensions most pairs are neighbours from
the start and p_iL -> S once the swarm contracts (the (1 - q) term is local only early).

Bounds (not in the paper; at w = 1 the swarm sits on the stability boundary): velocities are
clamped to |V_d| <= velocity_clamp (xmax_d - xmin_d) / dt (default 0.5: a step moves at most half
the range); positions leaving the box are clamped onto it and that velocity component set to 0
(``boundary="clamp"``), or mirrored back in with the component negated (``"reflect"``).
Non-finite fitness values count as +inf (never a best unless every value is).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from auv_contract.paramspec import check_ranges, param
from tuner.errors import TunerError

LOCAL_BEST = ("personal_best", "current")
BOUNDARY = ("clamp", "reflect")
INIT_VELOCITY = ("zero", "uniform")


class HpsoError(TunerError, ValueError):
    """Bad bounds, a fitness vector of the wrong shape, or ask/tell after the last generation."""


@dataclass(frozen=True, kw_only=True)
class HpsoOptions:
    """HPSO coefficients (defaults: the paper's Sect. 4.2) and the bound handling."""

    particles: int = param(10, "swarm size P (paper: 10)", lo=1, hi=100_000)
    generations: int = param(
        20, "velocity/position updates G after the initial swarm (paper: 20)", lo=0, hi=100_000
    )
    w_start: float = param(1.0, "inertia weight of the first update (paper: 1)", lo=0.0, hi=2.0)
    w_end: float = param(0.7, "inertia weight of the last update (paper: 0.7)", lo=0.0, hi=2.0)
    c1: float = param(2.0, "cognitive learning factor c1 (paper: 2)", lo=0.0, hi=10.0)
    c2: float = param(2.0, "social learning factor c2 (paper: 2)", lo=0.0, hi=10.0)
    q: float = param(0.7, "social factor q: weight of S vs p_iL (paper: 0.7)", lo=0.0, hi=1.0)
    dt: float = param(
        0.5, "time interval coefficient of X <- X + dt V (paper: 0.5)", lo=1e-6, hi=10.0
    )
    neighbour_threshold: float = param(
        1.0,
        "j is local to i if DM(i, j) < this (squared normalised distance; App. A: 1)",
        lo=0.0,
        hi=1e6,
    )
    local_best: str = param(
        "personal_best",
        "p_iL = best personal best of the neighbours | best current position",
        choices=LOCAL_BEST,
    )
    velocity_clamp: float = param(
        0.5, "|V_d| <= velocity_clamp (xmax_d - xmin_d) / dt; 0 = no clamp", lo=0.0, hi=100.0
    )
    boundary: str = param("clamp", "clamp (+ zero velocity) | reflect (+ negate)", choices=BOUNDARY)
    init_velocity: str = param(
        "zero",
        "zero | uniform in [-vmax, vmax] (vmax: the clamp, or the range / dt)",
        choices=INIT_VELOCITY,
    )

    def __post_init__(self) -> None:
        check_ranges(self)


@dataclass(frozen=True)
class GenerationRecord:
    """One evaluated generation (arrays are copies)."""

    generation: int
    positions: np.ndarray
    """(P, D) positions evaluated."""
    fitness: np.ndarray
    """(P,) fitness values as told (non-finite kept as given)."""
    best_fitness: float
    """Swarm best so far, min over all evaluations up to this generation."""
    best_position: np.ndarray
    mean_fitness: float
    """Mean of this generation's finite values (NaN if none)."""
    neighbours: np.ndarray
    """(P,) neighbourhood size of each particle (self included)."""
    diversity: float
    """Mean normalised distance of the positions to their centroid [-]."""


def distance_matrix(x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """DM(i, j) = sum_d ((x_i,d - x_j,d) / (upper_d - lower_d))^2 (App. A ``Distance_Matrix``)."""
    diff = (x[:, None, :] - x[None, :, :]) / (upper - lower)
    return np.sum(diff**2, axis=2)


def neighbour_mask(
    x: np.ndarray, lower: np.ndarray, upper: np.ndarray, threshold: float = 1.0
) -> np.ndarray:
    """(P, P) boolean: j is a local particle of i (DM(i, j) < threshold; the diagonal is True)."""
    mask = distance_matrix(x, lower, upper) < threshold
    np.fill_diagonal(mask, True)
    return mask


def local_best(mask: np.ndarray, positions: np.ndarray, fitness: np.ndarray) -> np.ndarray:
    """(P, D): for each i, the position of the best-fitness particle among its neighbours.

    ``positions``/``fitness`` are the candidates (personal bests or current positions); NaN counts
    as +inf; ties go to the lowest index.
    """
    rank = np.where(np.isnan(fitness), np.inf, fitness)
    out = np.empty_like(positions)
    for i in range(mask.shape[0]):
        candidates = np.flatnonzero(mask[i])
        out[i] = positions[candidates[np.argmin(rank[candidates])]]
    return out


def inertia(update: int, generations: int, w_start: float = 1.0, w_end: float = 0.7) -> float:
    """Inertia weight of update ``update`` (1..generations), linear from w_start to w_end."""
    if not 1 <= update <= max(generations, 1):
        raise HpsoError(f"update {update} is outside 1..{generations}")
    if generations <= 1:
        return w_start
    return w_start + (w_end - w_start) * (update - 1) / (generations - 1)


class Hpso:
    """Ask/tell HPSO over the box [lower, upper] (see the module docstring).

    Args:
        lower: Lower bounds xmin, shape (D,).
        upper: Upper bounds xmax, shape (D,), each > lower.
        options: Coefficients and bound handling (default: the paper's).
        seed: Seed (int) or a Generator the optimizer takes over; all draws come from it.
        initial: Positions that replace the first particles of the uniform initial swarm (a warm
            start; shape (k, D), k <= particles, clipped into the box; a NaN keeps the particle's
            uniform draw in that dimension). The draws are made either way, so the rest of the
            run's random numbers are those of the same seed without it.
    """

    def __init__(
        self,
        lower: Sequence[float] | np.ndarray,
        upper: Sequence[float] | np.ndarray,
        options: HpsoOptions | None = None,
        *,
        seed: int | np.random.Generator,
        initial: Sequence[Sequence[float]] | np.ndarray | None = None,
    ) -> None:
        self.lower = np.array(lower, dtype=float)
        self.upper = np.array(upper, dtype=float)
        if self.lower.ndim != 1 or self.lower.shape != self.upper.shape or not self.lower.size:
            raise HpsoError(f"bounds of shapes {self.lower.shape} and {self.upper.shape}")
        if not (np.all(np.isfinite(self.lower)) and np.all(np.isfinite(self.upper))):
            raise HpsoError("bounds must be finite")
        if not np.all(self.lower < self.upper):
            raise HpsoError(f"every lower bound must be below its upper bound: {lower} / {upper}")
        self.options = options or HpsoOptions()
        self._rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
        o, span = self.options, self.upper - self.lower
        shape = (o.particles, self.lower.size)
        self.vmax = (o.velocity_clamp if o.velocity_clamp > 0 else 1.0) * span / o.dt
        self._x = self.lower + span * self._rng.random(shape)
        if initial is not None and len(initial):
            start = np.array(initial, dtype=float)
            if start.ndim != 2 or start.shape[1] != self.lower.size or len(start) > shape[0]:
                raise HpsoError(f"initial positions of shape {start.shape}: expected (k, "
                                f"{self.lower.size}) with k <= {shape[0]} particles")  # fmt: skip
            given = np.isfinite(start)
            block = self._x[: len(start)]
            block[given] = np.clip(start, self.lower, self.upper)[given]
        self._v = np.zeros(shape)
        if o.init_velocity == "uniform":
            self._v = self.vmax * (2.0 * self._rng.random(shape) - 1.0)
        self._pbest, self._pbest_f = self._x.copy(), np.full(o.particles, np.inf)
        self._gbest, self._gbest_f = self._x[0].copy(), np.inf
        self._k = 0
        self.history: list[GenerationRecord] = []

    @property
    def generation(self) -> int:
        """Index of the generation :meth:`ask` returns (0 = initial swarm)."""
        return self._k

    @property
    def done(self) -> bool:
        """All G + 1 generations have been told."""
        return self._k > self.options.generations

    @property
    def best_position(self) -> np.ndarray:
        """Swarm best position S (a copy)."""
        return self._gbest.copy()

    @property
    def best_fitness(self) -> float:
        """Fitness of S (+inf before the first tell)."""
        return float(self._gbest_f)

    @property
    def velocities(self) -> np.ndarray:
        """Current velocities (a copy)."""
        return self._v.copy()

    @property
    def personal_best(self) -> tuple[np.ndarray, np.ndarray]:
        """(positions, fitness) of the personal bests (copies)."""
        return self._pbest.copy(), self._pbest_f.copy()

    def ask(self) -> np.ndarray:
        """The (P, D) positions of the current generation (the same until :meth:`tell`)."""
        if self.done:
            raise HpsoError(f"all {self.options.generations + 1} generations are done")
        return self._x.copy()

    def tell(self, fitness: Sequence[float] | np.ndarray) -> GenerationRecord:
        """Record the fitness of the current positions and move the swarm (Eqs. 10-11)."""
        if self.done:
            raise HpsoError(f"all {self.options.generations + 1} generations are done")
        raw = np.array(fitness, dtype=float)
        if raw.shape != (self.options.particles,):
            raise HpsoError(f"fitness of shape {raw.shape}, expected ({self.options.particles},)")
        f = np.where(np.isfinite(raw), raw, np.inf)
        better = f < self._pbest_f  # strict: a tie keeps the older best
        if self._k == 0:
            better[:] = True
        self._pbest[better], self._pbest_f[better] = self._x[better], f[better]
        g = int(np.argmin(self._pbest_f))
        if self._k == 0 or self._pbest_f[g] < self._gbest_f:
            self._gbest, self._gbest_f = self._pbest[g].copy(), float(self._pbest_f[g])
        mask = neighbour_mask(self._x, self.lower, self.upper, self.options.neighbour_threshold)
        if self.options.local_best == "personal_best":
            p_local = local_best(mask, self._pbest, self._pbest_f)
        else:
            p_local = local_best(mask, self._x, f)
        record = self._record(raw, mask)
        self.history.append(record)
        self._k += 1
        if not self.done:
            self._move(p_local)
        return record

    def _record(self, raw: np.ndarray, mask: np.ndarray) -> GenerationRecord:
        finite = raw[np.isfinite(raw)]
        norm = (self._x - self.lower) / (self.upper - self.lower)
        spread = np.linalg.norm(norm - norm.mean(axis=0), axis=1)
        return GenerationRecord(
            generation=self._k,
            positions=self._x.copy(),
            fitness=raw.copy(),
            best_fitness=float(self._gbest_f),
            best_position=self._gbest.copy(),
            mean_fitness=float(finite.mean()) if finite.size else float("nan"),
            neighbours=mask.sum(axis=1),
            diversity=float(spread.mean()),
        )

    def _move(self, p_local: np.ndarray) -> None:
        o, x = self.options, self._x
        w = inertia(self._k, o.generations, o.w_start, o.w_end)
        shape = x.shape
        r1, r2, r3 = (self._rng.random(shape) for _ in range(3))
        v = (
            w * self._v
            + o.c1 * r1 * (self._pbest - x)
            + o.c2 * (o.q * r2 * (self._gbest - x) + (1.0 - o.q) * r3 * (p_local - x))
        )
        if o.velocity_clamp > 0:
            v = np.clip(v, -self.vmax, self.vmax)
        self._x, self._v = self.bound(x + o.dt * v, v)

    def bound(self, x: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions put back into the box and the matching velocities (``boundary`` option)."""
        lo, hi = self.lower, self.upper
        outside = (x < lo) | (x > hi)
        if self.options.boundary == "clamp":
            return np.clip(x, lo, hi), np.where(outside, 0.0, v)
        span = hi - lo
        y = np.mod(x - lo, 2.0 * span)
        y = np.where(y > span, 2.0 * span - y, y)
        return np.where(outside, lo + y, x), np.where(outside, -v, v)


def minimize(
    objective: Callable[[np.ndarray], float],
    lower: Sequence[float] | np.ndarray,
    upper: Sequence[float] | np.ndarray,
    options: HpsoOptions | None = None,
    *,
    seed: int | np.random.Generator,
) -> Hpso:
    """Run the HPSO serially on ``objective(x) -> float``; returns the finished optimizer."""
    opt = Hpso(lower, upper, options, seed=seed)
    while not opt.done:
        opt.tell([objective(x) for x in opt.ask()])
    return opt
