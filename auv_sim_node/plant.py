"""The vehicle as configured: the vehicle file's parameters under a :class:`PhysicsConfig`.

:class:`ConfiguredVehicle` is the one owner of the configured vehicle (the plant, in control
terms). It applies the configuration's ballast (:func:`auv_sim_node.vehicle.with_ballast`) once,
on construction, and builds the fast model of the result in the configuration's ocean current.
The simulator integrates that model; the trim and the linearization (:mod:`auv_sim_node.trim`)
take a configured vehicle and never ballast again.

Imports run one way inside the package: ``vehicle`` -> ``dynamics`` -> ``plant`` -> ``trim`` ->
``simulator`` (``tests/sim/test_module_order.py`` states the whole order).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_contract.paramspec import check_ranges, param
from auv_sim_node.dynamics import RemusModel
from auv_sim_node.vehicle import BALLAST_MODES, VehicleParams, with_ballast

INITIAL_MODES = ("rest", "cruise", "cruise_trimmed")
"""Initial conditions: ``rest`` (all velocities and angles 0), ``cruise`` (u = sqrt(X_prop /
-X_u|u|), level), ``cruise_trimmed`` (the full straight-and-level trim, see ``trim.trim_level``:
speed, roll offset, pitch, sway/heave and the trim fin angles, which are also the initial held
commands)."""


@dataclass(frozen=True, kw_only=True)
class PhysicsConfig:
    """Settings of the vehicle simulation (validated on construction, see ``paramspec``).

    Propeller thrust and torque are vehicle properties: they come from the vehicle file
    (``X_prop``, ``K_prop``) and nowhere else; run with another thrust by pointing the simulator's
    ``vehicle_file`` at an edited copy.
    """

    dt: float = param(
        0.01,
        "RK4 step; halving it moves the 300 s spiral trajectory by < 1 mm (tests/sim)",
        unit="s",
        lo=1e-4,
        hi=0.05,
    )
    fin_limit: float = param(
        FIN_LIMIT_DEFAULT,
        "Fin saturation, applied to commands and to the actual angle",
        unit="rad",
        lo=0.0,
        hi=0.8,
    )
    fin_time_constant: float = param(
        0.0, "Fin first-order lag time constant, 0 = off", unit="s", lo=0.0, hi=10.0
    )
    fin_rate_limit: float = param(0.0, "Fin rate limit, 0 = off", unit="rad/s", lo=0.0, hi=20.0)
    ballast: str = param(
        "neutral", "neutral: B = W | thesis: B from the vehicle file", choices=BALLAST_MODES
    )
    current_ned: tuple[float, float, float] = param(
        (0.0, 0.0, 0.0),
        "Constant ocean current (north, east, down)",
        unit="m/s",
        lo=-5.0,
        hi=5.0,
        length=3,
    )
    initial: str = param("cruise", "Initial condition at reset", choices=INITIAL_MODES)
    initial_north: float = param(
        0.0, "Initial north position (NED x) in odom_ned", unit="m", lo=-1e6, hi=1e6
    )
    initial_east: float = param(
        0.0, "Initial east position (NED y) in odom_ned", unit="m", lo=-1e6, hi=1e6
    )
    initial_depth: float = param(0.0, "Initial depth (NED z)", unit="m", lo=0.0, hi=6000.0)
    initial_yaw: float = param(
        0.0, "Initial yaw (NED heading)", unit="rad", lo=-2 * math.pi, hi=2 * math.pi
    )

    def __post_init__(self) -> None:
        check_ranges(self)


def cruise_speed(vehicle: VehicleParams) -> float:
    """Surge balance X_u|u| u|u| + X_prop = 0: u = sqrt(X_prop / -X_u|u|) [m/s] (W = B, level).

    Ballast does not enter it: the loaded and the configured vehicle give the same speed.

    Raises:
        ValueError: ``Xuu >= 0`` or ``X_prop < 0`` (no balance exists).
    """
    if vehicle.Xuu >= 0.0 or vehicle.X_prop < 0.0:
        raise ValueError(f"no surge balance for Xuu = {vehicle.Xuu}, X_prop = {vehicle.X_prop}")
    return math.sqrt(vehicle.X_prop / -vehicle.Xuu)


@dataclass(frozen=True)
class ConfiguredVehicle:
    """The vehicle of a vehicle file as a :class:`PhysicsConfig` configures it.

    Built from the loaded parameters and the configuration; ``vehicle`` and ``model`` follow
    from them on construction (and are left out of equality, which they add nothing to).

    Args:
        loaded: Vehicle parameters as read from the vehicle file (before ballast).
        cfg: Physics configuration (its ballast and current shape the vehicle).
    """

    loaded: VehicleParams
    """The vehicle file's parameters, before ballast."""
    cfg: PhysicsConfig
    """The configuration the vehicle was built under."""
    vehicle: VehicleParams = field(init=False, repr=False, compare=False)
    """The vehicle as configured: ``loaded`` with ``cfg.ballast`` applied (once, here)."""
    model: RemusModel = field(init=False, repr=False, compare=False)
    """The fast model of ``vehicle`` (its thrust and torque) in ``cfg.current_ned``."""

    def __post_init__(self) -> None:
        vehicle = with_ballast(self.loaded, self.cfg.ballast)
        object.__setattr__(self, "vehicle", vehicle)
        object.__setattr__(self, "model", RemusModel(vehicle, current_ned=self.cfg.current_ned))

    @property
    def cruise_speed(self) -> float:
        """The surge-balance speed of the vehicle (:func:`cruise_speed`) [m/s]."""
        return cruise_speed(self.vehicle)

    def with_config(self, cfg: PhysicsConfig) -> ConfiguredVehicle:
        """The same loaded vehicle under another configuration."""
        return ConfiguredVehicle(self.loaded, cfg)
