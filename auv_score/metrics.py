"""Time-response metrics of sampled signals: steady value, settling, oscillations, ITAE.

Pure numpy (no rclpy). Every function takes the sample times ``t`` [s] and the samples ``x`` (any
unit) as 1-D arrays, accepts non-uniform sampling, and evaluates only the part of the record in the
scoring window ``[t0, t_end]``. A window edge that falls between two samples is given a linearly
interpolated sample, so results do not depend on where the grid happens to lie.

Definitions (the proposed reading of the paper's Eq. 12 terms, see the README "Scoring" section):

* steady value ``x_ss``: time-weighted (trapezoidal) mean of ``x`` over the last ``window`` seconds
  of the scoring window;
* band half-width ``delta = max(fraction * max(|x_ss|, A), floor)`` with
  ``A = max |x - x_ss|`` over the scoring window (``basis="max"``; ``"steady"`` uses ``|x_ss|``,
  ``"excursion"`` uses ``A``);
* settling time: time after ``t0`` of the last exit from ``|x - x_ss| <= delta``, linearly
  interpolated; 0 if never outside; ``t_end - t0`` and ``settled=False`` if outside at the end;
* oscillation count: crossings of ``x_ss`` with hysteresis ``+-delta`` (``mode="crossings"``), or
  half of that (``mode="half_crossings"``);
* ITAE: ``integral (t - t0) |e(t)| dt`` over the scoring window, trapezoidal.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from auv_score.errors import SignalError

if TYPE_CHECKING:
    from numpy.typing import ArrayLike, NDArray

BAND_BASES = ("max", "steady", "excursion")
OSCILLATION_MODES = ("crossings", "half_crossings")


@dataclass(frozen=True)
class Band:
    """The settling band around the steady value.

    Attributes:
        steady: Steady value ``x_ss`` [unit of x].
        delta: Band half-width [unit of x], > 0.
    """

    steady: float
    delta: float

    @property
    def lower(self) -> float:
        """Lower band edge ``x_ss - delta`` [unit of x]."""
        return self.steady - self.delta

    @property
    def upper(self) -> float:
        """Upper band edge ``x_ss + delta`` [unit of x]."""
        return self.steady + self.delta


@dataclass(frozen=True)
class Settling:
    """Result of :func:`settling_time`.

    Attributes:
        time: Settling time measured from ``t0`` [s]; ``t_end - t0`` when not settled.
        settled: False if the signal is still outside the band at the last sample.
        band: The band used.
    """

    time: float
    settled: bool
    band: Band


def _window(
    t: ArrayLike, x: ArrayLike, t0: float, t_end: float | None, name: str = "x"
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Validate a signal and cut it to ``[t0, t_end]``, interpolating samples at the edges."""
    tt = np.asarray(t, dtype=float)
    xx = np.asarray(x, dtype=float)
    if tt.ndim != 1 or xx.ndim != 1:
        raise SignalError(f"t and {name} must be 1-D, got shapes {tt.shape} and {xx.shape}")
    if tt.size != xx.size:
        raise SignalError(f"t has {tt.size} samples but {name} has {xx.size}")
    if tt.size < 2:
        raise SignalError(f"{name} has {tt.size} sample(s), at least 2 are needed")
    for label, arr in (("t", tt), (name, xx)):
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise SignalError(f"{label} is not finite at sample {bad[0]} ({float(arr[bad[0]])})")
    steps = np.diff(tt)
    if np.any(steps <= 0.0):
        k = int(np.flatnonzero(steps <= 0.0)[0])
        raise SignalError(f"t must be strictly increasing; t[{k + 1}] = {tt[k + 1]} <= {tt[k]}")
    end = tt[-1] if t_end is None else float(t_end)
    if not (tt[0] <= t0 < end <= tt[-1]):
        raise SignalError(
            f"scoring window [{t0}, {end}] s is not inside the record [{tt[0]}, {tt[-1]}] s"
        )
    inner = (tt > t0) & (tt < end)
    edges = np.interp([t0, end], tt, xx)
    tw = np.concatenate(([t0], tt[inner], [end]))
    xw = np.concatenate((edges[:1], xx[inner], edges[1:]))
    return tw, xw


def _steady(tw: NDArray[np.float64], xw: NDArray[np.float64], window: float) -> float:
    """Time-weighted mean over the last ``window`` seconds of an already cut signal."""
    if not window > 0.0:
        raise SignalError(f"steady window = {window} s must be > 0")
    start = tw[-1] - window
    if start < tw[0] - 1e-9 * max(1.0, abs(tw[0])):
        raise SignalError(
            f"steady window {window} s is longer than the scoring window {tw[-1] - tw[0]:.6g} s"
        )
    ts, xs = _window(tw, xw, max(start, tw[0]), None)
    return float(np.trapezoid(xs, ts) / (ts[-1] - ts[0]))


def steady_value(t: ArrayLike, x: ArrayLike, window: float, *, t0: float | None = None) -> float:
    """Steady value: time-weighted mean of ``x`` over the last ``window`` seconds.

    Args:
        t: Sample times [s], strictly increasing (non-uniform allowed).
        x: Samples [any unit].
        window: Averaging window at the end of the record ``T_w`` [s], > 0.
        t0: Start of the scoring window [s]; the window must fit after it. Default: ``t[0]``.

    Returns:
        ``x_ss`` [unit of x].

    Raises:
        SignalError: invalid signal, or ``window`` longer than the record.
    """
    tw, xw = _window(t, x, _start(t, t0), None)
    return _steady(tw, xw, window)


def _start(t: ArrayLike, t0: float | None) -> float:
    if t0 is not None:
        return float(t0)
    tt = np.asarray(t, dtype=float)
    if tt.size == 0:
        raise SignalError("x has 0 sample(s), at least 2 are needed")
    return float(tt.flat[0])


def _band(
    tw: NDArray[np.float64],
    xw: NDArray[np.float64],
    *,
    window: float,
    fraction: float,
    floor: float,
    basis: str,
) -> Band:
    if basis not in BAND_BASES:
        raise SignalError(f"band basis {basis!r} is not one of: {', '.join(BAND_BASES)}")
    if not (fraction > 0.0 and floor >= 0.0):
        raise SignalError(f"need fraction > 0 and floor >= 0, got {fraction} and {floor}")
    steady = _steady(tw, xw, window)
    excursion = float(np.max(np.abs(xw - steady)))
    scale = {"max": max(abs(steady), excursion), "steady": abs(steady), "excursion": excursion}
    delta = max(fraction * scale[basis], floor)
    if not delta > 0.0:
        raise SignalError("band half-width is 0: give a floor > 0 for a constant or zero signal")
    return Band(steady=steady, delta=delta)


def settling_band(
    t: ArrayLike,
    x: ArrayLike,
    *,
    t0: float | None = None,
    t_end: float | None = None,
    window: float = 10.0,
    fraction: float = 0.05,
    floor: float = 1e-6,
    basis: str = "max",
) -> Band:
    """The ``+-delta`` band around the steady value (paper Eq. 12, "+-5 % of the steady value").

    ``delta = max(fraction * S, floor)`` where ``S = max(|x_ss|, A)`` for ``basis="max"``,
    ``|x_ss|`` for ``"steady"`` and ``A`` for ``"excursion"``; ``A = max |x - x_ss|`` on
    ``[t0, t_end]``. ``"max"`` gives 5 % of the total change for a step from rest and 5 % of the
    transient excursion when ``x_ss`` is about 0 (a literal 5 % of ``|x_ss|`` would be empty then).

    Args:
        t: Sample times [s], strictly increasing.
        x: Samples [any unit].
        t0: Start of the scoring window [s]. Default: ``t[0]``.
        t_end: End of the scoring window [s]. Default: ``t[-1]``.
        window: Steady-value window ``T_w`` at the end of the scoring window [s].
        fraction: Relative band half-width (0.05 = +-5 %).
        floor: Smallest half-width [unit of x], so a constant signal has a band.
        basis: ``"max"`` | ``"steady"`` | ``"excursion"`` (see above).

    Raises:
        SignalError: invalid signal or options.
    """
    tw, xw = _window(t, x, _start(t, t0), t_end)
    return _band(tw, xw, window=window, fraction=fraction, floor=floor, basis=basis)


def settling_time(
    t: ArrayLike,
    x: ArrayLike,
    *,
    t0: float | None = None,
    t_end: float | None = None,
    window: float = 10.0,
    fraction: float = 0.05,
    floor: float = 1e-6,
    basis: str = "max",
    band: Band | None = None,
) -> Settling:
    """Settling time: last exit from the band, linearly interpolated, measured from ``t0``.

    0 if the signal never leaves the band; ``t_end - t0`` with ``settled=False`` if it is still
    outside at the last sample. Band arguments as in :func:`settling_band`; a precomputed ``band``
    overrides them.

    Returns:
        :class:`Settling` (time [s], settled flag, band).

    Raises:
        SignalError: invalid signal or options.
    """
    tw, xw = _window(t, x, _start(t, t0), t_end)
    if band is None:
        band = _band(tw, xw, window=window, fraction=fraction, floor=floor, basis=basis)
    dev = xw - band.steady
    outside = np.flatnonzero(np.abs(dev) > band.delta)
    if outside.size == 0:
        return Settling(time=0.0, settled=True, band=band)
    k = int(outside[-1])
    if k == tw.size - 1:
        return Settling(time=float(tw[-1] - tw[0]), settled=False, band=band)
    edge = np.copysign(band.delta, dev[k])
    frac = (dev[k] - edge) / (dev[k] - dev[k + 1])
    t_exit = tw[k] + frac * (tw[k + 1] - tw[k])
    return Settling(time=float(t_exit - tw[0]), settled=True, band=band)


def oscillation_count(
    t: ArrayLike,
    x: ArrayLike,
    *,
    mode: str = "crossings",
    t0: float | None = None,
    t_end: float | None = None,
    window: float = 10.0,
    fraction: float = 0.05,
    floor: float = 1e-6,
    basis: str = "max",
    band: Band | None = None,
) -> float:
    """Oscillation count ("vibration times", paper Eq. 12): crossings of ``x_ss`` with hysteresis.

    A side state is set when ``x - x_ss > +delta`` or ``< -delta``; each flip of the state counts
    one crossing. Excursions inside the band never count, so every counted crossing lies before the
    settling time. ``mode="half_crossings"`` returns half that number (the textbook "number of
    oscillations"; may end in .5). Band arguments as in :func:`settling_band`.

    Returns:
        The count [1], as a float.

    Raises:
        SignalError: invalid signal, options or ``mode``.
    """
    if mode not in OSCILLATION_MODES:
        raise SignalError(
            f"oscillation mode {mode!r} is not one of: {', '.join(OSCILLATION_MODES)}"
        )
    tw, xw = _window(t, x, _start(t, t0), t_end)
    if band is None:
        band = _band(tw, xw, window=window, fraction=fraction, floor=floor, basis=basis)
    dev = xw - band.steady
    side = np.sign(dev) * (np.abs(dev) > band.delta)
    sides = side[side != 0.0]
    flips = int(np.count_nonzero(np.diff(sides)))
    return float(flips) if mode == "crossings" else flips / 2.0


def itae(
    t: ArrayLike, e: ArrayLike, *, t0: float | None = None, t_end: float | None = None
) -> float:
    """Integral of time-weighted absolute error ``integral_{t0}^{t_end} (t - t0) |e(t)| dt``.

    Trapezoidal on the samples (non-uniform allowed), with interpolated samples at the window
    edges.

    Args:
        t: Sample times [s], strictly increasing.
        e: Error samples [any unit, e.g. m or rad].
        t0: Start of the window and origin of the time weight [s]. Default: ``t[0]``.
        t_end: End of the window [s]. Default: ``t[-1]``.

    Returns:
        ITAE [unit of e * s^2].

    Raises:
        SignalError: invalid signal or window.
    """
    tw, ew = _window(t, e, _start(t, t0), t_end, name="e")
    return float(np.trapezoid((tw - tw[0]) * np.abs(ew), tw))
