"""The registry's small-signal models realised as state space (pure: numpy only).

Each controller type's registry entry (:mod:`auv_control_node.registry`) states its small-signal
model as parallel :class:`~auv_control_node.registry.LinearTerm` branches acting on the error e;
:func:`controller_ss` turns them into one :class:`StateSpace` u = C xi + D e. The branches are
realised exactly as the cores run them, so the model is the core wherever the fin is not
saturated (``tests/control/test_linear.py``):

* ``gain``: u = k e (feedthrough only; :func:`static_gain`);
* ``fractional``: the Oustaloup operator (:func:`oustaloup_ss`), discretised with the
  first-order-hold modal update of :class:`auv_control_node.oustaloup.OustaloupFilter`, or the
  continuous filter for ``h = None``;
* ``difference``: the backward difference (e[n] - e[n-1]) / h of the T-S FLC
  (:func:`backward_difference`); it has no continuous-time model.

A new branch kind or discretisation is added here (:func:`_term_ss`) beside the registry's
vocabulary, not in the studies that use the models (``auv_studies.linear``). This module knows
no plant and needs neither scipy nor python-control. Units: e and u in the units of the loop
(rad, m), h in s, frequencies in rad/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from auv_control_node.oustaloup import operator_modal
from auv_control_node.registry import LinearTerm, linear_terms


@dataclass(frozen=True)
class StateSpace:
    """u = C xi + D e, xi+ = A xi + B e (discrete, period ``h`` [s]) or xi' = A xi + B e
    (continuous, ``h = None``); one input e, one output u."""

    a: np.ndarray
    """n x n state matrix."""
    b: np.ndarray
    """n x 1 input column."""
    c: np.ndarray
    """1 x n output row."""
    d: float
    """Feedthrough [units of u per unit of e]."""
    h: float | None
    """Sampling period [s]; ``None`` for continuous time."""

    def scaled(self, k: float, add_d: float = 0.0) -> StateSpace:
        """k * self + add_d (a static gain added to the feedthrough)."""
        return StateSpace(self.a, self.b, k * self.c, k * self.d + add_d, self.h)

    def _joined(self, other: StateSpace) -> np.ndarray:
        """The block-diagonal state matrix of both systems (same period).

        Raises:
            ValueError: the periods differ.
        """
        if self.h != other.h:
            raise ValueError("periods differ")
        n, m = self.a.shape[0], other.a.shape[0]
        a = np.zeros((n + m, n + m))
        a[:n, :n], a[n:, n:] = self.a, other.a
        return a

    def plus(self, other: StateSpace) -> StateSpace:
        """Parallel sum of two controllers with the same period.

        Raises:
            ValueError: the periods differ.
        """
        return StateSpace(
            self._joined(other),
            np.vstack([self.b, other.b]),
            np.hstack([self.c, other.c]),
            self.d + other.d,
            self.h,
        )

    def then(self, other: StateSpace) -> StateSpace:
        """Series connection: ``other`` driven by this system's output (same period).

        Raises:
            ValueError: the periods differ.
        """
        a = self._joined(other)
        a[self.a.shape[0] :, : self.a.shape[0]] = other.b @ self.c
        b = np.vstack([self.b, other.b * self.d])
        c = np.hstack([other.d * self.c, other.c])
        return StateSpace(a, b, c, other.d * self.d, self.h)

    def response(self, w: np.ndarray) -> np.ndarray:
        """Frequency response at angular frequencies ``w`` [rad/s] (z = exp(j w h) if discrete)."""
        w = np.atleast_1d(np.asarray(w, dtype=float))
        n = self.a.shape[0]
        out = np.empty(w.shape, dtype=complex)
        for i, wi in enumerate(w):
            s = np.exp(1j * wi * self.h) if self.h else 1j * wi
            if n:
                x = np.linalg.solve(s * np.eye(n) - self.a, self.b)
                out[i] = (self.c @ x).item() + self.d
            else:
                out[i] = self.d
        return out


def static_gain(k: float, h: float | None) -> StateSpace:
    """u = k e (no state)."""
    return StateSpace(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), float(k), h)


def _foh(rate: float, h: float) -> tuple[float, float, float]:
    """(phi, g0, g1) of x+ = phi x + g0 e[n] + g1 e[n+1] for x' = -rate x + e, e linear on h."""
    x = rate * h
    if x < 1e-4:
        return math.exp(-x), h * (0.5 - x / 3.0), h * (0.5 - x / 6.0)
    phi, om = math.exp(-x), -math.expm1(-x)
    return phi, h * (om - x * phi) / (x * x), h * (x - om) / (x * x)


def oustaloup_ss(
    alpha: float,
    h: float | None,
    *,
    n: int = 4,
    wb: float = 1e-3,
    wh: float = 1e3,
    int_order: int = 0,
) -> StateSpace:
    """The Oustaloup operator of order ``alpha`` (direct form, or exact integrator for m = -1).

    Discrete (``h`` given): the first-order-hold modal update of ``OustaloupFilter`` rewritten with
    xi[n] = x[n] - g1 e[n] so that u[n] = C xi[n] + D e[n] (A = diag(phi), B = phi g1 + g0,
    C = c, D = K + c . g1). Continuous (``h = None``): xi' = -w xi + e, u = c . xi + K e.

    The discretisation is the core's own, not a library's: its states are the core's modal
    states shifted by g1 e, so the model steps exactly as the core does (to round-off); a generic
    first-order-hold (triangle-hold) discretisation of the continuous filter has the same
    transfer function but other states, and would need the continuous model first.

    Raises:
        ValueError: another integer part than 0 or -1 (the split form with m = 1 is not modelled).
    """
    if int_order not in (0, -1):
        raise ValueError("only the direct form (0) and the exact integrator (-1) are modelled")
    _, modal = operator_modal(alpha, n=n, wb=wb, wh=wh, int_order=int_order)
    rates = np.array(modal.rates, dtype=float)
    c = np.array(modal.residues, dtype=float)[None, :]
    if h is None:
        return StateSpace(np.diag(-rates), np.ones((len(rates), 1)), c, modal.feedthrough, None)
    coef = np.array([_foh(w, h) for w in rates])
    phi, g0, g1 = coef[:, 0], coef[:, 1], coef[:, 2]
    a = np.diag(phi)
    b = (phi * g1 + g0)[:, None]
    return StateSpace(a, b, c, float(modal.feedthrough + (c @ g1).item()), h)


def backward_difference(h: float) -> StateSpace:
    """e_dot[n] = (e[n] - e[n-1]) / h (state: e[n-1])."""
    return StateSpace(np.zeros((1, 1)), np.ones((1, 1)), np.array([[-1.0 / h]]), 1.0 / h, h)


def controller_ss(type_name: str, params: Any, h: float | None) -> StateSpace:
    """Small-signal model of one controller core (output u before the node's fin sign).

    The core's registry entry gives the model as parallel branches
    (:func:`auv_control_node.registry.linear_terms`); each becomes a state-space block here.

    Args:
        type_name: A registered controller type.
        params: A parameter mapping or config of that type.
        h: Control period [s]; ``None`` for the continuous-time controller (a backward
            difference, as in the T-S FLC, is not realisable then, so such types require ``h``).

    Raises:
        ValueError: no continuous-time model (``h`` None with a difference branch), or a
            configuration the registry cannot linearize.
    """
    dynamic, gain = None, 0.0
    for term in linear_terms(type_name, params):
        if term.kind == "gain":
            gain += term.gain
            continue
        block = _term_ss(type_name, term, h).scaled(term.gain)
        dynamic = block if dynamic is None else dynamic.plus(block)
    if dynamic is None:
        return static_gain(gain, h)
    return dynamic.scaled(1.0, add_d=gain)


def has_continuous_model(type_name: str, params: Any) -> bool:
    """Whether :func:`controller_ss` has a continuous-time model (``h = None``) of the core."""
    return all(t.kind != "difference" for t in linear_terms(type_name, params))


def _term_ss(type_name: str, term: LinearTerm, h: float | None) -> StateSpace:
    """One dynamic branch (``fractional`` or ``difference``) at unit gain."""
    if term.kind == "fractional":
        n, wb, wh = term.band
        return oustaloup_ss(term.order, h, n=n, wb=wb, wh=wh, int_order=term.int_order)
    if term.kind == "difference":
        if h is None:
            raise ValueError(
                f"{type_name} uses a backward difference: give the period h (no continuous model)"
            )
        return backward_difference(h)
    raise ValueError(f"{type_name}: unknown linear branch kind {term.kind!r}")
