"""LTI helpers of the linear analysis, on python-control where it does the same thing (pure).

python-control (``control``, the extra ``studies``) does the algebra that it does as this study
needs it:

* state-space models, poles and zeros (:func:`invariant_zeros`, :func:`siso`):
  ``control.ss(...).poles()`` / ``.zeros()``. Without slycot its zeros are the finite
  generalised eigenvalues of the Rosenbrock pencil [[A, B], [C, D]] - s [[I, 0], [0, 0]], the
  computation this study always used (robust where ``scipy.signal.ss2zpk`` warns of bad
  conditioning); with slycot, the same zeros by ``ab08nd``;
* numerators (:func:`numerator`): ``control.ss2tf``;
* zero-order-hold discretisation of a plant (:func:`zoh`): ``control.c2d(..., "zoh")``, the
  matrix exponential of [[A, B], [0, 0]] h;
* frequency responses of a plant (:func:`response`): evaluation of ``control.ss`` at s = j w or
  z = exp(j w h).

Kept here by hand, and why:

* the high-frequency gain of :func:`siso` is the first non-zero Markov parameter C A^(r-1) B
  (r = relative degree): exact from the model, where the leading coefficient of the ``ss2tf``
  numerator is a difference of rounded polynomial coefficients; python-control's ``markov``
  identifies Markov parameters from input/output data, not from a model;
* the zero-pole-gain record :class:`TransferFunction`: what the study prints, with the
  cancellation of near pole-zero pairs done on the roots themselves (``control.minreal`` of a
  transfer function recomputes the roots from expanded polynomials and loses digits);
* the controllers' models stay ``auv_control_node.linear.StateSpace`` (numpy, no python-control:
  the product does not depend on the optional extra); :func:`to_control` turns one into a
  python-control system for cross-checks.
"""

from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from auv_control_node.linear import StateSpace

ZERO_TOL = 1e-7
"""Real parts above this count as right-half-plane [rad/s]."""
INFINITE_ZERO = 1e8
"""Generalised eigenvalues of the pencil beyond this magnitude are zeros at infinity that the
QZ step returns as huge finite numbers [rad/s]."""


@dataclass(frozen=True)
class TransferFunction:
    """SISO G(s) = gain * prod(s - zeros) / prod(s - poles) (s-plane, rad/s)."""

    zeros: np.ndarray
    poles: np.ndarray
    gain: float
    """High-frequency gain (the leading numerator coefficient over a monic denominator)."""

    def __call__(self, s: complex | np.ndarray) -> complex | np.ndarray:
        """Value at the complex frequency ``s``."""
        s = np.asarray(s, dtype=complex)
        num = np.prod([s - z for z in self.zeros], axis=0) if len(self.zeros) else 1.0
        den = np.prod([s - p for p in self.poles], axis=0) if len(self.poles) else 1.0
        return self.gain * num / den

    @property
    def rhp_zeros(self) -> np.ndarray:
        """Zeros with Re > 0 (non-minimum phase), sorted."""
        return np.sort_complex(self.zeros[self.zeros.real > ZERO_TOL])

    @property
    def rhp_poles(self) -> np.ndarray:
        """Poles with Re > 0 (unstable), sorted."""
        return np.sort_complex(self.poles[self.poles.real > ZERO_TOL])

    def minimal(self, tol: float = 1e-6) -> TransferFunction:
        """Cancel zero-pole pairs closer than ``tol`` [rad/s] (e.g. the z integrator in theta)."""
        zeros, poles = list(self.zeros), list(self.poles)
        for z in list(zeros):
            dist = [abs(z - p) for p in poles]
            if dist and min(dist) < tol:
                poles.pop(int(np.argmin(dist)))
                zeros.remove(z)
        return TransferFunction(np.array(zeros), np.array(poles), self.gain)

    def low_frequency_sign(self) -> float:
        """Sign of G(s) s^k as s -> 0+ (k = number of poles at the origin) [-]."""
        s = 1e-9
        val = self(s) * s ** int(np.sum(np.abs(self.poles) < 1e-9))
        return float(np.sign(np.real(val)))


def invariant_zeros(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: float = 0.0) -> np.ndarray:
    """Finite invariant zeros of (A, b, c, d), sorted [rad/s] (python-control's zeros, without
    the zeros at infinity that come out as huge finite values)."""
    vals = ct.ss(a, b, c, d).zeros()
    finite = vals[np.isfinite(vals) & (np.abs(vals) < INFINITE_ZERO)]
    return np.sort_complex(np.real_if_close(finite, tol=1e6).astype(complex))


def siso(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: float = 0.0) -> TransferFunction:
    """Zero-pole-gain form of a SISO state-space model (continuous)."""
    zeros = invariant_zeros(a, b, c, d)
    poles = np.sort_complex(ct.ss(a, b, c, d).poles().astype(complex))
    rel = len(poles) - len(zeros)
    if d != 0.0 and rel == 0:
        gain = d
    else:
        gain = float((c @ np.linalg.matrix_power(a, rel - 1) @ b).item())
    return TransferFunction(zeros, poles, gain)


def numerator(a: np.ndarray, b: np.ndarray, c: np.ndarray, rtol: float = 1e-12) -> np.ndarray:
    """Numerator of c (sI - A)^-1 b over the monic characteristic polynomial, highest power
    first, without the leading coefficients that vanish to round-off (``control.ss2tf``)."""
    tf = ct.ss2tf(a, b, c, np.zeros((1, 1)))
    num = np.atleast_1d(tf.num[0][0]) / tf.den[0][0][0]
    big = np.nonzero(np.abs(num) > rtol * np.max(np.abs(num)))[0]
    return num[big[0] :] if len(big) else num[-1:]


def zoh(a: np.ndarray, b: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(A_d, B_d) of x' = A x + B u with u held over each period ``h`` [s] (``control.c2d``)."""
    sys = ct.c2d(ct.ss(a, b, np.eye(a.shape[0]), np.zeros((a.shape[0], b.shape[1]))), h, "zoh")
    return np.asarray(sys.A), np.asarray(sys.B)


def response(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, h: float | None, w: np.ndarray
) -> np.ndarray:
    """Frequency response of c (sI - A)^-1 b at ``w`` [rad/s]: s = j w (``h`` None) or
    z = exp(j w h) (discrete, period ``h`` [s])."""
    w = np.atleast_1d(np.asarray(w, dtype=float))
    at = np.exp(1j * w * h) if h else 1j * w
    sys = ct.ss(a, b, c, np.zeros((1, 1)), h if h else 0)
    return np.atleast_1d(np.asarray(sys(at, squeeze=True), dtype=complex))


def to_control(ctrl: StateSpace) -> ct.StateSpace:
    """A controller model of :mod:`auv_control_node.linear` as a python-control system."""
    return ct.ss(ctrl.a, ctrl.b, ctrl.c, ctrl.d, ctrl.h if ctrl.h else 0)
