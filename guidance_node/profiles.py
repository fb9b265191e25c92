"""The spiral-dive references as functions of time (pure): ramps with a hold after them.

Paper Sect. 4: "The target depth of AUV motion linearly increases from 0 m to 30 m and the target
yaw angle from 0 deg to 720 deg. The simulation time is 300 s." Each reference here is a ramp from
``start`` to ``end`` beginning at ``ramp_start`` and lasting ``ramp_duration``, constant before it
and held at ``end`` after it. Depth is positive down [m]; yaw is the NED heading [rad], carried
unwrapped (4*pi is two full turns, never folded back into (-pi, pi]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from auv_contract.paramspec import check_ranges, param


@dataclass(frozen=True)
class Ramp:
    """A ramp ``start -> end`` over ``[t0, t0 + duration]``, constant outside."""

    start: float
    end: float
    t0: float
    duration: float

    def value(self, t: float) -> float:
        """Reference value at time ``t`` [s]."""
        if t <= self.t0 or self.duration <= 0.0:
            return self.start if t <= self.t0 else self.end
        if t >= self.t0 + self.duration:
            return self.end
        return self.start + (self.end - self.start) * (t - self.t0) / self.duration

    def rate(self, t: float) -> float:
        """Time derivative at ``t`` [unit/s] (0 outside the ramp; the right derivative at t0)."""
        if self.duration <= 0.0 or t < self.t0 or t >= self.t0 + self.duration:
            return 0.0
        return (self.end - self.start) / self.duration


@dataclass(frozen=True, kw_only=True)
class GuidanceConfig:
    """The spiral-dive references (paper Sect. 4 defaults: 0 -> 30 m, 0 -> 720 deg, 300 s)."""

    depth_start: float = param(
        0.0, "Depth before the ramp (positive down)", unit="m", lo=-10.0, hi=6000.0
    )
    depth_end: float = param(
        30.0, "Depth at and after the end of the ramp", unit="m", lo=-10.0, hi=6000.0
    )
    depth_ramp_start: float = param(0.0, "Sim time the depth ramp starts", unit="s", lo=0.0, hi=1e6)
    depth_ramp_duration: float = param(
        300.0, "Duration of the depth ramp (0 = step)", unit="s", lo=0.0, hi=1e6
    )
    yaw_start: float = param(0.0, "NED yaw before the ramp", unit="rad", lo=-100.0, hi=100.0)
    yaw_end: float = param(
        4.0 * math.pi,
        "NED yaw at and after the end of the ramp (unwrapped; 4 pi = 720 deg)",
        unit="rad",
        lo=-100.0,
        hi=100.0,
    )
    yaw_ramp_start: float = param(0.0, "Sim time the yaw ramp starts", unit="s", lo=0.0, hi=1e6)
    yaw_ramp_duration: float = param(
        300.0, "Duration of the yaw ramp (0 = step)", unit="s", lo=0.0, hi=1e6
    )

    def __post_init__(self) -> None:
        check_ranges(self)

    def depth(self) -> Ramp:
        """The depth reference [m]."""
        return Ramp(
            self.depth_start, self.depth_end, self.depth_ramp_start, self.depth_ramp_duration
        )

    def yaw(self) -> Ramp:
        """The yaw reference [rad]."""
        return Ramp(self.yaw_start, self.yaw_end, self.yaw_ramp_start, self.yaw_ramp_duration)


@dataclass(frozen=True)
class Reference:
    """References at one instant: depth [m, down], yaw [rad, unwrapped] and their rates."""

    t: float
    depth: float
    yaw: float
    depth_rate: float
    yaw_rate: float


class SpiralReference:
    """Evaluates a :class:`GuidanceConfig` at given times."""

    def __init__(self, cfg: GuidanceConfig) -> None:
        self._depth, self._yaw = cfg.depth(), cfg.yaw()

    def at(self, t: float) -> Reference:
        """The references at sim time ``t`` [s]."""
        return Reference(
            t, self._depth.value(t), self._yaw.value(t), self._depth.rate(t), self._yaw.rate(t)
        )
