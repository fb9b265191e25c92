"""Fractional-order PID (PI^lambda D^mu, Podlubny) on the Oustaloup operator (paper Table 3).

Per control step (period h)::

    u = sat(Kp e + Ki D^-lambda e + Kd D^mu e, +-fin_limit)          [rad]

* D^mu: the FOTF Oustaloup filter of order mu, ``oustaloup_form`` direct (default, as the
  paper's FOTF block) or split, exact first-order-hold discretisation
  (:mod:`auv_control_node.oustaloup`); ``filter_init`` sets its first-sample convention.
* D^-lambda (``integrator``): ``"oustaloup"`` (default, paper-faithful) is the direct filter of
  order -lambda; it has a finite DC gain wb^-lambda (1000^lambda rad/s band), so there is no exact
  integral action below wb. ``"exact"`` realises s^-1 G(1 - lambda) with an exact integrator mode
  (FOMCON ``oustapid`` style; the trapezoidal rule is the FOH-exact integral). The integral branch
  always starts from zero state (no accumulated integral); its first sample is wh^-lambda e0 for
  ``"oustaloup"`` and 0 for ``"exact"``.

Anti-windup (the paper describes none; ``anti_windup``): ``"none"`` (default: a saturation after the
controller, like a Simulink Saturation block) or ``"clamp"``: conditional integration - if the
previous output was saturated and Ki e pushes further in the same direction, the integral branch
keeps its state for this step (its input memory still moves, so the hold stays consistent).

NaN input: rejected, counted, the filters advance with the last valid error, the last output is
held. Bumpless swap: shadow mode (call :meth:`Fopid.step` each tick, ignore the output) keeps both
branches warm; :meth:`Fopid.prime` charges the derivative branch with a ramp history and starts
the integral branch empty, so the first command is Kp e0 + Kd D^mu(ramp) + small.
:meth:`Fopid.track` (back-calculation) sets the integral branch so that the command equals a
given value, e.g. the outgoing controller's last command (:mod:`auv_control_node.swap`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_contract.paramspec import check_ranges, param
from auv_control_node.oustaloup import OustaloupParams, check_finite

INTEGRATORS = ("oustaloup", "exact")
ANTI_WINDUP = ("none", "clamp")


@dataclass(frozen=True, kw_only=True)
class FopidConfig(OustaloupParams):
    """Parameters of one FOPID axis (tuned values: paper Table 3, ``params/fopid.yaml``).

    Units, with E the axis error unit (m for depth, rad for heading): kp [rad/E]; ki
    [rad/(E s^lambda)]; kd [rad s^mu/E]; lam, mu [-]; fin_limit [rad].
    """

    kp: float = param(
        0.0, "proportional gain Kp (E: m or rad)", unit="rad/E", lo=-1e3, hi=1e3, placeholder=True
    )
    ki: float = param(
        0.0,
        "integral gain Ki (E: m or rad)",
        unit="rad/(E s^lambda)",
        lo=-1e3,
        hi=1e3,
        placeholder=True,
    )
    kd: float = param(
        0.0,
        "derivative gain Kd (E: m or rad)",
        unit="rad s^mu/E",
        lo=-1e3,
        hi=1e3,
        placeholder=True,
    )
    lam: float = param(1.0, "integral order lambda (D^-lambda)", lo=0.0, hi=1.99, placeholder=True)
    mu: float = param(1.0, "derivative order mu (D^mu)", lo=0.0, hi=1.99, placeholder=True)
    integrator: str = param(
        "oustaloup", "integral: Oustaloup s^-lambda | exact s^-1 G(1-lambda)", choices=INTEGRATORS
    )
    anti_windup: str = param("none", "none | clamp (conditional integration)", choices=ANTI_WINDUP)
    fin_limit: float = param(
        FIN_LIMIT_DEFAULT, "output saturation |u| <= fin_limit", unit="rad", lo=1e-3, hi=math.pi / 2
    )

    def __post_init__(self) -> None:
        check_ranges(self)
        self.check_band()


class Fopid:
    """FOPID core: ``step(e) -> u`` at a fixed period.

    Args:
        config: Axis parameters.
        period: Control period h [s].
    """

    def __init__(self, config: FopidConfig, period: float) -> None:
        self.config = config
        self.period = float(period)
        cfg = config
        int_order = -1 if cfg.integrator == "exact" else 0
        self._int = cfg.make_filter(-cfg.lam, self.period, int_order=int_order, init="zero")
        self._der = cfg.make_filter(cfg.mu, self.period)
        self._kp, self._ki, self._kd = cfg.kp, cfg.ki, cfg.kd
        self._lim = cfg.fin_limit
        self._clamp = cfg.anti_windup == "clamp"
        self._sat = 0  # sign of the last saturation (0: not saturated)
        self._u = 0.0
        self._e_last: float | None = None
        self._terms = (0.0, 0.0, 0.0)  # e, D^-lambda e, D^mu e of the last valid step
        self._rejected = 0

    @property
    def output(self) -> float:
        """Last command u [rad]."""
        return self._u

    @property
    def rejected(self) -> int:
        """Number of non-finite inputs rejected since construction."""
        return self._rejected

    def _law(self, e: float, i_term: float, d_term: float) -> float:
        u = self._kp * e + self._ki * i_term + self._kd * d_term
        if not (math.isfinite(i_term) and math.isfinite(d_term)) or u != u:
            self._rejected += 1  # overflow (|e| ~ 1e300): hold, restart the filters
            self._int.reset()
            self._der.reset()
            return self._u
        self._terms = (e, i_term, d_term)
        self._sat = 1 if u > self._lim else (-1 if u < -self._lim else 0)
        self._u = min(max(u, -self._lim), self._lim)
        return self._u

    @property
    def can_track(self) -> bool:
        """Whether :meth:`track` can act: Ki != 0 and an integral branch with memory."""
        return self._ki != 0.0 and self._int.memory_rate is not None

    def track(self, u_target: float) -> float:
        """Initialise the integral branch so that this step's command becomes ``u_target``.

        Back-calculation for a bumpless swap, after this tick's :meth:`step`: the integral term
        D^-lambda e is moved (through its slowest mode, :meth:`OustaloupFilter.shift`) so that
        Kp e + Ki D^-lambda e + Kd D^mu e = sat(u_target); the law then continues from there, its
        integral action removing whatever part of the offset the error does not call for.

        Returns:
            The new command (``u_target`` clipped to +-fin_limit).

        Raises:
            ValueError: :attr:`can_track` is false, or ``u_target`` is not finite.
        """
        if not self.can_track:
            raise ValueError("a FOPID without an integral branch (Ki = 0) cannot track")
        if not math.isfinite(u_target):
            raise ValueError(f"cannot track u_target = {u_target!r}")
        target = min(max(u_target, -self._lim), self._lim)
        e, i_term, d_term = self._terms
        i_new = (target - self._kp * e - self._kd * d_term) / self._ki
        self._int.shift(i_new - i_term)
        return self._law(e, i_new, d_term)

    def step(self, e: float, e_dot: float | None = None) -> float:
        """One control step with error ``e`` (``e_dot``: optional rate for a split D^mu)."""
        if not math.isfinite(e):
            self._rejected += 1
            if self._e_last is not None:
                self._int.step(self._e_last, hold=self._hold(self._e_last))
                self._der.step(self._e_last)
            return self._u
        if e_dot is not None and not math.isfinite(e_dot):
            e_dot = None
        self._e_last = e
        return self._law(e, self._int.step(e, hold=self._hold(e)), self._der.step(e, e_dot))

    def _hold(self, e: float) -> bool:
        """Conditional integration: freeze while saturated and Ki e pushes further out."""
        return self._clamp and self._sat * self._ki * e > 0.0

    def reset(self) -> None:
        """Back to the just-constructed state (the rejection count is kept)."""
        self._int.reset()
        self._der.reset()
        self._u, self._sat, self._e_last = 0.0, 0, None

    def prime(self, e0: float, e_dot0: float = 0.0) -> float:
        """Initialise for a bumpless swap at (e0, e_dot0); returns this law's command there."""
        check_finite(e0, e_dot0)
        self._e_last = e0
        i_term = self._int.prime(e0, 0.0, charged=False)
        return self._law(e0, i_term, self._der.prime(e0, e_dot0))
