"""Order statistics and rank tests of the tunings' outcomes (pure; scipy only for the tests).

Median, min, max and quartiles of a sample (numpy's linear-interpolation quartiles); between
groups, Kruskal-Wallis across all and two-sided Mann-Whitney U for each pair (scipy's
``method="auto"``: exact without ties for small samples), and the floor of the exact MWU p that
small groups cannot beat.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Stats:
    """Order statistics of one sample (quartiles: numpy's linear interpolation)."""

    n: int
    median: float
    min: float
    max: float
    q1: float
    q3: float

    @property
    def iqr(self) -> float:
        """Interquartile range q3 - q1."""
        return self.q3 - self.q1


def describe(values: Sequence[float]) -> Stats:
    """Median, min, max and quartiles of the finite ``values`` (all NaN if none is finite)."""
    x = np.asarray([v for v in values if math.isfinite(v)], dtype=float)
    if x.size == 0:
        return Stats(0, *([math.nan] * 5))
    q1, med, q3 = (float(v) for v in np.percentile(x, [25.0, 50.0, 75.0]))
    return Stats(int(x.size), med, float(x.min()), float(x.max()), q1, q3)


def min_mwu_p(n1: int, n2: int) -> float:
    """The smallest two-sided exact Mann-Whitney U p-value of samples of sizes n1, n2.

    Complete separation has probability 1 / C(n1 + n2, n1) each way, so p >= 2 / C(...).
    """
    return min(1.0, 2.0 / math.comb(n1 + n2, n1))


@dataclass(frozen=True)
class PairTest:
    """Two-sided Mann-Whitney U of group ``a`` against group ``b`` (U of ``a``)."""

    a: str
    b: str
    u: float
    p: float


@dataclass(frozen=True)
class RankTests:
    """Kruskal-Wallis across all groups and Mann-Whitney U for every pair."""

    h: float
    p: float
    pairs: tuple[PairTest, ...]
    sizes: dict[str, int] = field(default_factory=dict)


def rank_tests(groups: Mapping[str, Sequence[float]]) -> RankTests:
    """Kruskal-Wallis H and p over ``groups``, and two-sided Mann-Whitney U of each pair.

    Non-finite values are dropped. A test that cannot be computed (a group of fewer than one
    value, or all values equal) gives NaN.
    """
    from scipy.stats import kruskal, mannwhitneyu  # scipy only when the tests are asked for

    clean = {k: [v for v in vals if math.isfinite(v)] for k, vals in groups.items()}
    sizes = {k: len(v) for k, v in clean.items()}
    with warnings.catch_warnings():  # all values tied: scipy divides by zero and warns
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            kw = kruskal(*clean.values())
            h, p = float(kw.statistic), float(kw.pvalue)
        except ValueError:
            h = p = math.nan
        names = list(clean)
        pairs = []
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                try:
                    res = mannwhitneyu(clean[a], clean[b], alternative="two-sided", method="auto")
                    u, pv = float(res.statistic), float(res.pvalue)
                except ValueError:
                    u = pv = math.nan
                pairs.append(PairTest(a, b, u, pv))
    return RankTests(h, p, tuple(pairs), sizes)
