"""The configured vehicle: ballast applied once, by its one owner; the model in the current."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import pytest

from auv_sim_node import plant
from auv_sim_node.plant import ConfiguredVehicle, PhysicsConfig, cruise_speed
from auv_sim_node.simulator import VehicleSimulator
from auv_sim_node.trim import linearize, trim_level
from auv_sim_node.vehicle import BALLAST_MODES, VehicleParams, load_vehicle, with_ballast

PACKAGE = Path(__file__).resolve().parents[2] / "auv_sim_node"


@pytest.fixture(scope="module")
def vehicle() -> VehicleParams:
    return load_vehicle()


@pytest.mark.parametrize("ballast", BALLAST_MODES)
def test_the_configured_vehicle_is_one_application_of_the_ballast(
    vehicle: VehicleParams, ballast: str
):
    configured = ConfiguredVehicle(vehicle, PhysicsConfig(ballast=ballast))
    once = with_ballast(vehicle, ballast)
    assert configured.loaded is vehicle
    assert configured.vehicle == once
    assert (configured.vehicle.W, configured.vehicle.B) == (once.W, once.B)
    assert configured.model.params is configured.vehicle


def test_thesis_ballast_keeps_the_files_buoyancy(vehicle: VehicleParams):
    assert vehicle.B > vehicle.W  # the file's vehicle is positively buoyant
    thesis = ConfiguredVehicle(vehicle, PhysicsConfig(ballast="thesis")).vehicle
    neutral = ConfiguredVehicle(vehicle, PhysicsConfig(ballast="neutral")).vehicle
    assert (thesis.W, thesis.B) == (vehicle.W, vehicle.B)
    assert (neutral.W, neutral.B) == (vehicle.W, vehicle.W)


def test_ballast_is_applied_once_per_configuration(
    vehicle: VehicleParams, monkeypatch: pytest.MonkeyPatch
):
    modes: list[str] = []

    def counted(params: VehicleParams, mode: str) -> VehicleParams:
        modes.append(mode)
        return with_ballast(params, mode)

    monkeypatch.setattr(plant, "with_ballast", counted)
    sim = VehicleSimulator(vehicle, PhysicsConfig(ballast="thesis", initial="cruise_trimmed"))
    assert modes == ["thesis"]  # built, then reset to the trim: one application
    trim = trim_level(sim.configured)
    linearize(sim.configured, trim.state, (trim.rudder, trim.stern))
    sim.reset()
    assert modes == ["thesis"]
    sim.reconfigure(PhysicsConfig(ballast="neutral"))
    assert modes == ["thesis", "neutral"]
    assert sim.vehicle.B == vehicle.W


def test_only_the_configured_vehicle_applies_ballast():
    # Besides its definition (vehicle.py) and the package's re-export, only plant.py names it.
    users = set()
    for path in PACKAGE.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            named = (
                (isinstance(node, ast.Name) and node.id == "with_ballast")
                or (isinstance(node, ast.Attribute) and node.attr == "with_ballast")
                or (isinstance(node, ast.alias) and node.name == "with_ballast")
            )
            if named:
                users.add(path.relative_to(PACKAGE).as_posix())
    assert users == {"plant.py", "__init__.py"}


def test_the_model_carries_the_current_and_the_trim_ignores_it(vehicle: VehicleParams):
    still = PhysicsConfig(ballast="thesis", initial_depth=5.0)
    flowing = dataclasses.replace(still, current_ned=(0.3, -0.2, 0.05))
    moving = ConfiguredVehicle(vehicle, flowing)
    assert moving.model.current_ned == (0.3, -0.2, 0.05)
    assert trim_level(moving) == trim_level(ConfiguredVehicle(vehicle, still))


def test_cruise_speed_is_the_surge_balance(vehicle: VehicleParams):
    configured = ConfiguredVehicle(vehicle, PhysicsConfig(ballast="thesis"))
    assert configured.cruise_speed == cruise_speed(vehicle) == cruise_speed(configured.vehicle)
    with pytest.raises(ValueError, match="no surge balance"):
        cruise_speed(dataclasses.replace(vehicle, Xuu=0.0))


def test_with_config_keeps_the_loaded_vehicle(vehicle: VehicleParams):
    neutral = ConfiguredVehicle(vehicle, PhysicsConfig())
    thesis = neutral.with_config(PhysicsConfig(ballast="thesis"))
    assert thesis.loaded is vehicle and thesis.vehicle == vehicle
    assert thesis == ConfiguredVehicle(vehicle, PhysicsConfig(ballast="thesis")) != neutral
    with pytest.raises(dataclasses.FrozenInstanceError):
        thesis.cfg = PhysicsConfig()  # type: ignore[misc]
