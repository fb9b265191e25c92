"""Membership functions, SIFLC and 7x7 T-S inference (paper Tables 1-2, Fig. 5)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from auv_contract.errors import ConfigError
from auv_control_node.fuzzy import (
    DEFAULT_PEAKS,
    LABELS7,
    Partition,
    siflc,
    smf,
    toeplitz_table,
    trimf,
    ts_infer,
    zmf,
)

LINEAR = Partition(DEFAULT_PEAKS, "linear")
S_SHAPED = Partition(DEFAULT_PEAKS, "s_shaped")
U0 = DEFAULT_PEAKS

# Paper Table 1 verbatim: columns e = PL PM PS Z NS NM NL; rows e_dot = NL NM NS Z PS PM PL.
TABLE1_COLUMNS = ("PL", "PM", "PS", "Z", "NS", "NM", "NL")
TABLE1 = {
    "NL": "Z  NS NM NL NL NL NL",
    "NM": "PS Z  NS NM NL NL NL",
    "NS": "PM PS Z  NS NM NL NL",
    "Z": "PL PM PS Z  NS NM NL",
    "PS": "PL PL PM PS Z  NS NM",
    "PM": "PL PL PL PM PS Z  NS",
    "PL": "PL PL PL PL PM PS Z",
}


def test_toeplitz_table_matches_paper_table1():
    table = toeplitz_table()
    for edot_label, row in TABLE1.items():
        for e_label, out in zip(TABLE1_COLUMNS, row.split(), strict=True):
            i, j = LABELS7.index(e_label), LABELS7.index(edot_label)
            assert LABELS7[table[i][j]] == out, (e_label, edot_label)


@pytest.mark.parametrize(
    ("x", "tri", "s", "z"),
    [(1.0, 0.0, 0.0, 1.0), (2.0, 0.5, 0.0, 1.0), (3.0, 1.0, 0.0, 1.0), (4.0, 0.5, 0.125, 0.875),
     (5.0, 0.0, 0.5, 0.5), (6.5, 0.0, 0.96875, 0.03125), (7.0, 0.0, 1.0, 0.0),
     (9.0, 0.0, 1.0, 0.0)],
)  # fmt: skip
def test_membership_functions(x, tri, s, z):
    """trimf(x; 1, 3, 5); smf/zmf(x; 3, 7) (MATLAB definitions, spline midpoint at 5)."""
    assert trimf(x, 1.0, 3.0, 5.0) == pytest.approx(tri)
    assert smf(x, 3.0, 7.0) == pytest.approx(s)
    assert zmf(x, 3.0, 7.0) == pytest.approx(z)


def test_s_shapes_are_continuous_complements():
    xs = np.linspace(-1.0, 2.0, 3001)
    s = np.array([smf(x, 0.0, 1.0) for x in xs])
    z = np.array([zmf(x, 0.0, 1.0) for x in xs])
    np.testing.assert_allclose(s + z, 1.0, atol=1e-15)
    assert np.max(np.abs(np.diff(s))) < 3e-3 and np.all(np.diff(s) >= 0)


@pytest.mark.parametrize("part", [LINEAR, S_SHAPED], ids=["linear", "s_shaped"])
def test_active_sets_agree_with_full_memberships(part):
    rng = np.random.default_rng(1)
    for x in rng.uniform(-1.5, 1.5, 500):
        mu = part.memberships(x)
        k, a, b = part.active(x)
        expect = [0.0] * 7
        expect[k], expect[k + 1] = a, b
        np.testing.assert_allclose(mu, expect, atol=1e-15)
        assert sum(1 for m in mu if m > 0) <= 2


def test_siflc_with_linear_shoulders_is_a_lookup_table():
    xs = np.linspace(-1.5, 1.5, 601)
    u0 = [siflc(x, LINEAR, U0) for x in xs]
    np.testing.assert_allclose(u0, np.interp(xs, U0, U0), atol=1e-15)


def test_siflc_s_shaped_outer_segments():
    # smf(0.8; 2/3, 1) = 2 (0.4)^2 = 0.32 and the 2/3 triangle 0.6: (0.32 + 0.6 * 2/3) / 0.92
    assert siflc(0.8, S_SHAPED, U0) == pytest.approx(0.782609, abs=1e-6)
    assert siflc(-0.8, S_SHAPED, U0) == pytest.approx(-0.782609, abs=1e-6)
    inner = np.linspace(-2 / 3, 2 / 3, 101)
    np.testing.assert_allclose([siflc(x, S_SHAPED, U0) for x in inner], inner, atol=1e-15)
    outer = np.linspace(2 / 3, 1.0, 101)
    vals = np.array([siflc(x, S_SHAPED, U0) for x in outer])
    assert np.all(np.diff(vals) > 0) and np.max(np.abs(vals - outer)) < 0.037  # 0.0365 at 0.74
    assert siflc(5.0, S_SHAPED, U0) == 1.0 and siflc(-5.0, S_SHAPED, U0) == -1.0


def _ts_full(e, edot, part, table, u0):
    """All 49 rules: product AND, weighted average (reference)."""
    mu_e, mu_d = part.memberships(e), part.memberships(edot)
    num = den = 0.0
    for i, j in itertools.product(range(7), range(7)):
        w = mu_e[i] * mu_d[j]
        num += w * u0[table[i][j]]
        den += w
    return num / den


@pytest.mark.parametrize("part", [LINEAR, S_SHAPED], ids=["linear", "s_shaped"])
def test_ts_infer_equals_all_49_rules(part):
    table = toeplitz_table()
    rng = np.random.default_rng(2)
    for e, edot in rng.uniform(-1.3, 1.3, (400, 2)):
        assert ts_infer(e, edot, part, part, table, U0) == pytest.approx(
            _ts_full(e, edot, part, table, U0), abs=1e-14
        )


def test_ts_equals_siflc_where_theory_says():
    """Note Sect. 2.4: exact where |e + e_dot| <= 1/3 (linear shoulders), <= 1/12 off elsewhere."""
    table = toeplitz_table()
    grid = np.linspace(-1.0, 1.0, 41)
    inside, outside = [], []
    for e, edot in itertools.product(grid, grid):
        diff = abs(ts_infer(e, edot, LINEAR, LINEAR, table, U0) - siflc(e + edot, LINEAR, U0))
        (inside if abs(e + edot) <= 1 / 3 + 1e-12 else outside).append(diff)
    assert max(inside) < 1e-15
    assert max(outside) == pytest.approx(1 / 12, abs=1e-12)
    assert ts_infer(0.3, 0.2, LINEAR, LINEAR, table, U0) == pytest.approx(0.5, abs=1e-15)


def test_ts_monotone_and_odd():
    table = toeplitz_table()
    for e, edot in np.random.default_rng(3).uniform(-1.2, 1.2, (200, 2)):
        u = ts_infer(e, edot, S_SHAPED, S_SHAPED, table, U0)
        assert ts_infer(-e, -edot, S_SHAPED, S_SHAPED, table, U0) == pytest.approx(-u, abs=1e-15)
        assert ts_infer(e + 0.01, edot, S_SHAPED, S_SHAPED, table, U0) >= u - 1e-15


@pytest.mark.parametrize(
    ("peaks", "end_sets", "match"),
    [((0.0, 1.0, 1.0, 2.0), "linear", "strictly increasing"), ((0.0, 1.0), "linear", "at least 3"),
     (DEFAULT_PEAKS, "gauss", "end_sets 'gauss' is not one of")],
)  # fmt: skip
def test_partition_errors(peaks, end_sets, match):
    with pytest.raises(ConfigError, match=match):
        Partition(peaks, end_sets)


def test_toeplitz_size_error():
    with pytest.raises(ConfigError, match="expected an odd number"):
        toeplitz_table(6)
