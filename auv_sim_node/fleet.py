"""Several vehicles in one world, stepped together on one clock (pure, no rclpy).

One simulator node hosts the vehicles named by its ``vehicles`` parameter (empty: the single
vehicle of the node's own namespace, as always). Each hosted vehicle has its namespace (its
odometry, fin state, status and fin command topics live there), its frame prefix, its vehicle
file, its initial state and the nodes whose commands it takes, set by the per-vehicle parameters
``<vehicle>.<field>`` of :class:`VehicleConfig`. The world shares one :class:`PhysicsConfig`
(step, fins, ballast, current) and one run configuration (tick, time mode, end time).

* :class:`HostedVehicle`: one vehicle as the node hosts it, every default resolved.
* :class:`Fleet`: the vehicles' simulators; :meth:`Fleet.advance` integrates every vehicle over
  the same tick, each with its own commands (named by :func:`auv_sim_node.lockstep.input_key`,
  the handshake's names, so that :class:`auv_sim_node.lockstep.Lockstep` waits for all of them).

With one unnamed vehicle a :class:`Fleet` does exactly what a lone
:class:`auv_sim_node.simulator.VehicleSimulator` does, operation for operation.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from auv_contract.errors import ConfigError
from auv_contract.paramspec import check_ranges, param
from auv_contract.vehicles import (
    VEHICLES_PARAM,
    VehicleNaming,
    check_distinct,
    in_namespace,
    vehicle_names,
)
from auv_sim_node.lockstep import input_key
from auv_sim_node.plant import PhysicsConfig
from auv_sim_node.run_config import SimRunConfig
from auv_sim_node.simulator import AppliedFins, VehicleSimulator
from auv_sim_node.vehicle import VehicleParams, load_vehicle

VEHICLES_DESCRIPTION = (
    "Vehicles this simulator hosts in one world on one /clock, e.g. [remus1, remus2]; each is "
    "configured by its <vehicle>.* parameters and publishes under its namespace. Empty = one "
    "vehicle in the node's own namespace (frame_prefix, vehicle_file, rudder_source, stern_source "
    "and the initial_* physics then apply to it)"
)
FINS = ("rudder", "stern")
"""The fin inputs of every vehicle."""


@dataclass(frozen=True, kw_only=True)
class VehicleConfig(VehicleNaming):
    """The per-vehicle parameters of a hosted vehicle (``<vehicle>.<field>``): its naming
    (:class:`auv_contract.vehicles.VehicleNaming`) and what the simulator needs."""

    vehicle_file: str = param(
        "", "Vehicle coefficient YAML file; empty = the simulator's vehicle_file", read_only=True
    )
    initial_position: tuple[float, float, float] = param(
        (0.0, 0.0, 0.0),
        "Initial position (north, east, depth) in odom_ned, the world's shared origin",
        unit="m",
        lo=-1e6,
        hi=1e6,
        length=3,
        read_only=True,
    )
    initial_yaw: float = param(
        0.0,
        "Initial yaw (NED heading)",
        unit="rad",
        lo=-2 * math.pi,
        hi=2 * math.pi,
        read_only=True,
    )
    rudder_source: str = param(
        "",
        "Node whose rudder commands on <namespace>/fins/rudder_cmd are accepted; empty = the "
        "simulator's rudder_source in the vehicle's namespace",
        read_only=True,
    )
    stern_source: str = param(
        "",
        "Node whose stern-plane commands on <namespace>/fins/stern_cmd are accepted; empty = "
        "the simulator's stern_source in the vehicle's namespace",
        read_only=True,
    )

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.initial_position[2] < 0.0:
            raise ConfigError(
                f"initial_position depth = {self.initial_position[2]} m must be >= 0 (NED, down)"
            )


@dataclass(frozen=True, kw_only=True)
class HostedVehicle:
    """One vehicle of the world with every default resolved."""

    name: str
    """Vehicle name (``""``: the single vehicle of the node's namespace)."""
    namespace: str
    """Absolute namespace of its topics (``"/remus1"``; ``""``: the node's own)."""
    frame_prefix: str
    """Put before its frame ids (``"remus1/"``)."""
    vehicle_file: str
    """Its vehicle coefficient file (empty: the packaged one)."""
    rudder_source: str
    """Node whose rudder commands it takes (empty: any)."""
    stern_source: str
    """Node whose stern-plane commands it takes (empty: any)."""
    initial: tuple[float, float, float, float] | None = None
    """(north [m], east [m], depth [m], yaw [rad]) at reset; ``None``: the physics config's."""

    def key(self, fin: str) -> str:
        """The handshake's name of its ``fin`` input (:func:`input_key`)."""
        return input_key(self.name, fin)

    def topic(self, name: str) -> str:
        """A relative contract topic name under the vehicle's namespace."""
        return in_namespace(self.namespace, name)

    def source(self, fin: str) -> str:
        """The source node of its ``fin`` (``"rudder"`` or ``"stern"``) input."""
        return self.rudder_source if fin == "rudder" else self.stern_source

    def physics(self, phys: PhysicsConfig) -> PhysicsConfig:
        """The world's physics with this vehicle's initial state."""
        if self.initial is None:
            return phys
        north, east, depth, yaw = self.initial
        return dataclasses.replace(
            phys, initial_north=north, initial_east=east, initial_depth=depth, initial_yaw=yaw
        )


def single_vehicle(run: SimRunConfig) -> HostedVehicle:
    """The one vehicle of a simulator without ``vehicles``: its run settings as they are."""
    return HostedVehicle(
        name="",
        namespace="",
        frame_prefix=run.frame_prefix,
        vehicle_file=run.vehicle_file,
        rudder_source=run.rudder_source,
        stern_source=run.stern_source,
    )


def _in_namespace(source: str, namespace: str) -> str:
    return source if not source or source.startswith("/") else f"{namespace}/{source}"


def hosted_vehicle(name: str, cfg: VehicleConfig, run: SimRunConfig) -> HostedVehicle:
    """Vehicle ``name`` of a world, its empty settings filled from ``run`` and its name."""
    names = vehicle_names(name, cfg)
    namespace = names.namespace
    return HostedVehicle(
        name=name,
        namespace=namespace,
        frame_prefix=names.frame_prefix,
        vehicle_file=cfg.vehicle_file or run.vehicle_file,
        rudder_source=_in_namespace(cfg.rudder_source or run.rudder_source, namespace),
        stern_source=_in_namespace(cfg.stern_source or run.stern_source, namespace),
        initial=(*cfg.initial_position, cfg.initial_yaw),
    )


def check_world(vehicles: Sequence[HostedVehicle], run: SimRunConfig, sensors: bool) -> None:
    """Settings a world of several vehicles cannot take.

    Raises:
        ConfigError: a run-wide ``frame_prefix`` (each vehicle has its own), the sensor model
            (one vehicle's), or two vehicles sharing a namespace or a frame prefix.
    """
    if len(vehicles) == 1 and not vehicles[0].name:
        return
    if run.frame_prefix:
        raise ConfigError(
            f"frame_prefix = {run.frame_prefix!r} with {VEHICLES_PARAM}: set each vehicle's "
            "<vehicle>.frame_prefix instead"
        )
    if sensors:
        raise ConfigError(
            f"the sensors.* model runs on a single vehicle: turn it off or drop {VEHICLES_PARAM}"
        )
    check_distinct(vehicles)


class Fleet:
    """The simulators of a world's vehicles, stepped together.

    Args:
        vehicles: The hosted vehicles, in publish order.
        phys: The world's physics (each vehicle's initial state put in, see
            :meth:`HostedVehicle.physics`).
        load: Loads a vehicle file (empty name: the packaged one); loaded once per file.
    """

    def __init__(
        self,
        vehicles: Sequence[HostedVehicle],
        phys: PhysicsConfig,
        load: Callable[[str | None], VehicleParams] = load_vehicle,
    ) -> None:
        self.vehicles = tuple(vehicles)
        loaded: dict[str, VehicleParams] = {}
        for v in self.vehicles:
            if v.vehicle_file not in loaded:
                loaded[v.vehicle_file] = load(v.vehicle_file or None)
        self.sims = tuple(
            VehicleSimulator(loaded[v.vehicle_file], v.physics(phys)) for v in self.vehicles
        )
        self.keys = tuple(v.key(fin) for v in self.vehicles for fin in FINS)
        """Every vehicle's input names, vehicle by vehicle."""

    def advance(self, duration: float, commands: Mapping[str, float]) -> tuple[AppliedFins, ...]:
        """Integrate every vehicle over ``duration`` [s] with its commands (``commands`` by
        input name [rad]); the fins each applied, in vehicle order."""
        return tuple(
            sim.advance(duration, commands[v.key("rudder")], commands[v.key("stern")])
            for v, sim in zip(self.vehicles, self.sims, strict=True)
        )

    def nonfinite(self) -> str:
        """The non-finite state components, ``"remus2: x, u"`` per vehicle; empty if sound."""
        parts = []
        for v, sim in zip(self.vehicles, self.sims, strict=True):
            bad = sim.nonfinite()
            if bad:
                parts.append(f"{v.name}: {', '.join(bad)}" if v.name else ", ".join(bad))
        return "; ".join(parts)

    def last_command(self, key: str) -> float:
        """The held command of input ``key`` [rad] (:meth:`VehicleSimulator.last_command`)."""
        for v, sim in zip(self.vehicles, self.sims, strict=True):
            for fin in FINS:
                if v.key(fin) == key:
                    return sim.last_command(fin)
        raise ValueError(f"input = {key!r} is not one of: {', '.join(self.keys)}")

    def reconfigure(self, phys: PhysicsConfig) -> None:
        """Every vehicle to the new world physics (time, state and fins kept)."""
        for v, sim in zip(self.vehicles, self.sims, strict=True):
            sim.reconfigure(v.physics(phys))

    @property
    def states(self) -> tuple[tuple[float, ...], ...]:
        """Each vehicle's 12-state, in vehicle order."""
        return tuple(sim.state for sim in self.sims)

    @property
    def rejected(self) -> int:
        """Non-finite fin commands rejected, all vehicles."""
        return sum(sim.rejected for sim in self.sims)

    @property
    def saturated(self) -> int:
        """Fin commands saturated, all vehicles."""
        return sum(sim.saturated for sim in self.sims)
