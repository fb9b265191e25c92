"""Small-signal closed loops of a controller on a sampled plant (pure: numpy only).

The matrices of the heading or direct depth loop (:func:`single_loop`) and of the cascade depth
loop (:func:`cascade_loop`) with the signs of :mod:`auv_control_node.tracking`, the controllers as
:class:`~auv_control_node.linear.StateSpace` (the registry's models), the plant as (A, B) held
over each control period (:func:`zoh`). Stability: the spectral radius of the closed loop
(:func:`stability_measure`); margin: min |1 + L| with the loop broken at the fin
(:func:`fin_loop`, :func:`modulus_margin`). The node's gain check (:mod:`auv_control_node.safety`)
and the studies' linear analysis (``auv_studies.linear.loops``) share these builders.
"""

from __future__ import annotations

import math

import numpy as np

from auv_control_node.linear import StateSpace
from auv_control_node.tracking import PITCH_CMD_SIGN, STERN_SIGN_CASCADE


def expm(m: np.ndarray) -> np.ndarray:
    """exp(m) of a square matrix: scaling and squaring of the Taylor series (numpy only).

    m is scaled by 2^-s so that ||m / 2^s||_1 <= 1/4, the series is summed to the 13th power
    (truncation below 0.25^14 / 14! ~ 4e-20 relative) and squared s times
    (``tests/control/test_safety.py`` compares it with ``scipy.linalg.expm``).
    """
    norm = float(np.linalg.norm(m, 1))
    s = max(0, math.ceil(math.log2(norm / 0.25))) if norm > 0.25 else 0
    a = m / 2.0**s
    term = np.eye(m.shape[0])
    out = term.copy()
    for k in range(1, 14):
        term = term @ a / k
        out = out + term
    for _ in range(s):
        out = out @ out
    return out


def zoh(a: np.ndarray, b: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """(A_d, B_d) of x' = A x + B u with u held over each period ``h`` [s]: the matrix
    exponential of [[A, B], [0, 0]] h (:func:`expm`)."""
    n, m = a.shape[0], b.shape[1]
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = a, b
    e = expm(big * h)
    return e[:n, :n], e[:n, n:]


def response(a: np.ndarray, b: np.ndarray, c: np.ndarray, h: float | None,
             w: np.ndarray) -> np.ndarray:  # fmt: skip
    """c (zI - A)^-1 b at z = exp(j w h) (discrete) or s = j w (``h`` None), ``w`` [rad/s]."""
    w = np.atleast_1d(np.asarray(w, dtype=float))
    at = np.exp(1j * w * h) if h else 1j * w
    eye = np.eye(a.shape[0])
    return np.array([(c @ np.linalg.solve(s * eye - a, b)).item() for s in at])


def single_loop(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, ctrl: StateSpace, fin_sign: float
) -> np.ndarray:
    """Closed-loop matrix of e = -c x (regulation), fin = fin_sign * u."""
    top = np.hstack([a - fin_sign * ctrl.d * b @ c, fin_sign * b @ ctrl.c])
    bottom = np.hstack([-ctrl.b @ c, ctrl.a])
    return np.vstack([top, bottom])


def cascade_loop(
    a: np.ndarray,
    b: np.ndarray,
    cz: np.ndarray,
    ct: np.ndarray,
    outer: StateSpace,
    inner: StateSpace,
) -> np.ndarray:
    """Closed-loop matrix of the cascade: e_z = -z, theta_cmd = +u_o, e_th = theta_cmd - theta,
    delta_s = +u_i (signs of :mod:`auv_control_node.tracking`); ``cz``, ``ct``: the output rows
    of z and theta."""
    so, si = PITCH_CMD_SIGN, STERN_SIGN_CASCADE
    no, ni = outer.a.shape[0], inner.a.shape[0]
    # theta_cmd = so (Co xo - Do cz x); e_th = theta_cmd - ct x = Ex x + Eo xo
    ex = -so * outer.d * cz - ct
    eo = so * outer.c
    # delta_s = si (Ci xi + Di e_th)
    kx, ko, ki = si * inner.d * ex, si * inner.d * eo, si * inner.c
    rows = [
        np.hstack([a + b @ kx, b @ ko, b @ ki]),
        np.hstack([-outer.b @ cz, outer.a, np.zeros((no, ni))]),
        np.hstack([inner.b @ ex, inner.b @ eo, inner.a]),
    ]
    return np.vstack(rows)


def stability_measure(acl: np.ndarray, h: float | None) -> float:
    """Spectral radius (discrete, stable < 1) or largest real part [1/s] (continuous, < 0)."""
    eig = np.linalg.eigvals(acl)
    return float(np.max(np.abs(eig))) if h else float(np.max(eig.real))


def modulus_margin(loop: np.ndarray) -> float:
    """min |1 + L| over the sampled loop gain: the radius of the largest disk around -1 that the
    Nyquist curve avoids [-] (meaningful only when the closed loop is stable)."""
    return float(np.min(np.abs(1.0 + np.asarray(loop))))


def frequency_grid(h: float | None, num: int = 3000) -> np.ndarray:
    """Log-spaced frequencies from 1e-3 rad/s to Nyquist (discrete) or 1e3 rad/s [rad/s]."""
    top = math.pi / h if h else 1e3
    w = np.logspace(-3, math.log10(top), num)
    if h:
        w[-1] = math.pi / h * (1.0 - 1e-9)
    return w
