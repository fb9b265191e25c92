"""Oustaloup rational approximation of s^alpha (FOTF ``ousta_fod``) and its exact streaming filter.

Continuous filter (paper Eq. 8; FOTF ``ousta_fod``, k = 1..N)::

    s^alpha ~ G(s) = K * prod_{k=1..N} (s + w'_k) / (s + w_k)
    w'_k = wb * wu^((2k - 1 - alpha)/N),  w_k = wb * wu^((2k - 1 + alpha)/N),
    wu = sqrt(wh / wb),  K = wh^alpha.

The formula is applied as is to any real order, including alpha > 1 and alpha < 0 (as FOTF does;
no integer split in the *direct* form). Integer alpha: the formula is still applied (FOTF 2017
behaviour); zeros and poles then cancel pairwise, leaving the band-limited integer operator
(alpha = 0: G = 1 exactly; alpha = 1: G = wh (s + wb)/(s + wh)). The *split* form realises
s^m * G(alpha - m) with m = floor(alpha), so an integer order is exact there (FOTF 2022 behaviour).
The older Xue/FOMCON convention with k = -M..M (2M + 1 pairs) is this formula with n = 2M + 1.
A transfer function run from zero state approximates the Riemann-Liouville/Grunwald-Letnikov
derivative; the paper's Caputo form (Eq. 6) differs from it only by initial-value terms.

Discretisation (the triangle-hold equivalent of Franklin, Powell and Workman, *Digital Control of
Dynamic Systems*, 3rd ed., 1998, applied mode by mode): partial fractions
G(s) = K + sum_k c_k/(s + w_k) give modes x_k' = -w_k x_k + e, y = K e + sum_k c_k x_k, updated
exactly under a first-order hold (e linear between samples)::

    x_k[n+1] = phi_k x_k[n] + g0_k e[n] + g1_k e[n+1],   phi_k = exp(-w_k h)
    y[n+1]   = K e[n+1] + sum_k c_k x_k[n+1]

This equals the continuous filter's response to the piecewise-linear interpolant of the samples
(no ZOH ``K(1 - z^-1)`` artifact, no Tustin ringing) and is stable for any step h.

Split form, integer part m (``int_order``):

* m = 1: s G(b) = K s + P(s), P proper (same modes). The ``K s`` term uses the backward difference
  (e[n] - e[n-1])/h, which is the exact derivative of the first-order-hold interpolant on the last
  interval, so the output is exactly the left-limit response of s G(b) to that interpolant. A
  measured rate can be passed to :meth:`OustaloupFilter.step` instead.
* m = -1: G(b)/s has an exact integrator mode (w = 0; the FOH update is the trapezoidal rule).
* |m| > 1 is rejected (orders in [-1, 2) cover every range of the paper's Table A1).

Initial conditions (``init``): ``"zero"`` (default, Simulink-like): zero state with e applied from
t = 0, so the first sample gives the kick y[0] = K e[0] (direct; 4266 e[0] for alpha = 1.21) or
K e[0]/h (split, m = 1). ``"precharged"``: the first sample sets the steady state of a constant
history, x_k = e[0]/w_k, so y[0] = G(0) e[0] = wb^alpha e[0]. :meth:`OustaloupFilter.prime`
sets the steady state of a ramp history for bumpless controller swaps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from auv_contract.errors import ConfigError
from auv_contract.paramspec import param

if TYPE_CHECKING:
    from collections.abc import Iterator

    from numpy.typing import ArrayLike, NDArray

FORMS = ("direct", "split")
INITS = ("zero", "precharged")


@dataclass(frozen=True)
class Zpk:
    """Zeros, poles [rad/s, s-plane, negative reals] and gain of a rational filter."""

    zeros: tuple[float, ...]
    poles: tuple[float, ...]
    gain: float

    def __iter__(self) -> Iterator[object]:
        """Unpack as ``z, p, k`` (scipy's zpk order)."""
        return iter((self.zeros, self.poles, self.gain))


def _check_band(n: int, wb: float, wh: float) -> None:
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ConfigError(f"Oustaloup order n = {n!r}: expected a whole number >= 1")
    if not (math.isfinite(wb) and math.isfinite(wh) and 0.0 < wb < wh):
        raise ConfigError(f"Oustaloup band [{wb}, {wh}] rad/s: expected 0 < wb < wh, finite")


def oustaloup_zpk(alpha: float, n: int = 4, wb: float = 1e-3, wh: float = 1e3) -> Zpk:
    """The FOTF ``ousta_fod`` filter approximating s^alpha on [wb, wh] (paper Eq. 8).

    Args:
        alpha: Order, any finite real (integer orders: see the module docstring).
        n: Number of pole/zero pairs (FOTF k = 1..N convention).
        wb: Lower band edge [rad/s].
        wh: Upper band edge [rad/s].

    Returns:
        Zeros -w'_k, poles -w_k (ascending corner frequency) and gain K = wh^alpha.
    """
    if not math.isfinite(alpha):
        raise ConfigError(f"Oustaloup order alpha = {alpha!r}: expected a finite number")
    _check_band(n, wb, wh)
    wu = math.sqrt(wh / wb)
    zeros = tuple(-wb * wu ** ((2 * k - 1 - alpha) / n) for k in range(1, n + 1))
    poles = tuple(-wb * wu ** ((2 * k - 1 + alpha) / n) for k in range(1, n + 1))
    return Zpk(zeros, poles, wh**alpha)


@dataclass(frozen=True)
class Modal:
    """Diagonal form y = D e + sum_k c_k x_k, x_k' = -w_k x_k + e, i.e. D + sum c_k/(s + w_k)."""

    feedthrough: float
    rates: tuple[float, ...]
    """Mode rates w_k >= 0 [rad/s] (0 = exact integrator)."""
    residues: tuple[float, ...]

    def response(self, w: ArrayLike) -> NDArray[np.complex128]:
        """Frequency response at angular frequencies ``w`` [rad/s]."""
        s = 1j * np.asarray(w, dtype=float)
        out = np.full(s.shape, self.feedthrough, dtype=complex)
        for rate, c in zip(self.rates, self.residues, strict=True):
            out += c / (s + rate)
        return out

    def step_response(self, t: ArrayLike) -> NDArray[np.float64]:
        """Continuous zero-state response to e = 1 for t >= 0 (value at t = 0+)."""
        t = np.asarray(t, dtype=float)
        out = np.full(t.shape, self.feedthrough)
        for rate, c in zip(self.rates, self.residues, strict=True):
            out += c * (t if rate == 0.0 else -np.expm1(-rate * t) / rate)
        return out

    def ramp_response(self, t: ArrayLike) -> NDArray[np.float64]:
        """Continuous zero-state response to e = t [1/s] for t >= 0."""
        t = np.asarray(t, dtype=float)
        out = self.feedthrough * t
        for rate, c in zip(self.rates, self.residues, strict=True):
            if rate == 0.0:
                out = out + c * t * t / 2.0
            else:
                out = out + c * (t / rate + np.expm1(-rate * t) / rate**2)
        return out


def modal_form(zpk: Zpk) -> Modal:
    """Partial fractions of a biproper zpk with simple real poles.

    c_k = K prod_j (w'_j - w_k) / prod_{j != k} (w_j - w_k), written with s-plane roots.
    """
    z, p, k = zpk.zeros, zpk.poles, zpk.gain
    residues = []
    for i, pi in enumerate(p):
        num = math.prod(pi - zj for zj in z)
        den = math.prod(pi - pj for j, pj in enumerate(p) if j != i)
        residues.append(k * num / den)
    return Modal(k, tuple(-pi for pi in p), tuple(residues))


def _integrated(g: Modal) -> Modal:
    """G(s)/s: an exact integrator mode with residue G(0) plus modes -c_k/w_k."""
    dc = g.feedthrough + sum(c / w for w, c in zip(g.rates, g.residues, strict=True))
    res = tuple(-c / w for w, c in zip(g.rates, g.residues, strict=True))
    return Modal(0.0, (0.0, *g.rates), (dc, *res))


def _times_s_proper_part(g: Modal) -> Modal:
    """P(s) = s G(s) - K s = sum c_k - sum c_k w_k/(s + w_k)."""
    res = tuple(-c * w for w, c in zip(g.rates, g.residues, strict=True))
    return Modal(sum(g.residues), g.rates, res)


def operator_modal(
    alpha: float, *, n: int = 4, wb: float = 1e-3, wh: float = 1e3, int_order: int = 0
) -> tuple[float, Modal]:
    """The realisation s^m G(alpha - m) as (rate gain, proper part), m = ``int_order``.

    Returns ``(k_rate, modal)`` with output ``k_rate * de/dt + modal(e)``; ``k_rate`` is non-zero
    only for m = 1 (it is then the gain of G(alpha - 1)).
    """
    if int_order not in (-1, 0, 1):
        raise ConfigError(
            f"integer part m = {int_order} of alpha = {alpha}: expected -1, 0 or 1 "
            "(the split form covers orders in [-1, 2))"
        )
    g = modal_form(oustaloup_zpk(alpha - int_order, n, wb, wh))
    keep = [i for i, c in enumerate(g.residues) if c != 0.0]  # integer orders cancel exactly
    g = Modal(g.feedthrough, tuple(g.rates[i] for i in keep), tuple(g.residues[i] for i in keep))
    if int_order == -1:
        return 0.0, _integrated(g)
    if int_order == 1:
        return g.feedthrough, _times_s_proper_part(g)
    return 0.0, g


def split_order(alpha: float, form: str) -> int:
    """Integer part m used by ``form``: 0 for ``"direct"``, floor(alpha) for ``"split"``."""
    if form not in FORMS:
        raise ConfigError(f"Oustaloup form {form!r} is not one of: {', '.join(FORMS)}")
    return 0 if form == "direct" else math.floor(alpha)


def oustaloup_response(
    w: ArrayLike,
    alpha: float,
    *,
    n: int = 4,
    wb: float = 1e-3,
    wh: float = 1e3,
    form: str = "direct",
) -> NDArray[np.complex128]:
    """Frequency response (jw)^m G(alpha - m)(jw) of the continuous filter at ``w`` [rad/s]."""
    m = split_order(alpha, form)
    z, p, k = oustaloup_zpk(alpha - m, n, wb, wh)
    s = 1j * np.asarray(w, dtype=float)
    out = np.full(s.shape, k, dtype=complex) * s**m
    for zi, pi in zip(z, p, strict=True):
        out *= (s - zi) / (s - pi)
    return out


def check_finite(e0: float, e_dot0: float) -> None:
    """Raise :class:`ValueError` unless a priming point (e0, e_dot0) is finite."""
    if not (math.isfinite(e0) and math.isfinite(e_dot0)):
        raise ValueError(f"cannot prime with e0 = {e0!r}, e_dot0 = {e_dot0!r}: expected finite")


def _foh_gains(x: float) -> tuple[float, float]:
    """f0 = (1 - e^-x - x e^-x)/x^2 and f1 = (x - 1 + e^-x)/x^2 (g = h f), series near 0."""
    if x < 0.1:
        f0 = f1 = 0.0
        term = 1.0
        for k in range(12):  # sum_k (-x)^k (k+1)/(k+2)! and sum_k (-x)^k/(k+2)!
            coef = term / math.factorial(k + 2)
            f0 += (k + 1) * coef
            f1 += coef
            term *= -x
        return f0, f1
    phi = math.exp(-x)
    om = -math.expm1(-x)
    return (om - x * phi) / (x * x), (x - om) / (x * x)


class OustaloupFilter:
    """Streaming, exactly discretised Oustaloup operator D^alpha (first-order hold, fixed step).

    Args:
        alpha: Order of the operator (paper Eq. 8).
        h: Update period [s] (the filter assumes one call per period).
        n: Pole/zero pairs. wb, wh: band [rad/s].
        form: ``"direct"`` (ousta_fod(alpha), FOTF block; default) or ``"split"`` (s^m G(alpha-m)).
        init: ``"zero"`` or ``"precharged"`` first-sample convention (module docstring).
        int_order: Explicit integer part m in {-1, 0, 1}, overriding ``form`` (e.g. m = -1 for an
            exact-integrator FOPID term s^-1 G(1 - lambda)).
    """

    def __init__(
        self,
        alpha: float,
        h: float,
        *,
        n: int = 4,
        wb: float = 1e-3,
        wh: float = 1e3,
        form: str = "direct",
        init: str = "zero",
        int_order: int | None = None,
    ) -> None:
        if not (math.isfinite(h) and h > 0.0):
            raise ConfigError(f"filter period h = {h!r} s: expected a finite number > 0")
        if init not in INITS:
            raise ConfigError(f"filter init {init!r} is not one of: {', '.join(INITS)}")
        m = split_order(alpha, form) if int_order is None else int_order
        self.alpha, self.h, self.int_order, self.init = float(alpha), float(h), m, init
        self._k_rate, self.modal = operator_modal(alpha, n=n, wb=wb, wh=wh, int_order=m)
        self._d = self.modal.feedthrough
        coef = []
        for w, c in zip(self.modal.rates, self.modal.residues, strict=True):
            f0, f1 = _foh_gains(w * h)
            coef.append((math.exp(-w * h), f0 * h, f1 * h, c))
        self._coef = tuple(coef)
        self._inv_h = 1.0 / h
        self._x = [0.0] * len(coef)
        self._e_prev = 0.0
        self._started = False

    @property
    def n_states(self) -> int:
        """Number of modal states."""
        return len(self._coef)

    def reset(self) -> None:
        """Forget all history; the next :meth:`step` applies the ``init`` convention."""
        self._x = [0.0] * len(self._coef)
        self._e_prev = 0.0
        self._started = False

    def prime(self, e0: float, e_dot0: float = 0.0, *, charged: bool = True) -> float:
        """Set the state as if e(t) = e0 + e_dot0 (t - t0) had held for all t <= t0.

        Each mode gets its ramp steady state x_k = e0/w_k - e_dot0/w_k^2 (an integrator mode
        starts at 0). With ``charged=False`` the modes are zeroed instead (no memory of the past,
        input held at e0). The next :meth:`step` continues the hold from e0.

        Returns:
            The output at t0 (G(0) e0 + G'(0) e_dot0 for the direct form).
        """
        xs = []
        for rate in self.modal.rates:
            xs.append(e0 / rate - e_dot0 / (rate * rate) if charged and rate > 0.0 else 0.0)
        self._x = xs
        self._e_prev = e0
        self._started = True
        return self._output(e0, e_dot0)

    @property
    def memory_rate(self) -> float | None:
        """Rate [rad/s] of the slowest mode that reaches the output (0: exact integrator).

        ``None`` if the filter has no such mode (e.g. order 0), so :meth:`shift` cannot act.
        """
        rates = [w for (_, _, _, c), w in zip(self._coef, self.modal.rates, strict=True) if c]
        return min(rates) if rates else None

    def shift(self, dy: float) -> None:
        """Add ``dy`` to the output by moving the state of the slowest mode (its own memory).

        The shift then fades with that mode alone, at :attr:`memory_rate` (an exact integrator
        mode keeps it; the 0.001 rad/s corner of the default band keeps it for ~1000 s), the way
        a history that had built the same output would. Used to initialise an integral branch for
        a bumpless controller swap (back-calculation).

        Raises:
            ValueError: the filter has no mode (``memory_rate`` is ``None``) or ``dy`` is not
                finite.
        """
        if not math.isfinite(dy):
            raise ValueError(f"cannot shift a filter output by {dy!r}")
        slow = self.memory_rate
        if slow is None:
            raise ValueError(f"a filter of order {self.alpha} has no state to shift")
        i = next(
            i
            for i, ((_, _, _, c), w) in enumerate(zip(self._coef, self.modal.rates, strict=True))
            if c and w == slow
        )
        self._x[i] += dy / self._coef[i][3]

    def _output(self, e: float, rate: float) -> float:
        y = self._d * e + self._k_rate * rate
        for (_, _, _, c), x in zip(self._coef, self._x, strict=True):
            y += c * x
        return y

    def _start(self, e: float, e_dot: float | None) -> float:
        if self.init == "precharged":
            return self.prime(e, 0.0 if e_dot is None else e_dot)
        self._started = True
        self._e_prev = e
        rate = e * self._inv_h if e_dot is None else e_dot  # backward difference from e[-1] = 0
        return self._d * e + self._k_rate * rate

    def step(self, e: float, e_dot: float | None = None, *, hold: bool = False) -> float:
        """Advance one period with the new sample ``e`` and return the output.

        Args:
            e: Input sample at the end of the period.
            e_dot: Measured input rate [1/s] for the m = 1 split term (default: backward
                difference); ignored by the other forms.
            hold: Keep the modal states (conditional integration); only the input memory moves.
        """
        if not self._started:
            return self._start(e, e_dot)
        ep = self._e_prev
        xs = self._x
        y = self._d * e
        if hold:
            for i, (_, _, _, c) in enumerate(self._coef):
                y += c * xs[i]
        else:
            for i, (p, a, b, c) in enumerate(self._coef):
                x = p * xs[i] + a * ep + b * e
                xs[i] = x
                y += c * x
        if self._k_rate:
            y += self._k_rate * ((e - ep) * self._inv_h if e_dot is None else e_dot)
        self._e_prev = e
        return y


@dataclass(frozen=True, kw_only=True)
class OustaloupParams:
    """Configuration fields shared by the controllers that use an Oustaloup operator.

    The defaults are the paper's filter (Sect. 4.2: FOTF module, order 4, band [0.001, 1000]).
    Subclasses must call ``check_ranges`` and :meth:`check_band` in ``__post_init__``.
    """

    oustaloup_n: int = param(4, "Oustaloup pole/zero pairs (FOTF k = 1..N)", lo=1, hi=30)
    oustaloup_wb: float = param(1e-3, "Oustaloup lower band edge", unit="rad/s", lo=1e-6, hi=1.0)
    oustaloup_wh: float = param(1e3, "Oustaloup upper band edge", unit="rad/s", lo=1.0, hi=1e6)
    oustaloup_form: str = param(
        "direct", "direct: ousta_fod(alpha); split: s^m ousta_fod(alpha - m)", choices=FORMS
    )
    filter_init: str = param(
        "zero", "first-sample convention: zero state (kick K e0) or precharged", choices=INITS
    )

    def check_band(self) -> None:
        """Raise :class:`ConfigError` unless wb < wh."""
        if not self.oustaloup_wb < self.oustaloup_wh:
            raise ConfigError(
                f"oustaloup_wb = {self.oustaloup_wb} rad/s must be below "
                f"oustaloup_wh = {self.oustaloup_wh} rad/s"
            )

    def make_filter(
        self, alpha: float, h: float, *, int_order: int | None = None, init: str | None = None
    ) -> OustaloupFilter:
        """An :class:`OustaloupFilter` of order ``alpha`` and period ``h`` [s] with these fields."""
        return OustaloupFilter(
            alpha,
            h,
            n=self.oustaloup_n,
            wb=self.oustaloup_wb,
            wh=self.oustaloup_wh,
            form=self.oustaloup_form,
            init=self.filter_init if init is None else init,
            int_order=int_order,
        )
