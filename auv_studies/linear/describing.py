"""Describing-function limit cycles of the fin saturation, and where the fins saturate (pure).

The fin clip at +-13.8 deg is the loop's one nonlinearity of note. Its describing function N(A)
comes from python-control (:func:`saturation_df`); the limit-cycle search (:func:`limit_cycles`)
stays here: python-control's ``describing_function_response`` evaluates the linear part at
s = j w only (and refines the crossing on it), so it cannot analyse a sampled loop, whose
response is taken at z = exp(j w h) up to the Nyquist frequency (where an alternating fin is an
exact period-2 solution); and each predicted cycle is classified by the stability of the loop at
slightly lower and higher effective gains, which python-control does not do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import control as ct
import numpy as np

from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_control_node.linear import StateSpace
from auv_control_node.registry import make_config, siflc_slope
from auv_studies.linear.loops import Plant, single_loop, stability_measure


def saturation_df(amplitude: float | np.ndarray, limit: float) -> np.ndarray:
    """Describing function N(A) of a unit-slope saturation at +-limit (1 for A <= limit) [-]:
    (2/pi) (asin(l/A) + (l/A) sqrt(1 - (l/A)^2)) (``control.saturation_nonlinearity``)."""
    amp = np.asarray(amplitude, dtype=float)
    return ct.describing_function(ct.saturation_nonlinearity(limit), amp).real


def invert_saturation_df(n_value: float, limit: float) -> float:
    """Amplitude A with N(A) = n_value (0 < n_value < 1), by bisection [units of ``limit``]."""
    lo, hi = limit, limit
    while saturation_df(hi, limit) > n_value:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if saturation_df(mid, limit) > n_value:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@dataclass(frozen=True)
class LimitCycle:
    """A describing-function prediction: L(jw) = -1/N(A) on the negative real axis."""

    omega: float
    """Oscillation frequency [rad/s]."""
    loop_gain: float
    """-L(jw) at the crossing (> 1 for a predicted oscillation) [-]."""
    demand_amplitude: float
    """Amplitude A of the unsaturated fin demand [rad]."""
    fin_amplitude: float
    """Fundamental amplitude of the saturated fin N(A) A [rad]."""
    output_amplitudes: dict[str, float]
    """Fundamental amplitude of each plant output [m or rad]."""
    kind: str
    """``stable`` (attracting: the linear loop is stable with a slightly lower effective gain,
    i.e. a larger amplitude, and unstable with a slightly higher one), ``unstable`` (the reverse:
    a threshold between decay and growth) or ``undetermined`` (both neighbours unstable: another
    mode diverges anyway)."""

    @property
    def period(self) -> float:
        """Oscillation period [s]."""
        return 2.0 * math.pi / self.omega


def limit_cycles(
    plant: Plant,
    out: str,
    ctrl: StateSpace,
    fin_sign: float,
    *,
    limit: float = FIN_LIMIT_DEFAULT,
    w: np.ndarray | None = None,
) -> list[LimitCycle]:
    """Describing-function limit cycles of a single loop with the fin saturation at ``limit``.

    L = fin_sign * C * P_out is the loop gain of 1 + L = 0 (e = -y, fin = fin_sign * sat(u));
    a crossing of the negative real axis with -L > 1 predicts an oscillation of fin-demand
    amplitude A with N(A) = -1/L. For a discrete loop the crossing at the Nyquist frequency is
    an exact period-2 solution (fins alternating +-limit every sample) when -L(-1) > 1.
    """
    if w is None:
        top = math.pi / plant.h if plant.h else 1e3
        w = np.logspace(-3, math.log10(top), 4000)
        if plant.h:
            w[-1] = math.pi / plant.h
    loop = fin_sign * ctrl.response(w) * plant.tf_response(out, w)
    found: list[LimitCycle] = []
    im = loop.imag
    idx = list(np.nonzero(np.sign(im[:-1]) != np.sign(im[1:]))[0])
    if plant.h and abs(im[-1]) < 1e-9 * max(1.0, abs(loop[-1])):
        idx.append(len(w) - 1)
    for i in idx:
        if i == len(w) - 1:
            wc, lc = w[i], loop[i].real
        else:
            f = im[i] / (im[i] - im[i + 1])
            wc = w[i] + f * (w[i + 1] - w[i])
            lc = (loop[i] + f * (loop[i + 1] - loop[i])).real
        if lc >= -1.0:
            continue
        amp = invert_saturation_df(-1.0 / lc, limit)
        fin = float(saturation_df(amp, limit) * amp)
        outs = {k: float(abs(plant.tf_response(k, np.array([wc]))[0]) * fin) for k in plant.outputs}
        bound = 1.0 if plant.h else 0.0
        n_eff = -1.0 / lc
        lower = stability_measure(
            single_loop(plant, out, ctrl.scaled(0.95 * n_eff), fin_sign), plant.h
        )
        higher = stability_measure(
            single_loop(plant, out, ctrl.scaled(1.05 * n_eff), fin_sign), plant.h
        )
        if lower < bound <= higher:
            kind = "stable"
        elif higher < bound <= lower:
            kind = "unstable"
        else:
            kind = "undetermined"
        found.append(LimitCycle(float(wc), float(-lc), amp, fin, outs, kind))
    return found


def sifoflc_distance_at_limit(params: Any, limit: float = FIN_LIMIT_DEFAULT) -> float:
    """Signed distance |d| at which r * u0(d) reaches the fin limit (u0 slope at 0) [m or rad]."""
    cfg = make_config("sifoflc", params, source="sifoflc") if isinstance(params, dict) else params
    return limit / abs(cfg.r * siflc_slope(cfg) * cfg.input_gain)
