"""Structural aids any controller type can use, beyond the paper (pure; all off by default).

The paper's laws have no integral action (SIFOFLC, T-S FLC) and no reference feed-forward, so on
the spiral ramp they keep a steady error that the FOPID, which has an integral branch, does not:
a comparison of the laws is then partly a comparison of structures. These aids put every type on
equal terms. Each is an option of the axis, off in the paper's structure:

* **Integral path** (per stage, :class:`IntegralConfig`, parameters ``<stage>.integral.*``):
  ``u_stage = u_law + ki D^-lambda e``, the order-lambda integral of the stage's error on the
  project's Oustaloup operator (``integrator: exact``, the default, realises
  s^-1 G(1 - lambda) with an exact integrator, so there is true integral action at DC; lambda = 1
  is the ordinary integral; ``oustaloup`` is the direct filter of order -lambda, as the FOPID's
  paper-faithful branch). ``ki`` takes the sign of the stage's law (heading r > 0, depth stages
  r < 0). Anti-windup ``clamp`` (default): conditional integration - while the stage output
  is at its limit and ``ki e`` pushes further out, the integral keeps its state.
* **Reference feed-forward** (:class:`~auv_control_node.axis.AxisConfig` ``feedforward``): the
  cascade's pitch command gets the pitch that the depth ramp needs at the measured speed,
  ``theta_ff = -asin(z_dot_ref / u)`` (NED: descending, ``z_dot_ref > 0``, needs nose down; the
  flight-path relation z_dot = -u sin(theta) at zero angle of attack). The relation holds for
  the speed through the water: the odometry's u is over ground, so in a 0.3 m/s current it is
  off by up to 0.3 m/s and the feed-forward with it. ``feedforward_speed`` gives the speed
  through the water the vehicle is commanded to instead (``params/water_speed.yaml``: the
  cruise speed sqrt(X_prop / -X_u|u|) = 1.5436 m/s of the 1500 rpm propeller); a uniform current
  then changes nothing the controllers see (Galilean invariance). The rudder gets
  ``yaw_rate_ff_gain * r_ref`` from the heading ramp's rate (the gain is the rudder a steady turn
  needs per unit yaw rate, a property of the vehicle: ``auv_studies.feedforward.yaw_rate_ff_gain``
  solves the nonlinear model for the mission's steady spiral).

Both act on top of any controller type and survive a type swap (one integral per stage, not per
type).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from auv_contract.paramspec import check_ranges, param
from auv_control_node.oustaloup import OustaloupParams

INTEGRATORS = ("exact", "oustaloup")
ANTI_WINDUP = ("clamp", "none")


@dataclass(frozen=True, kw_only=True)
class IntegralConfig(OustaloupParams):
    """The integral path of one stage (E: the stage's error unit, m or rad)."""

    ki: float = param(
        0.0,
        "integral gain, with the sign of the stage's law (0 = off)",
        unit="rad/(E s^lambda)",
        lo=-1e3,
        hi=1e3,
    )
    lam: float = param(1.0, "integral order lambda (D^-lambda; 1 = ordinary)", lo=0.01, hi=1.99)
    integrator: str = param(
        "exact", "exact: s^-1 G(1-lambda) | oustaloup: s^-lambda filter", choices=INTEGRATORS
    )
    anti_windup: str = param(
        "clamp", "clamp: conditional integration at the limit | none", choices=ANTI_WINDUP
    )

    def __post_init__(self) -> None:
        check_ranges(self)
        self.check_band()

    @property
    def enabled(self) -> bool:
        """Whether the path acts (``ki != 0``)."""
        return self.ki != 0.0


class IntegralPath:
    """``ki D^-lambda e`` with conditional integration; :meth:`term` per control step.

    Args:
        config: The stage's integral settings.
        period: Control period h [s].
    """

    def __init__(self, config: IntegralConfig, period: float) -> None:
        self.config = config
        int_order = -1 if config.integrator == "exact" else 0
        self._filter = config.make_filter(-config.lam, period, int_order=int_order, init="zero")
        self._ki = config.ki
        self._clamp = config.anti_windup == "clamp"
        self._value = 0.0

    @property
    def value(self) -> float:
        """The last integral term ``ki D^-lambda e`` [rad]."""
        return self._value

    def term(self, e: float, pushing_out: int) -> float:
        """The integral term after this step's error ``e``.

        Args:
            e: The stage's error (finite).
            pushing_out: Sign of the stage output's saturation at the previous step (+1, -1, 0).
        """
        hold = self._clamp and pushing_out * self._ki * e > 0.0
        self._value = self._ki * self._filter.step(e, hold=hold)
        return self._value

    def continue_from(self, value: float) -> None:
        """Make this step's term ``value`` [rad] (a bumpless retune: the old path's term), by
        moving the filter's slowest mode; the path integrates with its own gain from there."""
        self._filter.shift((value - self._value) / self._ki)
        self._value = value


def pitch_feedforward(depth_rate: float, speed: float, limit: float) -> float:
    """The pitch [rad] that a depth rate needs at a forward speed, ``-asin(z_dot / u)``.

    Args:
        depth_rate: Reference depth rate z_dot_ref [m/s], positive descending (NED).
        speed: Forward speed u [m/s]; at or below 0.1 m/s no feed-forward is given.
        limit: Largest magnitude returned [rad] (the cascade's pitch limit).

    Returns:
        ``theta_ff`` [rad], nose up positive (so descending gives a negative pitch).
    """
    if not (math.isfinite(depth_rate) and math.isfinite(speed)) or speed <= 0.1:
        return 0.0
    ratio = min(max(depth_rate / speed, -1.0), 1.0)
    return min(max(-math.asin(ratio), -limit), limit)
