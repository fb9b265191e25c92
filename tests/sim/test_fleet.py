"""Several vehicles in one world: the per-vehicle record, the joint step, the joint handshake."""

from __future__ import annotations

import math

import pytest

from auv_contract.errors import ConfigError
from auv_contract.vehicles import check_vehicle_names
from auv_sim_node.fleet import (
    Fleet,
    VehicleConfig,
    check_world,
    hosted_vehicle,
    single_vehicle,
)
from auv_sim_node.lockstep import Lockstep
from auv_sim_node.plant import PhysicsConfig
from auv_sim_node.run_config import SimRunConfig
from auv_sim_node.simulator import VehicleSimulator
from auv_sim_node.vehicle import load_vehicle

RUN = SimRunConfig()
PHYS = PhysicsConfig(initial="cruise")


def _commands(k: int) -> tuple[float, float]:
    return 0.1 * math.sin(0.05 * k), 0.05 * math.cos(0.03 * k)


def test_one_unnamed_vehicle_steps_bit_for_bit_as_a_lone_simulator():
    fleet = Fleet((single_vehicle(RUN),), PHYS)
    lone = VehicleSimulator(load_vehicle(), PHYS)
    for k in range(200):
        rudder, stern = _commands(k)
        (fins,) = fleet.advance(0.05, {"rudder": rudder, "stern": stern})
        assert fins == lone.advance(0.05, rudder, stern)
    assert fleet.states == (lone.state,)


def test_each_vehicle_of_a_world_flies_as_it_would_alone():
    two = VehicleConfig(initial_position=(0.0, 20.0, 2.0), initial_yaw=0.5)
    vehicles = (
        hosted_vehicle("remus1", VehicleConfig(), RUN),
        hosted_vehicle("remus2", two, RUN),
    )
    fleet = Fleet(vehicles, PHYS)
    alone = [VehicleSimulator(load_vehicle(), v.physics(PHYS)) for v in vehicles]
    origin = VehicleSimulator(load_vehicle(), PhysicsConfig(initial_depth=2.0, initial_yaw=0.5))
    for k in range(200):
        rudder, stern = _commands(k)
        other = (-stern, rudder)  # the second vehicle gets commands of its own
        fleet.advance(
            0.05, {"remus1/rudder": rudder, "remus1/stern": stern, "remus2/rudder": other[0],
                   "remus2/stern": other[1]},
        )  # fmt: skip
        alone[0].advance(0.05, rudder, stern)
        alone[1].advance(0.05, *other)
        origin.advance(0.05, *other)
    assert fleet.states == (alone[0].state, alone[1].state)
    shifted = fleet.states[1]
    assert shifted[1] - origin.state[1] == pytest.approx(20.0, abs=1e-9)
    assert shifted[2:] == origin.state[2:]  # the offset start moves nothing but the position


def test_a_world_defaults_namespace_prefix_and_sources_from_the_name():
    v = hosted_vehicle("remus2", VehicleConfig(), RUN)
    assert (v.namespace, v.frame_prefix) == ("/remus2", "remus2/")
    assert (v.source("rudder"), v.source("stern")) == (
        "/remus2/heading_controller",
        "/remus2/depth_controller",
    )
    assert v.topic("fins/rudder_cmd") == "/remus2/fins/rudder_cmd"
    own = hosted_vehicle("a", VehicleConfig(namespace="fleet/a/", rudder_source="/x/h"), RUN)
    assert (own.namespace, own.source("rudder")) == ("/fleet/a", "/x/h")
    single = single_vehicle(RUN)
    assert single.topic("odom") == "odom" and single.physics(PHYS) is PHYS


def test_the_handshake_waits_for_every_vehicle():
    lock = Lockstep(RUN, ["remus1", "remus2"])
    assert set(lock.every) == {"remus1/rudder", "remus1/stern", "remus2/rudder", "remus2/stern"}
    for name in ("remus1/rudder", "remus1/stern", "remus2/rudder"):
        assert lock.offer(name, 0, 0.0) == "accepted"
        assert not lock.ready()
    assert lock.missing() == ("remus2/stern",)
    assert lock.offer("remus2/stern", 0, 0.0) == "accepted" and lock.ready()
    assert set(lock.take()) == set(lock.every) and lock.tick == 1


@pytest.mark.parametrize(
    ("names", "match"),
    [(["remus1", "remus1"], "repeated"), (["remus-1"], "not a vehicle name"), ([""], "not a")],
)
def test_bad_vehicle_names_are_refused(names, match):
    with pytest.raises(ConfigError, match=match):
        check_vehicle_names(names)


def test_a_world_refuses_what_only_one_vehicle_can_have():
    pair = [hosted_vehicle(n, VehicleConfig(), RUN) for n in ("a", "b")]
    check_world(pair, RUN, sensors=False)
    with pytest.raises(ConfigError, match="frame_prefix"):
        check_world(pair, SimRunConfig(frame_prefix="x/"), sensors=False)
    with pytest.raises(ConfigError, match="sensors"):
        check_world(pair, RUN, sensors=True)
    same = [hosted_vehicle(n, VehicleConfig(namespace="/w"), RUN) for n in ("a", "b")]
    with pytest.raises(ConfigError, match="share a namespace"):
        check_world(same, RUN, sensors=False)
    with pytest.raises(ConfigError, match="depth"):
        VehicleConfig(initial_position=(0.0, 0.0, -1.0))
