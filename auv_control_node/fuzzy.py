"""Membership functions and exact inference for the single-input and the 7x7 T-S fuzzy controllers.

Input partition (paper Fig. 5a; evenly spaced normalised sets, the usual choice when a paper gives
none): peaks c_0 < ... < c_{n-1};
inner sets are triangles tri(c_{k-1}, c_k, c_{k+1}) with their feet on the neighbours' peaks
(Ruspini partition), the end sets are MATLAB-style S-shaped ``zmf(c_0, c_1)`` / ``smf(c_{n-2},
c_{n-1})`` (``end_sets="s_shaped"``, paper) or linear shoulders (``"linear"``); both saturate at 1
beyond the outer peaks. At most two adjacent sets fire for any input, so both inferences below are
evaluated exactly from the two active sets of each input (all other rules fire with degree 0).

* Single-input FLC (paper Table 2: set k -> singleton k; weighted average = centre of gravity of
  singletons): u0 = (mu_k u_k + mu_{k+1} u_{k+1}) / (mu_k + mu_{k+1}). With linear shoulders this is
  linear interpolation (a lookup table); S-shaped ends make only the two outer segments nonlinear.
* Two-input zero-order T-S FLC (paper Table 1; Toeplitz rule table, product AND, weighted average).

Paper Table 1 lists e from PL to NL left to right and e_dot from NL to PL top to bottom; read that
way its output label is clip(label(e) + label(e_dot)) with labels NL..PL = -3..3, i.e. the output
index ``clip(i + j - 6, -3, 3) + 3`` for set indices i (e) and j (e_dot) counted from NL = 0. The
output grows with both e and e_dot, as the signed distance d = (e_dot + lambda e)/sqrt(1 + lambda^2)
of paper Eq. 9 does.
"""

from __future__ import annotations

import bisect
import itertools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from auv_contract.errors import ConfigError

if TYPE_CHECKING:
    from collections.abc import Sequence

END_SETS = ("s_shaped", "linear")
LABELS7 = ("NL", "NM", "NS", "Z", "PS", "PM", "PL")
DEFAULT_PEAKS = (-1.0, -2.0 / 3.0, -1.0 / 3.0, 0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0)
"""Default peaks of the normalised universe [-1, 1], evenly spaced (the paper gives none)."""


def trimf(x: float, a: float, b: float, c: float) -> float:
    """Triangle with feet a, c and peak b (MATLAB ``trimf``), a < b < c."""
    if x <= a or x >= c:
        return 0.0
    return (x - a) / (b - a) if x <= b else (c - x) / (c - b)


def smf(x: float, a: float, b: float) -> float:
    """MATLAB ``smf(x, [a b])``: 0 below a, quadratic spline up to 1 at b, 1 beyond."""
    if x <= a:
        return 0.0
    if x >= b:
        return 1.0
    t = (x - a) / (b - a)
    return 2.0 * t * t if t <= 0.5 else 1.0 - 2.0 * (1.0 - t) ** 2


def zmf(x: float, a: float, b: float) -> float:
    """MATLAB ``zmf(x, [a b])``: 1 below a, quadratic spline down to 0 at b, 0 beyond."""
    if x <= a:
        return 1.0
    if x >= b:
        return 0.0
    t = (x - a) / (b - a)
    return 1.0 - 2.0 * t * t if t <= 0.5 else 2.0 * (1.0 - t) ** 2


@dataclass(frozen=True)
class Partition:
    """A Ruspini-type fuzzy partition of one input universe.

    Args:
        peaks: Strictly increasing peak positions c_k (at least 3) [normalised input units].
        end_sets: ``"s_shaped"`` (zmf/smf outer sets) or ``"linear"`` shoulders.
    """

    peaks: tuple[float, ...]
    end_sets: str = "s_shaped"

    def __post_init__(self) -> None:
        peaks = tuple(float(c) for c in self.peaks)
        object.__setattr__(self, "peaks", peaks)
        if len(peaks) < 3 or not all(math.isfinite(c) for c in peaks):
            raise ConfigError(f"breakpoints {peaks}: expected at least 3 finite values")
        if any(b <= a for a, b in itertools.pairwise(peaks)):
            raise ConfigError(f"breakpoints {peaks}: expected strictly increasing values")
        if self.end_sets not in END_SETS:
            raise ConfigError(f"end_sets {self.end_sets!r} is not one of: {', '.join(END_SETS)}")

    def active(self, x: float) -> tuple[int, float, float]:
        """The two sets that can fire at ``x``: ``(k, mu_k, mu_{k+1})``."""
        c = self.peaks
        last = len(c) - 2
        if x <= c[0]:
            return 0, 1.0, 0.0
        if x >= c[-1]:
            return last, 0.0, 1.0
        k = min(bisect.bisect_right(c, x) - 1, last)
        t = (x - c[k]) / (c[k + 1] - c[k])
        left, right = 1.0 - t, t
        if (k == 0 or k == last) and self.end_sets == "s_shaped":
            if k == 0:
                left = zmf(x, c[0], c[1])
            if k == last:
                right = smf(x, c[last], c[last + 1])
        return k, left, right

    def memberships(self, x: float) -> list[float]:
        """Degree of every set at ``x`` (reference evaluation, one value per set)."""
        c = self.peaks
        n = len(c)
        out = [trimf(x, c[k - 1], c[k], c[k + 1]) for k in range(1, n - 1)]
        if self.end_sets == "s_shaped":
            low, high = zmf(x, c[0], c[1]), smf(x, c[n - 2], c[n - 1])
        else:
            low = 1.0 if x <= c[0] else max(0.0, (c[1] - x) / (c[1] - c[0]))
            high = 1.0 if x >= c[-1] else max(0.0, (x - c[n - 2]) / (c[n - 1] - c[n - 2]))
        return [low, *out, high]


def siflc(x: float, partition: Partition, singletons: Sequence[float]) -> float:
    """Single-input FLC output u0 (paper Table 2 rules, singletons, weighted average).

    Args:
        x: Normalised signed distance d_n.
        partition: Input sets NL..PL.
        singletons: Output value of rule k (same length as the partition).
    """
    k, a, b = partition.active(x)
    return (a * singletons[k] + b * singletons[k + 1]) / (a + b)


def toeplitz_table(n: int = 7) -> tuple[tuple[int, ...], ...]:
    """Output-set index of rule (i, j): ``clip(i + j - (n - 1), -h, h) + h``, h = n // 2.

    ``table[i][j]`` is the consequent for e in set i and e_dot in set j (0 = NL); for n = 7 this is
    paper Table 1 read with its reversed e columns (module docstring).
    """
    if n < 3 or n % 2 == 0:
        raise ConfigError(f"Toeplitz table size {n}: expected an odd number >= 3")
    h = n // 2
    return tuple(tuple(min(max(i + j - 2 * h, -h), h) + h for j in range(n)) for i in range(n))


def ts_infer(
    e: float,
    e_dot: float,
    part_e: Partition,
    part_d: Partition,
    table: Sequence[Sequence[int]],
    singletons: Sequence[float],
) -> float:
    """Zero-order T-S output u0 for normalised (e, e_dot): product AND, weighted average.

    Only the 2 x 2 active rules contribute; the result equals the full 49-rule sum.
    """
    i, ea, eb = part_e.active(e)
    j, da, db = part_d.active(e_dot)
    row0, row1 = table[i], table[i + 1]
    num = ea * (da * singletons[row0[j]] + db * singletons[row0[j + 1]]) + eb * (
        da * singletons[row1[j]] + db * singletons[row1[j + 1]]
    )
    return num / ((ea + eb) * (da + db))
