"""Steady straight-and-level trim and numeric linearisation of the 12-state model.

Both take a :class:`auv_sim_node.plant.ConfiguredVehicle`, the vehicle as configured (ballast
applied there, never again here). scipy is imported inside :func:`trim_level` only, so importing
this module stays light.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from auv_sim_node.dynamics import STATE_INDEX, RemusModel
from auv_sim_node.errors import TrimError

if TYPE_CHECKING:
    from auv_sim_node.plant import ConfiguredVehicle

JACOBIAN_STEP = 1e-6
"""Relative central-difference step: h_j = JACOBIAN_STEP * (1 + |x_j|) [state or input units].

Truncation error is O(h^2) for smooth terms; the quadratic drags v|v| have no second derivative at
0, where the central difference returns h instead of 0 (an error of ~1e-6 * |Y_v|v| / m| ~ 2e-5 in
A). Round-off is ~1e-16 / h ~ 1e-10.
"""

LONGITUDINAL = ("w", "q", "z", "theta")
"""States of the heave-pitch (depth) subsystem; its input is the stern plane."""
LATERAL = ("v", "r", "psi", "p", "phi")
"""States of the sway-yaw-roll (heading) subsystem; its input is the rudder."""

_TRIM_TOL = 1e-10


@dataclass(frozen=True)
class TrimPoint:
    """A steady flight condition and its fin angles: straight and level (:func:`trim_level`:
    p = q = r = 0, depth rate 0) or a steady helix (``auv_studies.feedforward.steady_spiral``)."""

    state: tuple[float, ...]
    """Full 12-state (position from the config's initial depth and yaw) [SI]."""
    rudder: float
    """Rudder angle [rad]."""
    stern: float
    """Stern-plane angle [rad]."""
    residual: float
    """Largest residual left at the solution (accelerations, depth rate) [SI/s]."""

    @property
    def u(self) -> float:
        """Surge speed [m/s]."""
        return self.state[STATE_INDEX["u"]]

    @property
    def phi(self) -> float:
        """Roll angle [rad]."""
        return self.state[STATE_INDEX["phi"]]

    @property
    def theta(self) -> float:
        """Pitch angle [rad]."""
        return self.state[STATE_INDEX["theta"]]


def trim_level(configured: ConfiguredVehicle) -> TrimPoint:
    """Solve the full nonlinear model for steady straight-and-level flight.

    Unknowns: u, v, w, phi, theta, delta_r, delta_s; equations: the six body accelerations and the
    depth rate are zero, with p = q = r = 0 (Newton-type ``scipy.optimize.root``, method ``hybr``).
    The trim is relative to the water: the configured current is ignored here. Fin angles are not
    limited; compare them with ``configured.cfg.fin_limit``.

    Args:
        configured: The configured vehicle (its ballast, thrust and torque) and, from its
            configuration, the initial depth and yaw of the returned state.

    Raises:
        TrimError: The solver did not converge to a residual below 1e-10.
    """
    from scipy.optimize import root  # imported here: keeps scipy out of the package import

    params = configured.vehicle
    f = RemusModel(params).derivatives  # in still water (configured.model carries the current)
    depth, yaw = configured.cfg.initial_depth, configured.cfg.initial_yaw

    def state_of(z: Sequence[float]) -> list[float]:
        u, v, w, phi, theta = z[:5]
        return [0.0, 0.0, depth, phi, theta, yaw, u, v, w, 0.0, 0.0, 0.0]

    def residual(z: np.ndarray) -> list[float]:
        xd = f(state_of(z), z[5], z[6])
        return [xd[2], *xd[6:12]]

    sin_phi = params.K_prop / (params.zg * params.W) if params.zg > 0.0 else 0.0
    phi0 = math.asin(max(-1.0, min(1.0, sin_phi)))
    guess = [configured.cruise_speed, 0.0, 0.0, phi0, 0.0, 0.0, 0.0]
    sol = root(residual, guess, method="hybr", tol=1e-14)
    worst = max(abs(e) for e in residual(sol.x))
    if not worst < _TRIM_TOL:
        raise TrimError(f"trim did not converge: residual {worst:.3g} ({sol.message})")
    return TrimPoint(
        state=tuple(state_of(sol.x)), rudder=float(sol.x[5]), stern=float(sol.x[6]), residual=worst
    )


def linearize(
    configured: ConfiguredVehicle, x0: Sequence[float], u0: Sequence[float]
) -> tuple[np.ndarray, np.ndarray]:
    """Numeric Jacobians of the 12-state model by central differences (step :data:`JACOBIAN_STEP`).

    Args:
        configured: The configured vehicle; its model (ballast, thrust, torque, current) is the one
            differentiated.
        x0: Operating state (12) [SI].
        u0: Operating inputs ``(delta_r, delta_s)`` [rad].

    Returns:
        ``(A, B)``: d x_dot / d x (12 x 12) [1/s] and d x_dot / d (delta_r, delta_s) (12 x 2)
        [state units/(rad s)].
    """
    f = configured.model.derivatives
    x = [float(v) for v in x0]
    u = [float(v) for v in u0]
    if len(x) != 12 or len(u) != 2:
        raise ValueError(f"expected 12 states and 2 inputs, got {len(x)} and {len(u)}")

    def column(
        vec: list[float], j: int, call: Callable[[list[float]], Sequence[float]]
    ) -> np.ndarray:
        h = JACOBIAN_STEP * (1.0 + abs(vec[j]))
        hi, lo = list(vec), list(vec)
        hi[j] += h
        lo[j] -= h
        return (np.array(call(hi)) - np.array(call(lo))) / (2.0 * h)

    a = np.column_stack([column(x, j, lambda s: f(s, u[0], u[1])) for j in range(12)])
    b = np.column_stack([column(u, j, lambda i: f(x, i[0], i[1])) for j in range(2)])
    return a, b


def subsystem(a: np.ndarray, b: np.ndarray, plane: str) -> tuple[np.ndarray, np.ndarray]:
    """The decoupled ``"longitudinal"`` (w, q, z, theta; stern) or ``"lateral"`` (v, r, psi, p, phi;
    rudder) block of a linearisation; exact at a trim with phi = 0, approximate otherwise.
    """
    if plane == "longitudinal":
        names, col = LONGITUDINAL, 1
    elif plane == "lateral":
        names, col = LATERAL, 0
    else:
        raise ValueError(f"plane = {plane!r} is not one of: longitudinal, lateral")
    idx = [STATE_INDEX[n] for n in names]
    return a[np.ix_(idx, idx)], b[idx, col : col + 1]
