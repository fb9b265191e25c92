"""Two-input zero-order Takagi-Sugeno fuzzy controller on (e, e_dot) (paper Sect. 3.3, Table 1).

Per control step (period h)::

    e_n = k_e e,   e_dot_n = k_edot e_dot                 input normalisation
    u0  = sum_ij mu_i(e_n) mu_j(e_dot_n) u[T(i, j)] / sum_ij mu_i mu_j
    u   = sat(r * u0, +-fin_limit)                        [rad]

with seven sets NL..PL per input (same breakpoints and end-set shape on both), the Toeplitz table
T(i, j) = clip(i + j - 6, -3, 3) + 3 of paper Table 1 (see :mod:`auv_control_node.fuzzy` for the
orientation check), product AND and weighted-average defuzzification (MATLAB ``sugfis`` defaults).

Error rate: by default the backward difference e_dot[n] = (e[n] - e[n-1]) / h. It is the exact
derivative of the first-order-hold interpolant of the sampled error on the last interval (the same
signal the SIFOFLC's Oustaloup filter sees), needs no tuning and adds no filter state. The first
sample uses e_dot = 0 (no history; Simulink's Derivative block also starts at 0). A measured rate
(e.g. from the plant's yaw rate or heave velocity, sign handled by the caller) can be passed to
:meth:`TsFlc.step` instead. The paper tunes only r (Table A1), so k_e = k_edot = 1 by default.

NaN handling and bumpless swap as in :mod:`auv_control_node.sifoflc`: non-finite e is rejected and
the last output held; shadow mode = call :meth:`TsFlc.step` every tick and ignore the output;
:meth:`TsFlc.prime` sets the difference memory so the next rate continues the given line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from auv_contract.errors import ConfigError
from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_contract.paramspec import check_ranges, param
from auv_control_node.fuzzy import DEFAULT_PEAKS, END_SETS, Partition, toeplitz_table, ts_infer
from auv_control_node.oustaloup import check_finite


@dataclass(frozen=True, kw_only=True)
class TsFlcConfig:
    """Parameters of one T-S FLC axis (tuned values: paper Table 3, ``params/ts_flc.yaml``).

    Units, with E the axis error unit (m for depth, rad for heading): r and fin_limit [rad];
    k_e [1/E]; k_edot [s/E]; breakpoints and singletons dimensionless.
    """

    r: float = param(
        1.0,
        "output scale u = r u0 (negative for the depth axis)",
        unit="rad",
        lo=-1e3,
        hi=1e3,
        placeholder=True,
    )
    k_e: float = param(1.0, "error normalisation e_n = k_e e", lo=1e-6, hi=1e6)
    k_edot: float = param(1.0, "rate normalisation e_dot_n = k_edot e_dot", lo=1e-6, hi=1e6)
    breakpoints: tuple[float, ...] = param(
        DEFAULT_PEAKS, "peaks of NL..PL on e_n and e_dot_n", lo=-1e3, hi=1e3, length=7
    )
    singletons: tuple[float, ...] = param(
        DEFAULT_PEAKS, "output singletons of sets NL..PL (Table 1 labels)", lo=-10, hi=10, length=7
    )
    end_sets: str = param("s_shaped", "outer sets: S-shaped or linear", choices=END_SETS)
    fin_limit: float = param(
        FIN_LIMIT_DEFAULT, "output saturation |u| <= fin_limit", unit="rad", lo=1e-3, hi=math.pi / 2
    )

    def __post_init__(self) -> None:
        check_ranges(self)
        Partition(self.breakpoints, self.end_sets)


class TsFlc:
    """T-S FLC core: ``step(e) -> u`` at a fixed period.

    Args:
        config: Axis parameters.
        period: Control period h [s].
    """

    def __init__(self, config: TsFlcConfig, period: float) -> None:
        if not (math.isfinite(period) and period > 0.0):
            raise ConfigError(f"control period = {period!r} s: expected a finite number > 0")
        self.config = config
        self.period = float(period)
        self._inv_h = 1.0 / self.period
        self._part = Partition(config.breakpoints, config.end_sets)
        self._table = toeplitz_table(len(config.breakpoints))
        self._u0 = config.singletons
        self._ke, self._kd = config.k_e, config.k_edot
        self._r, self._lim = config.r, config.fin_limit
        self._u = 0.0
        self._e_prev: float | None = None
        self._rejected = 0

    @property
    def output(self) -> float:
        """Last command u [rad]."""
        return self._u

    @property
    def rejected(self) -> int:
        """Number of non-finite inputs rejected since construction."""
        return self._rejected

    def _law(self, e: float, e_dot: float) -> float:
        u0 = ts_infer(self._ke * e, self._kd * e_dot, self._part, self._part, self._table, self._u0)
        if u0 != u0:
            self._rejected += 1
            return self._u
        self._u = min(max(self._r * u0, -self._lim), self._lim)
        return self._u

    def step(self, e: float, e_dot: float | None = None) -> float:
        """One control step with error ``e`` and optional measured rate ``e_dot`` [unit/s]."""
        if not math.isfinite(e):
            self._rejected += 1
            return self._u
        ep = self._e_prev
        self._e_prev = e
        if e_dot is None or not math.isfinite(e_dot):
            e_dot = 0.0 if ep is None else (e - ep) * self._inv_h
        return self._law(e, e_dot)

    def reset(self) -> None:
        """Back to the just-constructed state (the rejection count is kept)."""
        self._u = 0.0
        self._e_prev = None

    def prime(self, e0: float, e_dot0: float = 0.0) -> float:
        """Initialise for a bumpless swap at (e0, e_dot0); returns this law's command there."""
        check_finite(e0, e_dot0)
        self._e_prev = e0
        return self._law(e0, e_dot0)
