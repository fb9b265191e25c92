"""The paper's HPSO (search.hpso): neighbourhood, Eqs. 10-11, schedule, bounds, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from auv_contract.paramspec import ConfigError
from tuner.search.hpso import (
    Hpso,
    HpsoError,
    HpsoOptions,
    distance_matrix,
    inertia,
    local_best,
    minimize,
    neighbour_mask,
)

LO2, HI2 = np.zeros(2), np.ones(2)


def _matlab_distance_matrix(x, xmin, xmax):
    """A line-by-line port of the paper's App. A ``Distance_Matrix`` (explicit loops)."""
    n = x.shape[0]
    dm = np.zeros((n, n))
    normal = xmax - xmin
    for t in range(n):
        for j in range(n):
            dif = (x[t] - x[j]) / normal
            dm[t, j] = np.sum(dif**2)
    return dm


# -- neighbourhood (Appendix A) -----------------------------------------------------------------
def test_distance_matrix_is_the_appendix_a_code():
    rng = np.random.default_rng(7)
    lo, hi = np.array([0.1, 5.0, 0.1, -150.0]), np.array([1.5, 150.0, 1.5, -5.0])
    x = lo + (hi - lo) * rng.random((10, 4))
    np.testing.assert_allclose(distance_matrix(x, lo, hi), _matlab_distance_matrix(x, lo, hi))


def test_neighbours_are_strictly_below_one_not_transitive_and_include_self():
    # DM from A = (0, 0): B 0.81 (in), C 1.62 (out), D exactly 1.0 (out: strict <), E 0.9 (in),
    # F 1.25 (out), G 0.98 (in); B-C is 0.81, so B is local to both A and C, A and C are not.
    x = np.array([[0, 0], [0.9, 0], [0.9, 0.9], [1.0, 0.0], [0.9, 0.3], [1.0, 0.5], [0.7, 0.7]])
    mask = neighbour_mask(x, LO2, HI2)
    assert mask[0].tolist() == [True, True, False, False, True, False, True]
    assert mask[1, 2] and mask[2, 1] and not mask[0, 2]
    assert np.array_equal(mask, mask.T)
    assert np.all(np.diag(mask))


def test_the_threshold_applies_to_the_squared_distance():
    # With threshold 0.5: distance 0.70 -> DM 0.49 (in), distance 0.71 -> DM 0.5041 (out). Comparing
    # the plain distance to 0.5 would leave both out.
    x = np.array([[0.0, 0.0], [0.7, 0.0], [0.71, 0.0]])
    mask = neighbour_mask(x, LO2, HI2, threshold=0.5)
    assert mask[0, 1] and not mask[0, 2]


def test_self_is_a_neighbour_even_with_a_zero_threshold():
    x = np.array([[0.2, 0.2], [0.2, 0.2]])
    mask = neighbour_mask(x, LO2, HI2, threshold=0.0)
    assert np.array_equal(mask, np.eye(2, dtype=bool))


def test_distance_is_normalised_by_the_search_range():
    x = np.array([[0.0, 0.0], [0.5, 0.5], [0.9, 0.9]])
    scale = np.array([145.0, 1.4])
    np.testing.assert_allclose(
        distance_matrix(x * scale - 150.0, LO2 * scale - 150.0, HI2 * scale - 150.0),
        distance_matrix(x, LO2, HI2),
    )


@pytest.mark.parametrize(
    ("dims", "expected"),
    [(2, 0.98), (4, 0.81), (6, 0.54), (8, 0.30), (10, 0.14)],
    ids=lambda v: str(v),
)
def test_share_of_neighbour_pairs_matches_monte_carlo(dims: int, expected: float):
    # P(|a - b|^2 < 1) for uniform points a, b in the unit D-box (the Appendix A neighbourhood
    # in normalised coordinates); expected: 2e6-sample estimates 0.975, 0.806, 0.542, 0.300,
    # 0.141 (seed 0), rounded; tolerance 0.02
    rng = np.random.default_rng(dims)
    a, b = rng.random((20000, dims)), rng.random((20000, dims))
    share = np.mean(np.sum((a - b) ** 2, axis=1) < 1.0)
    assert share == pytest.approx(expected, abs=0.02)


def test_local_best_takes_the_best_neighbour_never_a_better_stranger():
    x = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 1.0]])  # 0-1 neighbours, 2 alone (DM 1.25, 1.25)
    mask = neighbour_mask(x, LO2, HI2)
    fit = np.array([3.0, 2.0, 0.1])  # particle 2 is the best overall but nobody's neighbour
    best = local_best(mask, x, fit)
    np.testing.assert_array_equal(best, [x[1], x[1], x[2]])


def test_local_best_ties_go_to_the_lower_index_and_nan_is_worst():
    x = np.array([[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]])
    mask = neighbour_mask(x, LO2, HI2)
    np.testing.assert_array_equal(local_best(mask, x, np.array([1.0, 1.0, 2.0]))[2], x[0])
    np.testing.assert_array_equal(local_best(mask, x, np.array([np.nan, 5.0, 6.0]))[0], x[1])
    np.testing.assert_array_equal(local_best(mask, x, np.full(3, np.nan))[2], x[0])


# -- the update (Eqs. 10-11), checked against an independent re-implementation -------------------
def _reference_run(seed: int, lo, hi, fitness_fn, opts: HpsoOptions, generations: int):
    """Eqs. 10-11 written out particle by particle, with the documented draw order."""
    rng = np.random.default_rng(seed)
    p, d = opts.particles, lo.size
    span = hi - lo
    x = lo + span * rng.random((p, d))
    v = np.zeros((p, d))
    vmax = opts.velocity_clamp * span / opts.dt
    positions = []
    pbest, pbest_f, gbest, gbest_f = None, None, None, np.inf
    for k in range(generations + 1):
        positions.append(x.copy())
        f = np.array([fitness_fn(row) for row in x])
        if k == 0:
            pbest, pbest_f = x.copy(), f.copy()
        else:
            for i in range(p):
                if f[i] < pbest_f[i]:
                    pbest[i], pbest_f[i] = x[i], f[i]
        j = int(np.argmin(pbest_f))
        if pbest_f[j] < gbest_f:
            gbest, gbest_f = pbest[j].copy(), pbest_f[j]
        dm = _matlab_distance_matrix(x, lo, hi)
        p_local = np.empty_like(x)
        cand_x, cand_f = (pbest, pbest_f) if opts.local_best == "personal_best" else (x, f)
        for i in range(p):
            local = [jj for jj in range(p) if dm[i, jj] < 1.0 or jj == i]
            p_local[i] = cand_x[min(local, key=lambda jj: (cand_f[jj], jj))]
        if k == generations:
            break
        w = opts.w_start + (opts.w_end - opts.w_start) * k / (generations - 1)
        r1, r2, r3 = rng.random((p, d)), rng.random((p, d)), rng.random((p, d))
        v = (
            w * v
            + opts.c1 * r1 * (pbest - x)
            + opts.c2 * (opts.q * r2 * (gbest - x) + (1 - opts.q) * r3 * (p_local - x))
        )
        v = np.clip(v, -vmax, vmax)
        x = x + opts.dt * v
        out = (x < lo) | (x > hi)
        x, v = np.clip(x, lo, hi), np.where(out, 0.0, v)
    return positions, gbest_f


SIFOFLC_BOX = (np.array([0.1, 5.0, 0.1, -150.0]), np.array([1.5, 150.0, 1.5, -5.0]))
FOPID_BOX = (  # Table A1, FOPID: 10 dimensions, where only ~14 % of random pairs are neighbours
    np.array([0.0, 0.0, 0.0, 0.1, 0.1, -20.0, -20.0, -50.0, 0.1, 0.1]),
    np.array([20.0, 20.0, 10.0, 1.5, 1.5, 0.0, 0.0, 0.0, 1.5, 1.5]),
)


@pytest.mark.parametrize("reading", ["personal_best", "current"])
@pytest.mark.parametrize("box", [SIFOFLC_BOX, FOPID_BOX], ids=["sifoflc", "fopid"])
def test_update_matches_an_independent_implementation_of_eqs_10_11(reading: str, box):
    lo, hi = box
    rng = np.random.default_rng(5)
    centre = lo + (hi - lo) * rng.uniform(0.2, 0.8, lo.size)

    def f(x):
        return float(np.sum(((x - centre) / (hi - lo)) ** 2))

    opts = HpsoOptions(generations=6, local_best=reading)
    expected, best = _reference_run(11, lo, hi, f, opts, 6)
    opt = minimize(f, lo, hi, opts, seed=11)
    assert len(opt.history) == 7
    for k, rec in enumerate(opt.history):
        np.testing.assert_allclose(rec.positions, expected[k], rtol=1e-13, atol=0)
    assert opt.best_fitness == pytest.approx(best, rel=1e-12)
    if lo.size == 10:  # the neighbourhood really is partial here, so the test can see it
        assert opt.history[0].neighbours.min() < opts.particles


# -- schedule, bounds, velocity clamp -----------------------------------------------------------
def test_inertia_falls_linearly_from_one_to_0_7_over_the_updates():
    ws = [inertia(k, 20) for k in range(1, 21)]
    assert ws[0] == 1.0 and ws[-1] == pytest.approx(0.7, abs=1e-15)
    np.testing.assert_allclose(np.diff(ws), -0.3 / 19)
    assert inertia(1, 1) == 1.0
    with pytest.raises(HpsoError, match=r"outside 1\.\.20"):
        inertia(0, 20)


def test_velocities_follow_the_inertia_schedule_without_attraction():
    opts = HpsoOptions(particles=4, generations=5, c1=0.0, c2=0.0, init_velocity="uniform",
                       velocity_clamp=0.01)  # fmt: skip
    opt = Hpso(-np.ones(3), np.ones(3), opts, seed=3)
    v = opt.velocities
    assert np.all(v != 0.0)
    for k in range(1, 6):
        opt.tell(np.zeros(4))
        moved = opt.velocities != 0.0  # components clipped at a wall are zeroed
        np.testing.assert_allclose(opt.velocities[moved], (inertia(k, 5) * v)[moved], rtol=1e-14)
        v = opt.velocities


@pytest.mark.parametrize("boundary", ["clamp", "reflect"])
def test_positions_never_leave_the_box_and_velocities_respect_the_clamp(boundary: str):
    lo, hi = np.array([0.1, -150.0, 0.0]), np.array([1.5, -5.0, 20.0])
    opts = HpsoOptions(particles=10, generations=30, boundary=boundary, w_end=1.0)
    rng = np.random.default_rng(0)
    opt = Hpso(lo, hi, opts, seed=5)
    while not opt.done:
        x = opt.ask()
        assert np.all(x >= lo) and np.all(x <= hi)
        assert np.all(np.abs(opt.velocities) <= opt.vmax + 1e-12)
        opt.tell(rng.random(10))  # a noisy objective keeps the swarm moving


def test_bound_clamps_with_zero_velocity_or_reflects_with_negated_velocity():
    x, v = np.array([[1.2, -0.3, 0.5]]), np.array([[2.0, -1.0, 3.0]])
    lo, hi = np.zeros(3), np.ones(3)
    clamp = Hpso(lo, hi, HpsoOptions(particles=1), seed=0)
    xc, vc = clamp.bound(x, v)
    np.testing.assert_allclose(xc, [[1.0, 0.0, 0.5]])
    np.testing.assert_allclose(vc, [[0.0, 0.0, 3.0]])
    reflect = Hpso(lo, hi, HpsoOptions(particles=1, boundary="reflect"), seed=0)
    xr, vr = reflect.bound(np.array([[1.2, -0.3, 0.5], [2.5, -1.25, 1.0]]), np.vstack([v, v]))
    np.testing.assert_allclose(xr, [[0.8, 0.3, 0.5], [0.5, 0.75, 1.0]])
    np.testing.assert_allclose(vr, [[-2.0, 1.0, 3.0], [-2.0, 1.0, 3.0]])


# -- determinism and bookkeeping ----------------------------------------------------------------
def _sphere(x: np.ndarray) -> float:
    return float(np.sum(x**2))


def _rastrigin(x: np.ndarray) -> float:
    return float(10 * x.size + np.sum(x**2 - 10 * np.cos(2 * np.pi * x)))


def test_same_seed_is_bit_identical_and_another_seed_is_not():
    lo, hi = -5 * np.ones(4), 5 * np.ones(4)
    a, b, c = (minimize(_sphere, lo, hi, seed=s) for s in (42, 42, 43))
    for ra, rb in zip(a.history, b.history, strict=True):
        assert np.array_equal(ra.positions, rb.positions)
        assert np.array_equal(ra.fitness, rb.fitness)
    assert not np.array_equal(a.history[0].positions, c.history[0].positions)


def test_ask_is_repeatable_until_tell_and_the_best_is_monotone():
    opt = Hpso(LO2, HI2, HpsoOptions(particles=5, generations=8), seed=9)
    best = np.inf
    while not opt.done:
        assert np.array_equal(opt.ask(), opt.ask())
        rec = opt.tell([_sphere(x - 0.3) for x in opt.ask()])
        assert rec.best_fitness <= best
        best = rec.best_fitness
        assert rec.best_fitness == pytest.approx(np.min([h.fitness.min() for h in opt.history]))
    assert opt.generation == 9 and len(opt.history) == 9


def test_non_finite_fitness_is_never_the_best_while_a_finite_one_exists():
    opt = Hpso(LO2, HI2, HpsoOptions(particles=3, generations=1), seed=2)
    x = opt.ask()
    rec = opt.tell([np.nan, np.inf, 7.0])
    assert rec.best_fitness == 7.0 and np.array_equal(rec.best_position, x[2])
    assert np.isnan(rec.fitness[0]) and rec.mean_fitness == 7.0


def test_zero_generations_evaluates_only_the_initial_swarm():
    opt = Hpso(LO2, HI2, HpsoOptions(particles=3, generations=0), seed=2)
    opt.tell([1.0, 2.0, 3.0])
    assert opt.done
    with pytest.raises(HpsoError, match="generations are done"):
        opt.ask()
    with pytest.raises(HpsoError, match="generations are done"):
        opt.tell([1.0, 2.0, 3.0])


# -- it optimizes --------------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(5))
def test_minimizes_the_sphere_within_the_papers_budget(seed: int):
    # 10 particles x (20 + 1) generations; random search with the same 210 points has a median
    # best of about 2.4 on this box (measured), the HPSO's worst of 50 seeds was 0.52.
    opt = minimize(_sphere, -5 * np.ones(4), 5 * np.ones(4), seed=seed)
    assert opt.best_fitness < 0.6
    assert opt.history[-1].diversity < opt.history[0].diversity


@pytest.mark.parametrize("seed", range(3))
def test_finds_the_rastrigin_basin(seed: int):
    # 2-D Rastrigin (global minimum 0 at the origin, local minima ~1 apart of height ~1, 2, ...);
    # 20 particles x 50 generations: worst of 50 seeds 1.15 (measured), random search median 4.1.
    opts = HpsoOptions(particles=20, generations=50)
    opt = minimize(_rastrigin, -5.12 * np.ones(2), 5.12 * np.ones(2), opts, seed=seed)
    assert opt.best_fitness < 1.2


# -- errors ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"q": 1.5}, r"q = 1.5 is outside \[0.0, 1.0\]"),
        ({"particles": 0}, "particles = 0 is outside"),
        ({"boundary": "wrap"}, "boundary = 'wrap' is not one of: clamp, reflect"),
        ({"local_best": "mean"}, "local_best = 'mean' is not one of"),
    ],
)
def test_options_are_range_checked(changes: dict, match: str):
    with pytest.raises(ConfigError, match=match):
        HpsoOptions(**changes)


@pytest.mark.parametrize(
    ("lo", "hi", "match"),
    [
        ([0.0, 1.0], [1.0, 1.0], "lower bound must be below"),
        ([0.0], [1.0, 2.0], "bounds of shapes"),
        ([0.0, -np.inf], [1.0, 1.0], "finite"),
    ],
)
def test_bad_bounds_are_refused(lo, hi, match: str):
    with pytest.raises(HpsoError, match=match):
        Hpso(lo, hi, seed=0)


def test_a_fitness_vector_of_the_wrong_length_is_refused():
    opt = Hpso(LO2, HI2, HpsoOptions(particles=3), seed=0)
    with pytest.raises(HpsoError, match=r"expected \(3,\)"):
        opt.tell([1.0, 2.0])
