"""First-order low-pass filters on the tracking errors a control axis uses (pure; off by default).

A law that differentiates its error (the SIFOFLC's D^alpha e, the FOPID's D^mu e, the T-S FLC's
error rate) turns sensor noise into fin activity: with 5 cm of depth noise and 0.3 deg of pitch
noise at 20 Hz every tuned set puts the stern plane at its limit most of a run. A real autopilot
filters what it measures. Each stage's error (yaw, depth, and the cascade's pitch error) may have
its own filter, a time constant tau [s] (0 = off: the raw measurement, as in the paper):

    f_k = f_(k-1) + a (m_k - f_(k-1)),   a = 1 - exp(-T / tau),

stepped at the control period T with the error m_k of that tick: the exact discretization of
tau f' = m - f for an input held over the period. The first error initialises the filter (no
start-up transient). A yaw filter integrates the wrapped innovation, so it is continuous through
+-180 deg (its output is unwrapped).

The filter acts on the error, not on the measurement: the reference is exact, so the error's
noise is the measurement's, but a ramping reference (the spiral's yaw at 0.042 rad/s, its depth
at 0.1 m/s) passes without the steady lag tau * rate a filtered measurement would have behind
it (a 1 s yaw filter: 2.4 deg). About a fixed reference the two are the same.

In the small-signal loop (:mod:`auv_control_node.safety`) the filter is in series before its
stage: :func:`filter_gain` gives ``a``, :func:`lowpass_ss` the system.
"""

from __future__ import annotations

import math

import numpy as np

from auv_control_node.linear import StateSpace, static_gain
from auv_control_node.tracking import wrap_pi


def filter_gain(tau: float, period: float) -> float:
    """The filter's update gain ``a`` for time constant ``tau`` [s] at ``period`` [s] (1 = off)."""
    if tau < 0.0 or period <= 0.0:
        raise ValueError(f"tau = {tau!r} s, period = {period!r} s: expected tau >= 0, period > 0")
    return 1.0 if tau == 0.0 else -math.expm1(-period / tau)


class LowPass:
    """One measured quantity's filter (``angle``: the innovation is wrapped into (-pi, pi])."""

    def __init__(self, tau: float, period: float, *, angle: bool = False) -> None:
        self.gain = filter_gain(tau, period)
        self.angle = angle
        self.value = math.nan
        """The filtered value (NaN before the first measurement) [unit of the measurement]."""

    @property
    def enabled(self) -> bool:
        """Whether it filters at all (tau > 0)."""
        return self.gain < 1.0

    def step(self, measured: float) -> float:
        """Filter one measurement (a non-finite one is the caller's to refuse)."""
        if not self.enabled:
            return measured
        if math.isnan(self.value):
            self.value = measured
        else:
            innovation = measured - self.value
            if self.angle:
                innovation = wrap_pi(innovation)
            self.value += self.gain * innovation
        return self.value


def lowpass_ss(gain: float, period: float) -> StateSpace:
    """The filter as a discrete system of its input (state s_k = f_(k-1)):
    s_(k+1) = (1 - g) s_k + g e_k, f_k = (1 - g) s_k + g e_k; gain 1 (off) is a unit gain."""
    if gain >= 1.0:
        return static_gain(1.0, period)
    keep = 1.0 - gain
    return StateSpace(np.array([[keep]]), np.array([[gain]]), np.array([[keep]]), gain, period)
