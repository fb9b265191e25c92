"""Feed-forward gains the structural aids need, from the vehicle model (pure).

:func:`steady_spiral` solves the full nonlinear model for the steady helical descent of the
mission (a constant yaw rate and depth rate), and :func:`yaw_rate_ff_gain` turns its rudder into
the ``yaw_rate_ff_gain`` of :class:`auv_control_node.axis.AxisConfig` (``feedforward: true``). It
is a property of the vehicle, not of the controller package (which knows no vehicle); it was
computed once for ``auv_control_node/params/aids.yaml``, so it is a study tool, not a product
feature.
"""

from __future__ import annotations

import math

import numpy as np

from auv_sim_node.dynamics import RemusModel
from auv_sim_node.errors import TrimError
from auv_sim_node.plant import ConfiguredVehicle, PhysicsConfig
from auv_sim_node.trim import TrimPoint, trim_level
from auv_sim_node.vehicle import VehicleParams, load_vehicle

_TOL = 1e-10


def steady_spiral(
    yaw_rate: float,
    depth_rate: float,
    *,
    vehicle: VehicleParams | None = None,
    cfg: PhysicsConfig | None = None,
) -> TrimPoint:
    """The steady turn at ``yaw_rate`` [rad/s] descending at ``depth_rate`` [m/s, down > 0].

    Unknowns u, v, w, phi, theta and both fins; the body rates follow from the yaw rate with
    steady roll and pitch (p = -Omega sin(theta), q = Omega sin(phi) cos(theta),
    r = Omega cos(phi) cos(theta)); equations: the six body accelerations vanish and the depth
    rate takes its value (``scipy.optimize.root`` from the straight-and-level trim).

    Raises:
        TrimError: the solver did not converge to a residual below 1e-10.
    """
    from scipy.optimize import root  # imported here: keeps scipy out of the module import

    vehicle = vehicle if vehicle is not None else load_vehicle()
    configured = ConfiguredVehicle(vehicle, cfg if cfg is not None else PhysicsConfig())
    f = RemusModel(configured.vehicle).derivatives
    level = trim_level(configured)

    def state_of(z: np.ndarray) -> list[float]:
        u, v, w, phi, theta = (float(c) for c in z[:5])
        p = -yaw_rate * math.sin(theta)
        q = yaw_rate * math.sin(phi) * math.cos(theta)
        r = yaw_rate * math.cos(phi) * math.cos(theta)
        return [0.0, 0.0, 10.0, phi, theta, 0.0, u, v, w, p, q, r]

    def equations(z: np.ndarray) -> list[float]:
        xd = f(state_of(z), float(z[5]), float(z[6]))
        return [*xd[6:12], xd[2] - depth_rate]

    s = level.state
    guess = [s[6], s[7], s[8], s[3], s[4], level.rudder, level.stern]
    sol = root(equations, guess, method="hybr", tol=1e-14)
    worst = max(abs(e) for e in equations(sol.x))
    if not worst < _TOL:
        raise TrimError(f"steady spiral did not converge: residual {worst:.3g} ({sol.message})")
    return TrimPoint(tuple(state_of(sol.x)), float(sol.x[5]), float(sol.x[6]), worst)


def yaw_rate_ff_gain(
    yaw_rate: float,
    depth_rate: float,
    *,
    vehicle: VehicleParams | None = None,
    cfg: PhysicsConfig | None = None,
) -> float:
    """Rudder per yaw rate [rad/(rad/s)] of the steady spiral (plant sign convention)."""
    return steady_spiral(yaw_rate, depth_rate, vehicle=vehicle, cfg=cfg).rudder / yaw_rate
