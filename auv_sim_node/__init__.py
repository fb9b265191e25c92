"""REMUS-100 simulator: Prestero's (2001) 6-DOF model as a pure-numeric core, plus its ROS 2 node.

The core (no rclpy): :func:`load_vehicle` reads the coefficient file
``auv_sim_node/data/remus100_prestero.yaml`` into :class:`VehicleParams`; :class:`RemusModel` is
the fast 12-state model (paper Eqs. 1-4) and :func:`derivatives_numpy` its matrix reference;
:class:`ConfiguredVehicle` is the vehicle as a :class:`PhysicsConfig` configures it (ballast
applied once, its model in the current); :class:`VehicleSimulator` integrates one with RK4;
:func:`trim_level` and :func:`linearize` give its straight-and-level trim and its Jacobians.
:class:`SimRunConfig` holds the node's run settings. Every error derives from :class:`SimError`.
The graph contract is in :mod:`auv_contract.interface`. The ROS node (``auv_sim_node.ros.node``)
is not imported here.
"""

from __future__ import annotations

from auv_contract.errors import ConfigError
from auv_sim_node.dynamics import (
    STATE_INDEX,
    STATE_NAMES,
    RemusModel,
    derivatives_numpy,
    mass_matrix,
)
from auv_sim_node.errors import SimError, TrimError, VehicleFileError
from auv_sim_node.integrate import fin_step, rk4_step, rk4_step12, rk4_steps
from auv_sim_node.plant import ConfiguredVehicle, PhysicsConfig, cruise_speed
from auv_sim_node.run_config import SimRunConfig
from auv_sim_node.simulator import AppliedFins, VehicleSimulator
from auv_sim_node.trim import TrimPoint, linearize, subsystem, trim_level
from auv_sim_node.vehicle import (
    BALLAST_MODES,
    VehicleParams,
    load_vehicle,
    parse_vehicle,
    with_ballast,
)

__all__ = [
    "BALLAST_MODES",
    "STATE_INDEX",
    "STATE_NAMES",
    "AppliedFins",
    "ConfigError",
    "ConfiguredVehicle",
    "PhysicsConfig",
    "RemusModel",
    "SimError",
    "SimRunConfig",
    "TrimError",
    "TrimPoint",
    "VehicleFileError",
    "VehicleParams",
    "VehicleSimulator",
    "cruise_speed",
    "derivatives_numpy",
    "fin_step",
    "linearize",
    "load_vehicle",
    "mass_matrix",
    "parse_vehicle",
    "rk4_step",
    "rk4_step12",
    "rk4_steps",
    "subsystem",
    "trim_level",
    "with_ballast",
]
