"""Robust scores: one particle's scores over the training scenarios, aggregated (pure).

A robust tuning (``EvaluationOptions.scenarios``) flies every particle in each training scenario
(:mod:`tuner.scenarios`) and scores each run by its objective (:mod:`auv_score.objectives`);
the particle's fitness is the aggregate, chosen in the search configuration
(``EvaluationOptions.aggregate``, stored in the results header):

* ``worst``: the largest score (a guarantee over the set, dominated by its hardest scenario);
* ``mean`` (the default): the mean score (good on average; with the constraints' offset of 100
  each infeasible scenario adds 100 / n, so the count of feasible scenarios leads the score);
* ``cvar``: the conditional value at risk, the mean of the worst ``ceil(fraction n)`` scores
  (``cvar_fraction``; 0.25 of 8 scenarios: the worst two). Between the two: a tail measure. A
  scenario no particle can meet (the noise scenario with these unfiltered laws) then decides the
  score alone and the search sees nothing of the others: the worst case and a small CVaR are
  blind until the hardest scenario is met.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from tuner.errors import TunerError

AGGREGATES = ("worst", "mean", "cvar")


class AggregateError(TunerError, ValueError):
    """An unknown aggregate, a fraction outside (0, 1] or no score to aggregate."""


def aggregate(scores: Sequence[float], how: str, fraction: float = 0.25) -> float:
    """The aggregate of ``scores`` (lower is better; module docstring).

    Raises:
        AggregateError: unknown ``how``, ``fraction`` outside (0, 1], or no scores.
    """
    if how not in AGGREGATES:
        raise AggregateError(f"aggregate {how!r}; expected one of: {', '.join(AGGREGATES)}")
    if not scores:
        raise AggregateError("no scores to aggregate")
    values = sorted((float(s) for s in scores), reverse=True)
    if how == "worst":
        return values[0]
    if how == "mean":
        return math.fsum(values) / len(values)
    if not 0.0 < fraction <= 1.0:
        raise AggregateError(f"cvar_fraction = {fraction!r}: expected 0 < fraction <= 1")
    tail = values[: max(1, math.ceil(fraction * len(values) - 1e-9))]
    return math.fsum(tail) / len(tail)
