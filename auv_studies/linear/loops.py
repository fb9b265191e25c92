"""The planes as sampled plants, their closed loops, stability measures and margins (pure).

:func:`longitudinal_plant` and :func:`lateral_plant` are the plane blocks of a
:class:`~auv_studies.linear.cruise.CruiseModel` with a zero-order hold at the control period (or
continuous). The closed-loop matrices of the direct depth, heading and cascade structures are
written out here (:func:`single_loop`, :func:`cascade_loop`) with the signs of
:mod:`auv_control_node.tracking`: a sweep builds tens of thousands of them, as plain matrices
rather than interconnected system objects; ``tests/studies/test_lti.py`` checks their
eigenvalues against ``control.feedback``. Margins are taken with the loop broken at the fin:

* the modulus margin min |1 + L| (:func:`modulus_margin`) over a frequency grid that ends at the
  Nyquist frequency of a sampled loop (why not ``control.stability_margins``: in its docstring);
* the fin-effectiveness interval (:func:`fin_gain_margins`): the range of k in B -> k B that
  keeps the closed loop stable, by its eigenvalues on a geometric scan. A classical gain margin
  (``control.stability_margins``) is the nearest crossing only and assumes a loop that is stable
  for small gains; these loops need a minimum gain (the Munk-unstable planes), so both ends of
  the interval matter.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from auv_control_node import closed_loop
from auv_control_node.linear import StateSpace
from auv_control_node.tracking import (
    PITCH_CMD_SIGN,
    RUDDER_SIGN,
    STERN_SIGN_CASCADE,
    STERN_SIGN_DIRECT,
)
from auv_studies.linear.cruise import LAT_YAW, LON_DEPTH, LON_PITCH, CruiseModel
from auv_studies.linear.lti import response, zoh


@dataclass(frozen=True)
class Plant:
    """A plane of the linear model: (A, B) and output rows, discrete (ZOH at h) or continuous."""

    a: np.ndarray
    b: np.ndarray
    outputs: dict[str, np.ndarray]
    h: float | None

    def tf_response(self, out: str, w: np.ndarray) -> np.ndarray:
        """Frequency response from the fin to ``out`` at ``w`` [rad/s]."""
        return response(self.a, self.b, self.outputs[out], self.h, w)


def longitudinal_plant(model: CruiseModel, h: float | None) -> Plant:
    """Stern plane -> (z, theta), ZOH-discretised at ``h`` (continuous for ``None``)."""
    return _plant(model.a_lon, model.b_lon, {"z": LON_DEPTH, "theta": LON_PITCH}, h)


def lateral_plant(model: CruiseModel, h: float | None) -> Plant:
    """Rudder -> psi, ZOH-discretised at ``h`` (continuous for ``None``)."""
    return _plant(model.a_lat, model.b_lat, {"psi": LAT_YAW}, h)


def _plant(a: np.ndarray, b: np.ndarray, outputs: dict[str, np.ndarray], h: float | None) -> Plant:
    if h is None:
        return Plant(a, b, outputs, None)
    return Plant(*zoh(a, b, h), outputs, h)


def single_loop(plant: Plant, out: str, ctrl: StateSpace, fin_sign: float) -> np.ndarray:
    """Closed-loop matrix of e = -y_out (regulation), fin = fin_sign * u
    (:func:`auv_control_node.closed_loop.single_loop`)."""
    return closed_loop.single_loop(plant.a, plant.b, plant.outputs[out], ctrl, fin_sign)


def cascade_loop(plant: Plant, outer: StateSpace, inner: StateSpace) -> np.ndarray:
    """Closed-loop matrix of the cascade: e_z = -z, theta_cmd = +u_o, e_th = theta_cmd - theta,
    delta_s = +u_i (:func:`auv_control_node.closed_loop.cascade_loop`)."""
    out = plant.outputs
    return closed_loop.cascade_loop(plant.a, plant.b, out["z"], out["theta"], outer, inner)


stability_measure = closed_loop.stability_measure
"""Spectral radius (discrete, stable < 1) or largest real part [1/s] (continuous, < 0)."""


def direct_depth_measure(
    model: CruiseModel, ctrl: StateSpace, *, plant: Plant | None = None
) -> float:
    """Stability measure of the paper's direct structure (depth error -> stern, delta_s = -u).

    ``plant``: the model's :func:`longitudinal_plant` at the controller's period, when the caller
    has it already (a sweep discretises the plane once, not at every point).
    """
    if plant is None:
        plant = longitudinal_plant(model, ctrl.h)
    elif plant.h != ctrl.h:
        raise ValueError(f"plant sampled at {plant.h}, controller at {ctrl.h}")
    return stability_measure(single_loop(plant, "z", ctrl, STERN_SIGN_DIRECT), ctrl.h)


def heading_measure(model: CruiseModel, ctrl: StateSpace) -> float:
    """Stability measure of the heading loop (yaw error -> rudder, delta_r = -u)."""
    plant = lateral_plant(model, ctrl.h)
    return stability_measure(single_loop(plant, "psi", ctrl, RUDDER_SIGN), ctrl.h)


def cascade_measure(model: CruiseModel, outer: StateSpace, inner: StateSpace) -> float:
    """Stability measure of the cascade depth structure."""
    plant = longitudinal_plant(model, outer.h)
    return stability_measure(cascade_loop(plant, outer, inner), outer.h)


def scaled_fin(plant: Plant, k: float) -> Plant:
    """The plant with fin effectiveness scaled by ``k`` (B -> k B; e.g. U^2 changes, fin damage)."""
    return Plant(plant.a, k * plant.b, plant.outputs, plant.h)


def fin_loop_response(
    plant: Plant,
    w: np.ndarray,
    *,
    out: str | None = None,
    ctrl: StateSpace | None = None,
    fin_sign: float = 1.0,
    outer: StateSpace | None = None,
    inner: StateSpace | None = None,
) -> np.ndarray:
    """Loop gain L(jw) broken at the fin (1 + L = 0 on the closed loop).

    Single loop (``out``, ``ctrl``, ``fin_sign``): L = fin_sign C P_out. Cascade (``outer``,
    ``inner``): L = s_i C_i (s_o C_o P_z + P_theta) with the signs of the cascade.
    """
    if outer is not None and inner is not None:
        pz, pt = plant.tf_response("z", w), plant.tf_response("theta", w)
        return (
            STERN_SIGN_CASCADE * inner.response(w) * (PITCH_CMD_SIGN * outer.response(w) * pz + pt)
        )
    if out is None or ctrl is None:
        raise ValueError("give out and ctrl (single loop) or outer and inner (cascade)")
    return fin_sign * ctrl.response(w) * plant.tf_response(out, w)


def modulus_margin(loop: np.ndarray, w: np.ndarray) -> float:
    """min |1 + L| over the frequency grid ``w`` [rad/s], its ends included: the radius of the
    largest disk around -1 that the Nyquist curve avoids [-] (meaningful only when the closed
    loop is stable; :func:`auv_control_node.closed_loop.modulus_margin`).

    Hand-written, not ``control.stability_margins``: python-control refines the interior minima
    between grid points (from the loop's polynomials, or from a spline of the sampled response)
    and does not look at the grid's ends. The refinement moves the study's figures in the third
    decimal (the paper FOPID heading loop at 10 Hz: 0.010 instead of 0.011), so the study keeps
    its definition on the grid; ``tests/studies/test_lti.py`` checks that the two agree to the
    grid's resolution.
    """
    if len(loop) != len(w):
        raise ValueError("one loop value per frequency")
    return closed_loop.modulus_margin(loop)


frequency_grid = closed_loop.frequency_grid
"""Log-spaced frequencies from 1e-3 rad/s to Nyquist (discrete) or 1e3 rad/s [rad/s]."""


def fin_gain_margins(
    closed_loop: Callable[[float], np.ndarray],
    h: float | None,
    *,
    lo: float = 0.02,
    hi: float = 50.0,
    num: int = 121,
) -> tuple[float, float]:
    """Interval [k_min, k_max] of fin-effectiveness factors around 1 keeping the loop stable.

    ``closed_loop(k)`` returns the closed-loop matrix with the fin effectiveness scaled by k.
    Returns ``(nan, nan)`` if the nominal loop (k = 1) is unstable; an end of the scanned range
    [lo, hi] is returned when the loop stays stable up to it.
    """
    limit = 1.0 if h else 0.0
    if stability_measure(closed_loop(1.0), h) >= limit:
        return math.nan, math.nan
    ks = np.geomspace(lo, hi, num)
    stable = [stability_measure(closed_loop(float(k)), h) < limit for k in ks]
    i1 = int(np.searchsorted(ks, 1.0))
    k_min, k_max = lo, hi
    for i in range(i1 - 1, -1, -1):
        if not stable[i]:
            k_min = float(ks[i + 1]) if i + 1 < len(ks) else 1.0
            break
    for i in range(i1, len(ks)):
        if not stable[i]:
            k_max = float(ks[i - 1]) if i > 0 else 1.0
            break
    return min(k_min, 1.0), max(k_max, 1.0)


@dataclass(frozen=True)
class Robustness:
    """Stability and margins of one loop (broken at the fin)."""

    measure: float
    """Spectral radius (discrete) or max Re (continuous) of the nominal closed loop."""
    modulus_margin: float
    """min |1 + L| [-]."""
    gain_low: float
    """Smallest stable fin-effectiveness factor (scan grid resolution 1.1x) [-]."""
    gain_high: float
    """Largest stable fin-effectiveness factor [-]."""

    @property
    def stable(self) -> bool:
        """Whether the nominal loop is stable."""
        return math.isfinite(self.gain_low)


def cascade_robustness(model: CruiseModel, outer: StateSpace, inner: StateSpace) -> Robustness:
    """Stability and margins of the cascade depth loop."""
    plant = longitudinal_plant(model, outer.h)
    w = frequency_grid(outer.h)
    loop = fin_loop_response(plant, w, outer=outer, inner=inner)
    lo, hi = fin_gain_margins(lambda k: cascade_loop(scaled_fin(plant, k), outer, inner), outer.h)
    return Robustness(cascade_measure(model, outer, inner), modulus_margin(loop, w), lo, hi)


def heading_robustness(model: CruiseModel, ctrl: StateSpace) -> Robustness:
    """Stability and margins of the heading loop."""
    return _single_robustness(lateral_plant(model, ctrl.h), "psi", ctrl, RUDDER_SIGN)


def direct_robustness(model: CruiseModel, ctrl: StateSpace) -> Robustness:
    """Stability and margins of the direct depth loop."""
    return _single_robustness(longitudinal_plant(model, ctrl.h), "z", ctrl, STERN_SIGN_DIRECT)


def _single_robustness(plant: Plant, out: str, ctrl: StateSpace, fin_sign: float) -> Robustness:
    w = frequency_grid(ctrl.h)
    loop = fin_loop_response(plant, w, out=out, ctrl=ctrl, fin_sign=fin_sign)
    lo, hi = fin_gain_margins(
        lambda k: single_loop(scaled_fin(plant, k), out, ctrl, fin_sign), ctrl.h
    )
    measure = stability_measure(single_loop(plant, out, ctrl, fin_sign), ctrl.h)
    return Robustness(measure, modulus_margin(loop, w), lo, hi)
