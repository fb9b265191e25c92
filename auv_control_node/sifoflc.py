"""Single-input fractional-order fuzzy logic controller (SIFOFLC, paper Sect. 3.2-3.3).

Per control step (period h)::

    d   = (D^alpha e + lambda e) / sqrt(1 + lambda^2)     signed distance (paper Eq. 9)
    d_n = k_d * d                                         input normalisation (``input_gain``)
    u0  = SIFLC(d_n)                                      7 sets, Table 2 rules, singletons
    u   = sat(r * u0, +-fin_limit)                        output scale r (paper Fig. 4) [rad]

D^alpha is the FOTF Oustaloup filter of :mod:`auv_control_node.oustaloup`, discretised exactly
with a first-order hold. ``input_gain`` k_d states what the universe [-1, 1] of the breakpoints
means in physical units (for depth, d is in m and m/s^alpha; for yaw in rad and rad/s^alpha);
scaling k_d is the same as scaling every breakpoint by 1/k_d. The output u is the paper's u = r u0;
the sign convention of the fin is applied by the node, not here.

Non-finite input: the sample is rejected (counted in :attr:`Sifoflc.rejected`), the filter
advances with the last valid error held, and the last output is returned, so NaN never leaves.

Bumpless controller swap (at a tick boundary), two ways:

* shadow/tracking: keep the incoming controller running by calling :meth:`Sifoflc.step` with the
  same error every tick and discard its output; its filter is warm at the swap, so its first
  used output is exactly what its law commands for the real error history;
* :meth:`Sifoflc.prime` with the current error and rate: the filter gets the steady state of a ramp
  history, avoiding the zero-state first-sample kick (K e0 = 4266 e0 for alpha = 1.21).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_contract.paramspec import check_ranges, param
from auv_control_node.fuzzy import DEFAULT_PEAKS, END_SETS, Partition, siflc
from auv_control_node.oustaloup import OustaloupParams, check_finite


@dataclass(frozen=True, kw_only=True)
class SifoflcConfig(OustaloupParams):
    """Parameters of one SIFOFLC axis (tuned values: paper Table 3, ``params/sifoflc.yaml``).

    Units, with E the axis error unit (m for depth, rad for heading): alpha [-]; r and fin_limit
    [rad]; lam [s^-alpha] (so that lam e and D^alpha e are both E/s^alpha); input_gain
    [s^alpha/E], making d_n, breakpoints and singletons dimensionless.
    """

    alpha: float = param(
        1.0, "fractional order of the error derivative (Eq. 9)", lo=0.0, hi=1.99, placeholder=True
    )
    r: float = param(
        1.0,
        "output scale u = r u0 (negative for the depth axis)",
        unit="rad",
        lo=-1e3,
        hi=1e3,
        placeholder=True,
    )
    lam: float = param(1.0, "switching-line slope lambda of Eq. 9 (paper: 1)", lo=0.0, hi=100.0)
    input_gain: float = param(1.0, "normalisation d_n = input_gain * d", lo=1e-6, hi=1e6)
    breakpoints: tuple[float, ...] = param(
        DEFAULT_PEAKS, "peaks of NL..PL on d_n (strictly increasing)", lo=-1e3, hi=1e3, length=7
    )
    singletons: tuple[float, ...] = param(
        DEFAULT_PEAKS, "output singletons u0 of rules NL..PL (Table 2)", lo=-10.0, hi=10.0, length=7
    )
    end_sets: str = param("s_shaped", "outer sets: S-shaped (Fig. 5) or linear", choices=END_SETS)
    fin_limit: float = param(
        FIN_LIMIT_DEFAULT, "output saturation |u| <= fin_limit", unit="rad", lo=1e-3, hi=math.pi / 2
    )

    def __post_init__(self) -> None:
        check_ranges(self)
        self.check_band()
        Partition(self.breakpoints, self.end_sets)  # raises ConfigError if not increasing


class Sifoflc:
    """SIFOFLC core: ``step(e) -> u`` at a fixed period (pure Python floats per step).

    Args:
        config: Axis parameters.
        period: Control period h [s] (one :meth:`step` per period).
    """

    def __init__(self, config: SifoflcConfig, period: float) -> None:
        self.config = config
        self.period = float(period)
        self._filter = config.make_filter(config.alpha, self.period)
        self._part = Partition(config.breakpoints, config.end_sets)
        self._u0 = config.singletons
        self._scale = config.input_gain / math.sqrt(1.0 + config.lam**2)
        self._lam = config.lam
        self._r = config.r
        self._lim = config.fin_limit
        self._u = 0.0
        self._d = 0.0
        self._e_last: float | None = None
        self._rejected = 0

    @property
    def output(self) -> float:
        """Last command u [rad] (0 before the first valid sample)."""
        return self._u

    @property
    def distance(self) -> float:
        """Last normalised signed distance d_n (diagnostics)."""
        return self._d

    @property
    def rejected(self) -> int:
        """Number of non-finite inputs rejected since construction."""
        return self._rejected

    def _law(self, frac: float, e: float) -> float:
        d = self._scale * (frac + self._lam * e)
        if not math.isfinite(frac) or d != d:  # overflow (|e| ~ 1e300): hold, restart the filter
            self._rejected += 1
            self._filter.reset()
            return self._u
        self._d = d
        u = self._r * siflc(d, self._part, self._u0)
        self._u = min(max(u, -self._lim), self._lim)
        return self._u

    def step(self, e: float, e_dot: float | None = None) -> float:
        """One control step.

        Args:
            e: Tracking error at this tick (reference minus measurement, axis units).
            e_dot: Optional measured error rate, used only by the split form's integer derivative.

        Returns:
            The saturated command u = sat(r u0) [rad].
        """
        if not math.isfinite(e):
            self._rejected += 1
            if self._e_last is not None:
                self._filter.step(self._e_last)
            return self._u
        if e_dot is not None and not math.isfinite(e_dot):
            e_dot = None
        self._e_last = e
        return self._law(self._filter.step(e, e_dot), e)

    def reset(self) -> None:
        """Back to the just-constructed state (the rejection count is kept)."""
        self._filter.reset()
        self._u = self._d = 0.0
        self._e_last = None

    def prime(self, e0: float, e_dot0: float = 0.0) -> float:
        """Initialise for a bumpless swap: history e(t) = e0 + e_dot0 (t - t0), t <= t0.

        Returns:
            The command of this law at t0 (also stored as :attr:`output`).
        """
        check_finite(e0, e_dot0)
        self._e_last = e0
        return self._law(self._filter.prime(e0, e_dot0), e0)
