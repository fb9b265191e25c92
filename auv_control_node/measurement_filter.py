"""First-order low-pass filters on the measurements a control axis uses (pure; off by default).

A law that differentiates its error (the SIFOFLC's D^alpha e, the FOPID's D^mu e, the T-S FLC's
error rate) turns sensor noise into fin activity: with 5 cm of depth noise and 0.3 deg of pitch
noise at 20 Hz every tuned set puts the stern plane at its limit most of a run. A real autopilot
filters what it measures. Each measured quantity may have its own filter, a time constant tau [s]
(0 = off: the raw measurement, as in the paper):

    f_k = f_(k-1) + a (m_k - f_(k-1)),   a = 1 - exp(-T / tau),

stepped at the control period T with the measurement m_k of that tick: the exact discretization
of tau f' = m - f for a measurement held over the period. The first measurement initialises the
filter (no start-up transient). A yaw filter integrates the wrapped innovation, so it is
continuous through +-180 deg (its output is unwrapped).

In the small-signal loop (:mod:`auv_control_node.safety`) the filter is a state of the plant's
measured output: :func:`filter_gain` gives ``a``, :func:`augment` the sampled plant with it.
"""

from __future__ import annotations

import math

import numpy as np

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


def augment(
    a: np.ndarray, b: np.ndarray, rows: list[np.ndarray], gains: list[float]
) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    """The sampled plant (a, b) with a filter on each output row (gain 1: unfiltered).

    Filter state s_k = f_(k-1): s_(k+1) = (1 - g) s_k + g c x_k, and the filtered output the
    controller sees, f_k = (1 - g) s_k + g c x_k. Returns (A, B, the filtered output rows) of the
    augmented state [x, s_1, ... (one per filtered row)].
    """
    n = a.shape[0]
    filtered = [i for i, g in enumerate(gains) if g < 1.0]
    m = n + len(filtered)
    big_a = np.zeros((m, m))
    big_a[:n, :n] = a
    big_b = np.vstack([b, np.zeros((len(filtered), b.shape[1]))])
    out = [np.hstack([row, np.zeros((1, len(filtered)))]) for row in rows]
    for j, i in enumerate(filtered):
        g, s = gains[i], n + j
        big_a[s, :n] = g * rows[i][0]
        big_a[s, s] = 1.0 - g
        out[i] = np.hstack([g * rows[i], np.zeros((1, len(filtered)))])
        out[i][0, s] = 1.0 - g
    return big_a, big_b, out
