"""The plant at the cruise trim: linearisation, transfer functions, eigenvalues (pure).

:func:`cruise_model` linearises the 12-state model (``auv_sim_node.trim.linearize``, NED state
(x, y, z, phi, theta, psi, u, v, w, p, q, r), inputs (rudder, stern)) at the straight-and-level
trim with W = B and X_prop = 3.86 N (the ``PhysicsConfig`` defaults: u = 1.5436 m/s, roll
-5.3 deg from K_prop). The longitudinal block (w, q, z, theta; stern plane) and the lateral block
(v, r, psi, p, phi; rudder) are ``auv_sim_node.trim.subsystem``: exact for phi = 0, approximate
at the trim's -5.3 deg of roll; :func:`cruise_model` with ``decoupled=True`` removes K_prop so
the trim has phi = 0 and the blocks are exact (used as a cross-check). Transfer functions are in
zero-pole-gain form (:class:`~auv_studies.linear.lti.TransferFunction`): zeros as the invariant
zeros, gain = the first non-zero Markov parameter.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_sim_node.dynamics import STATE_INDEX
from auv_sim_node.plant import ConfiguredVehicle, PhysicsConfig
from auv_sim_node.simulator import VehicleSimulator
from auv_sim_node.trim import TrimPoint, linearize, subsystem, trim_level
from auv_sim_node.vehicle import VehicleParams, load_vehicle
from auv_studies.linear.lti import TransferFunction, invariant_zeros, numerator, siso

LON_DEPTH = np.array([[0.0, 0.0, 1.0, 0.0]])
"""Output row of the depth z in the longitudinal state (w, q, z, theta)."""
LON_PITCH = np.array([[0.0, 0.0, 0.0, 1.0]])
"""Output row of the pitch theta in the longitudinal state."""
LAT_YAW = np.array([[0.0, 0.0, 1.0, 0.0, 0.0]])
"""Output row of the yaw psi in the lateral state (v, r, psi, p, phi)."""


@dataclass(frozen=True)
class CruiseModel:
    """The linearisation at the cruise trim and its two planes."""

    vehicle: VehicleParams
    cfg: PhysicsConfig
    trim: TrimPoint
    a: np.ndarray
    """12 x 12 state matrix [1/s]."""
    b: np.ndarray
    """12 x 2 input matrix (rudder, stern) [state units/(rad s)]."""
    a_lon: np.ndarray
    """4 x 4 block (w, q, z, theta)."""
    b_lon: np.ndarray
    """4 x 1 stern-plane column."""
    a_lat: np.ndarray
    """5 x 5 block (v, r, psi, p, phi)."""
    b_lat: np.ndarray
    """5 x 1 rudder column."""

    @property
    def speed(self) -> float:
        """Trim surge speed U [m/s]."""
        return float(self.trim.u)


def cruise_model(
    vehicle: VehicleParams | None = None,
    cfg: PhysicsConfig | None = None,
    *,
    decoupled: bool = False,
) -> CruiseModel:
    """Linearise at the straight-and-level cruise trim.

    Args:
        vehicle: Vehicle parameters (default: the packaged Prestero file).
        cfg: Physics configuration (default ``PhysicsConfig()``: W = B).
        decoupled: Set K_prop = 0 so the trim has phi = 0 and the plane blocks are exact.
    """
    vehicle = vehicle if vehicle is not None else load_vehicle()
    cfg = cfg if cfg is not None else PhysicsConfig()
    if decoupled:
        vehicle = dataclasses.replace(vehicle, K_prop=0.0)
    configured = ConfiguredVehicle(vehicle, cfg)
    trim = trim_level(configured)
    a, b = linearize(configured, trim.state, (trim.rudder, trim.stern))
    a_lon, b_lon = subsystem(a, b, "longitudinal")
    a_lat, b_lat = subsystem(a, b, "lateral")
    return CruiseModel(vehicle, cfg, trim, a, b, a_lon, b_lon, a_lat, b_lat)


def stern_to_depth(model: CruiseModel) -> TransferFunction:
    """z / delta_s [m/rad] of the longitudinal block."""
    return siso(model.a_lon, model.b_lon, LON_DEPTH)


def stern_to_pitch(model: CruiseModel) -> TransferFunction:
    """theta / delta_s [rad/rad] of the longitudinal block (the z integrator cancels)."""
    return siso(model.a_lon, model.b_lon, LON_PITCH)


def rudder_to_yaw(model: CruiseModel) -> TransferFunction:
    """psi / delta_r [rad/rad] of the lateral block."""
    return siso(model.a_lat, model.b_lat, LAT_YAW)


def full_stern_to_depth_zeros(model: CruiseModel) -> np.ndarray:
    """Invariant zeros of z / delta_s in the coupled 12-state model (rudder held, all couplings).

    The position states x, y and the yaw psi do not act back on the dynamics (no current), so they
    are removed first; what remains is (z, phi, theta, u, v, w, p, q, r).
    """
    keep = [STATE_INDEX[k] for k in ("z", "phi", "theta", "u", "v", "w", "p", "q", "r")]
    a = model.a[np.ix_(keep, keep)]
    b = model.b[keep, 1:2]
    c = np.zeros((1, len(keep)))
    c[0, 0] = 1.0
    return invariant_zeros(a, b, c)


def plane_eigenvalues(model: CruiseModel) -> dict[str, np.ndarray]:
    """Open-loop eigenvalues [1/s]: ``longitudinal``, ``lateral`` and ``full`` (12 states)."""
    return {
        "longitudinal": np.sort_complex(np.linalg.eigvals(model.a_lon)),
        "lateral": np.sort_complex(np.linalg.eigvals(model.a_lat)),
        "full": np.sort_complex(np.linalg.eigvals(model.a)),
    }


@dataclass(frozen=True)
class ZeroAnatomy:
    """Why z / delta_s is non-minimum phase: the two paths from the stern plane to depth."""

    heave_accel: float
    """d w_dot / d delta_s at t = 0+ [m/(s^2 rad)] (direct fin lift; < 0 = upward)."""
    pitch_accel: float
    """d q_dot / d delta_s at t = 0+ [1/s^2] (fin moment; < 0 = nose down)."""
    lever_arm: float
    """M_uuds / Z_uuds: where the fin force acts, relative to the CB [m] (< 0 = aft)."""
    numerator: np.ndarray
    """Numerator of z / delta_s over a monic denominator, highest power first [m/(rad s^k)]."""
    zero: float
    """The real right-half-plane zero [rad/s]."""
    initial_rise: float
    """Nonlinear check: the least depth change after a +2 deg stern step from trim [m] (< 0)."""
    crossing_time: float
    """Nonlinear check: time at which the depth change returns to 0 and turns deeper [s]."""


def zero_anatomy(model: CruiseModel, step_deg: float = 2.0) -> ZeroAnatomy:
    """The two paths of the stern plane, the z / delta_s numerator and a nonlinear step check.

    The step check runs the nonlinear simulator from the trim with the stern plane stepped by
    ``step_deg`` (rudder at trim) for 3 s (the plant is open-loop unstable, so no longer).
    """
    rhp = stern_to_depth(model).rhp_zeros
    veh = model.vehicle
    cfg = dataclasses.replace(model.cfg, initial="cruise_trimmed", fin_limit=FIN_LIMIT_DEFAULT)
    sim = VehicleSimulator(veh, cfg)
    z0 = sim.state[2]
    dz, t_cross = [], math.nan
    step = math.radians(step_deg)
    for k in range(300):
        sim.advance(cfg.dt, model.trim.rudder, model.trim.stern + step)
        dz.append(sim.state[2] - z0)
        if k > 0 and math.isnan(t_cross) and dz[-2] < 0.0 <= dz[-1]:
            t_cross = (k + 1) * cfg.dt
    return ZeroAnatomy(
        heave_accel=float(model.b_lon[0, 0]),
        pitch_accel=float(model.b_lon[1, 0]),
        lever_arm=veh.Muuds / veh.Zuuds,
        numerator=numerator(model.a_lon, model.b_lon, LON_DEPTH),
        zero=float(rhp[0].real) if len(rhp) else math.nan,
        initial_rise=float(min(dz)),
        crossing_time=t_cross,
    )


def munk_check(vehicle: VehicleParams | None = None) -> dict[str, np.ndarray]:
    """Plane eigenvalues with the Munk moment removed from M_uw and N_uv.

    Prestero's M_uw = +24.0 kg is M_uwa (Munk, +34.6) + body lift (-4.47) + fin lift (-6.15), and
    N_uv = -24.0 kg likewise; subtracting the Munk parts (+-34.6) shows whether they cause the
    instabilities. Returns ``{"longitudinal": ..., "lateral": ...}`` eigenvalues [1/s].
    """
    vehicle = vehicle if vehicle is not None else load_vehicle()
    no_munk = dataclasses.replace(vehicle, Muw=vehicle.Muw - 34.6, Nuv=vehicle.Nuv + 34.6)
    eig = plane_eigenvalues(cruise_model(no_munk))
    return {"longitudinal": eig["longitudinal"], "lateral": eig["lateral"]}
