"""Steady straight-and-level trim and numeric linearisation of the 12-state model.

scipy is imported inside :func:`trim_level` only, so importing this module stays light.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from auv_sim_node.dynamics import STATE_INDEX, RemusModel
from auv_sim_node.vehicle import with_ballast

if TYPE_CHECKING:
    from auv_sim_node.simulator import PhysicsConfig
    from auv_sim_node.vehicle import VehicleParams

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


class TrimError(RuntimeError):
    """The trim solver did not find a steady straight-and-level state."""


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


def cruise_speed(vehicle: VehicleParams) -> float:
    """Surge balance X_u|u| u|u| + X_prop = 0: u = sqrt(X_prop / -X_u|u|) [m/s] (W = B, level)."""
    if vehicle.Xuu >= 0.0 or vehicle.X_prop < 0.0:
        raise ValueError(f"no surge balance for Xuu = {vehicle.Xuu}, X_prop = {vehicle.X_prop}")
    return math.sqrt(vehicle.X_prop / -vehicle.Xuu)


def model_for(vehicle: VehicleParams, cfg: PhysicsConfig) -> RemusModel:
    """The fast model for ``vehicle`` (its thrust and torque) with the ballast and current of
    ``cfg``."""
    return RemusModel(with_ballast(vehicle, cfg.ballast), current_ned=cfg.current_ned)


def trim_level(vehicle: VehicleParams, cfg: PhysicsConfig) -> TrimPoint:
    """Solve the full nonlinear model for steady straight-and-level flight.

    Unknowns: u, v, w, phi, theta, delta_r, delta_s; equations: the six body accelerations and the
    depth rate are zero, with p = q = r = 0 (Newton-type ``scipy.optimize.root``, method ``hybr``).
    The trim is relative to the water: ``cfg.current_ned`` is ignored here. Fin angles are not
    limited; compare them with ``cfg.fin_limit``.

    Args:
        vehicle: Vehicle parameters (``cfg.ballast`` is applied).
        cfg: Ballast, initial depth and yaw (thrust and torque are the vehicle's).

    Raises:
        TrimError: The solver did not converge to a residual below 1e-10.
    """
    from scipy.optimize import root  # imported here: keeps scipy out of the package import

    params = with_ballast(vehicle, cfg.ballast)
    f = RemusModel(params).derivatives
    depth, yaw = cfg.initial_depth, cfg.initial_yaw

    def state_of(z: Sequence[float]) -> list[float]:
        u, v, w, phi, theta = z[:5]
        return [0.0, 0.0, depth, phi, theta, yaw, u, v, w, 0.0, 0.0, 0.0]

    def residual(z: np.ndarray) -> list[float]:
        xd = f(state_of(z), z[5], z[6])
        return [xd[2], *xd[6:12]]

    sin_phi = params.K_prop / (params.zg * params.W) if params.zg > 0.0 else 0.0
    phi0 = math.asin(max(-1.0, min(1.0, sin_phi)))
    guess = [cruise_speed(params), 0.0, 0.0, phi0, 0.0, 0.0, 0.0]
    sol = root(residual, guess, method="hybr", tol=1e-14)
    worst = max(abs(e) for e in residual(sol.x))
    if not worst < _TRIM_TOL:
        raise TrimError(f"trim did not converge: residual {worst:.3g} ({sol.message})")
    return TrimPoint(
        state=tuple(state_of(sol.x)), rudder=float(sol.x[5]), stern=float(sol.x[6]), residual=worst
    )


def linearize(
    vehicle: VehicleParams,
    cfg: PhysicsConfig,
    x0: Sequence[float],
    u0: Sequence[float],
) -> tuple[np.ndarray, np.ndarray]:
    """Numeric Jacobians of the 12-state model by central differences (step :data:`JACOBIAN_STEP`).

    Args:
        vehicle: Vehicle parameters (``cfg.ballast``, thrust, torque and current are applied).
        cfg: Physics configuration.
        x0: Operating state (12) [SI].
        u0: Operating inputs ``(delta_r, delta_s)`` [rad].

    Returns:
        ``(A, B)``: d x_dot / d x (12 x 12) [1/s] and d x_dot / d (delta_r, delta_s) (12 x 2)
        [state units/(rad s)].
    """
    f = model_for(vehicle, cfg).derivatives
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
