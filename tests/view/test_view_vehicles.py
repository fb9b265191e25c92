"""The live view of several vehicles, pure parts: naming, prefixed frames, channels, layout."""

from __future__ import annotations

import json

import pytest

from auv_contract import convert
from auv_contract.cdr import decode_odometry
from auv_contract.errors import ConfigError
from auv_contract.interface import FRAME_BASE, FRAME_BASE_FSD, FRAME_ODOM, FRAME_ODOM_NED
from auv_contract.vehicles import SINGLE_VEHICLE, VehicleNaming, check_distinct, vehicle_names
from auv_sim_node.fleet import VehicleConfig, hosted_vehicle
from auv_sim_node.run_config import SimRunConfig
from auv_view.layout import live_layout, write_layout
from auv_view.live import CHANNELS, channels, vehicle_topic
from auv_view.scene import IDENTITY, vehicle_transforms

STATE = (12.0, -3.0, 7.5, 0.1, -0.2, 2.5, 1.5, 0, 0, 0, 0, 0)  # NED/FSD 12-state
PAIR = (vehicle_names("remus1", VehicleNaming()), vehicle_names("remus2", VehicleNaming()))


def _pose():
    _, pose, _ = decode_odometry(convert.odometry_ned_bytes(STATE, 0))
    return pose[0:3], pose[3:7]


def test_the_view_names_a_vehicle_as_the_simulator_hosts_it():
    run = SimRunConfig()
    for name, naming in (("remus1", {}), ("a", {"namespace": "fleet/a/", "frame_prefix": "x_"})):
        shown = vehicle_names(name, VehicleNaming(**naming))
        hosted = hosted_vehicle(name, VehicleConfig(**naming), run)
        assert (shown.namespace, shown.frame_prefix) == (hosted.namespace, hosted.frame_prefix)
        assert shown.topic("odom_ned") == hosted.topic("odom_ned")
    assert PAIR[0].topic("odom_ned") == "/remus1/odom_ned"
    assert PAIR[0].frame(FRAME_BASE) == "remus1/base_link"
    assert SINGLE_VEHICLE.topic("odom_ned") == "odom_ned" and SINGLE_VEHICLE.frame("odom") == "odom"


def test_two_vehicles_may_not_share_a_namespace_or_a_prefix():
    same_prefix = vehicle_names("b", VehicleNaming(frame_prefix="remus1/"))
    with pytest.raises(ConfigError, match="share a frame_prefix: remus1/"):
        check_distinct([PAIR[0], same_prefix])
    with pytest.raises(ConfigError, match="share a namespace: /remus1"):
        check_distinct([PAIR[0], vehicle_names("c", VehicleNaming(namespace="/remus1"))])
    check_distinct(PAIR)


def test_the_single_vehicle_keeps_its_three_unprefixed_transforms():
    pos, q = _pose()
    assert vehicle_transforms(pos, q) == vehicle_transforms(pos, q, "")
    assert [(t.parent, t.child) for t in vehicle_transforms(pos, q)] == [
        (FRAME_ODOM, FRAME_BASE),
        (FRAME_ODOM_NED, FRAME_BASE_FSD),
        (FRAME_ODOM, FRAME_ODOM_NED),
    ]


def test_a_prefixed_vehicle_has_the_same_tree_in_its_frames_below_the_shared_odom():
    pos, q = _pose()
    plain = vehicle_transforms(pos, q)
    enu, ned, fixed, world = vehicle_transforms(pos, q, "remus1/")
    assert [(t.parent, t.child) for t in (enu, ned, fixed, world)] == [
        ("remus1/odom", "remus1/base_link"),
        ("remus1/odom_ned", "remus1/base_link_fsd"),
        ("remus1/odom", "remus1/odom_ned"),
        ("odom", "remus1/odom"),
    ]
    for a, b in zip(plain, (enu, ned, fixed), strict=True):
        assert (a.translation, a.rotation) == (b.translation, b.rotation)
    assert (world.translation, world.rotation) == ((0.0, 0.0, 0.0), IDENTITY)
    # the simulator's /tf names the same frames
    assert convert.tf_frames(["remus1/"]) == (("remus1/odom", "remus1/base_link"),)


def test_channels_of_the_single_vehicle_are_unchanged_and_each_vehicle_plots_on_its_own():
    assert list(CHANNELS) == ["/tf", "/vehicle/model", "/paths", "/tracking", "/fins"]
    assert channels() == CHANNELS
    two = channels(PAIR)
    assert list(two) == [
        "/tf", "/vehicle/model", "/paths", "/remus1/tracking", "/remus1/fins",
        "/remus2/tracking", "/remus2/fins",
    ]  # fmt: skip
    assert two["/remus2/fins"] == CHANNELS["/fins"]
    assert two["/remus1/tracking"] == CHANNELS["/tracking"]
    assert vehicle_topic(PAIR[1], "/tf") == "/tf"


def _panels(node):
    if node.get("type") == "panel":
        yield node
    for item in node.get("items", []):
        yield from _panels(item["content"])


def test_the_layout_of_two_vehicles_follows_the_first_and_plots_both(tmp_path):
    single = json.loads(live_layout().to_json())
    assert json.loads(live_layout([SINGLE_VEHICLE]).to_json()) == single
    path = write_layout(tmp_path / "run" / "layout.json", PAIR)
    panels = list(_panels(json.loads(path.read_text())["content"]))
    assert (panels[0]["config"]["followTf"], panels[0]["config"]["fixedFrame"]) == (
        "remus1/base_link",
        "odom",
    )
    series = [(s["value"], s["label"]) for p in panels[1:] for s in p["config"]["paths"]]
    assert series == [
        ("/remus1/tracking.depth_error_m", "remus1 z_ref - z"),
        ("/remus2/tracking.depth_error_m", "remus2 z_ref - z"),
        ("/remus1/tracking.yaw_error_deg", "remus1 psi_ref - psi"),
        ("/remus2/tracking.yaw_error_deg", "remus2 psi_ref - psi"),
        ("/remus1/fins.rudder_deg", "remus1 rudder"),
        ("/remus1/fins.stern_plane_deg", "remus1 stern plane"),
        ("/remus2/fins.rudder_deg", "remus2 rudder"),
        ("/remus2/fins.stern_plane_deg", "remus2 stern plane"),
    ]
    assert {v.split(".")[0] for v, _ in series} <= set(channels(PAIR))


def test_an_unwritable_layout_file_is_a_config_error(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(ConfigError, match="layout_file"):
        write_layout(tmp_path / "file" / "layout.json")
