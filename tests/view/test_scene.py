"""Live-view geometry: frames against the simulator's own odometry, hull, fins, paths, errors."""

from __future__ import annotations

import dataclasses
import math

import pytest

from auv_contract import convert
from auv_contract.cdr import decode_odometry
from auv_contract.interface import FRAME_BASE, FRAME_BASE_FSD, FRAME_ODOM, FRAME_ODOM_NED
from auv_sim_node.vehicle import load_vehicle
from auv_view.config import ViewConfig
from auv_view.scene import (
    BASE_FSD_TO_BASE,
    HullGeometry,
    PathTracker,
    ReferenceBuffer,
    compose,
    fin_solids,
    hull_solids,
    rotate,
    tracking,
    vehicle_transforms,
    wrap_angle,
)

STATES = [  # x, y, z, phi, theta, psi, u, v, w, p, q, r: NED/FSD
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.5, 0, 0, 0, 0, 0),
    (12.0, -3.0, 7.5, 0.1, -0.2, 2.5, 1.5, 0, 0, 0, 0, 0),
    (-40.0, 25.0, 30.0, -0.17, 0.1, -3.0, 1.5, 0, 0, 0, 0, 0),
]


def _same_rotation(a, b, tol=1e-12):
    dot = abs(sum(x * y for x, y in zip(a, b, strict=True)))
    return abs(dot - 1.0) < tol


def _ned_pose(state):
    _, pose, _ = decode_odometry(convert.odometry_ned_bytes(state, 1_000_000_000))
    return pose[0:3], pose[3:7]


@pytest.mark.parametrize("state", STATES)
def test_base_link_in_odom_is_the_enu_odometry(state):
    """The transform the view derives from odom_ned equals what the simulator publishes on odom."""
    pos, q = _ned_pose(state)
    enu, ned, fixed = vehicle_transforms(pos, q)
    _, odom, _ = decode_odometry(convert.odometry_enu_bytes(state, 1_000_000_000))
    assert (enu.parent, enu.child) == (FRAME_ODOM, FRAME_BASE)
    assert enu.translation == pytest.approx(odom[0:3], abs=1e-12)
    assert _same_rotation(enu.rotation, odom[3:7])
    assert (ned.parent, ned.child) == (FRAME_ODOM_NED, FRAME_BASE_FSD)
    assert ned.translation == pytest.approx(pos, abs=0) and ned.rotation == pytest.approx(q)
    assert (fixed.parent, fixed.child) == (FRAME_ODOM, FRAME_ODOM_NED)


@pytest.mark.parametrize("state", STATES)
def test_ned_twin_puts_the_body_at_the_same_place(state):
    """odom -> odom_ned -> base_link_fsd -> base_link is the direct odom -> base_link."""
    enu, ned, fixed = vehicle_transforms(*_ned_pose(state))
    chained = compose(compose(fixed, ned), BASE_FSD_TO_BASE)
    assert chained.translation == pytest.approx(enu.translation, abs=1e-9)
    assert _same_rotation(chained.rotation, enu.rotation, tol=1e-12)


def test_fixed_transform_maps_ned_axes_to_enu():
    fixed = vehicle_transforms((0, 0, 0), (0, 0, 0, 1))[2]
    assert rotate(fixed.rotation, (1, 0, 0)) == pytest.approx((0, 1, 0))  # north = ENU y
    assert rotate(fixed.rotation, (0, 1, 0)) == pytest.approx((1, 0, 0))  # east = ENU x
    assert rotate(fixed.rotation, (0, 0, 1)) == pytest.approx((0, 0, -1))  # down = -ENU z


def test_compose_refuses_unconnected_frames():
    enu, ned, _ = vehicle_transforms((0, 0, 0), (0, 0, 0, 1))
    with pytest.raises(ValueError, match="cannot compose odom->base_link with odom_ned"):
        compose(enu, ned)


def _geometry(cfg: ViewConfig | None = None) -> HullGeometry:
    cfg = cfg or ViewConfig()
    return HullGeometry(
        length=cfg.hull_length, diameter=cfg.hull_diameter, nose_x=cfg.nose_x, fin_x=cfg.fin_x,
        fin_area=cfg.fin_area,
    )  # fmt: skip


def _x_extent(solid):
    """(aft, fore) x of a solid laid along the body x axis (its own z axis rotated onto x)."""
    axis = rotate(solid.rotation, (0, 0, 1))
    half = 0.5 * (solid.size[2] if solid.kind == "cylinder" else solid.size[0])
    if solid.kind == "cylinder":
        assert axis == pytest.approx((1, 0, 0), abs=1e-12)
    return solid.position[0] - half, solid.position[0] + half


def test_hull_is_the_remus_size():
    g = _geometry()
    solids = hull_solids(g)
    aft = min(_x_extent(s)[0] for s in solids)
    fore = max(_x_extent(s)[1] for s in solids)
    assert fore - aft == pytest.approx(1.33, abs=1e-12)
    assert fore == pytest.approx(0.611)  # the body origin (CB) is 0.611 m aft of the nose
    assert max(max(s.size[0], s.size[1]) for s in solids) == pytest.approx(0.191)
    tail = next(s for s in solids if s.name == "tail")
    assert tail.bottom_scale < 1.0 and tail.top_scale == 1.0  # narrow end aft
    assert rotate(tail.rotation, (0, 0, -1)) == pytest.approx((-1, 0, 0), abs=1e-12)


def test_hull_defaults_are_the_packaged_vehicles():
    """The view's defaults copy the vehicle file's L, d, x_fin, fin_area (auv-tuner passes them)."""
    v, cfg = load_vehicle(), ViewConfig()
    assert (cfg.hull_length, cfg.hull_diameter, cfg.fin_x, cfg.fin_area) == (
        v.L, v.d, v.x_fin, v.fin_area,
    )  # fmt: skip


def _trailing_edge(solid, post_x):
    """Body position of the fin's trailing edge (the far end from the post along its chord)."""
    chord_dir = rotate(solid.rotation, (-1, 0, 0))
    half = 0.5 * solid.size[0]
    return tuple(p + half * d for p, d in zip(solid.position, chord_dir, strict=True))


def test_fins_turn_with_prestero_signs():
    g = _geometry()
    level = {s.name: s for s in fin_solids(g, 0.0, 0.0)}
    turned = {s.name: s for s in fin_solids(g, math.radians(10), math.radians(10))}
    for name in ("rudder_top", "rudder_bottom"):  # positive rudder: trailing edge to port (+y)
        assert _trailing_edge(level[name], g.fin_x)[1] == pytest.approx(0.0, abs=1e-12)
        assert _trailing_edge(turned[name], g.fin_x)[1] > 0.01
    for name in ("stern_port", "stern_starboard"):  # positive stern: trailing edge down (-z)
        assert _trailing_edge(turned[name], g.fin_x)[2] < -0.01
    side = math.sqrt(g.fin_area)
    for s in level.values():  # hinged at the post: the leading edge is there, outside the hull
        lead = s.position[0] + 0.5 * side
        assert lead == pytest.approx(g.fin_x)
        assert math.hypot(s.position[1], s.position[2]) == pytest.approx(
            0.5 * g.diameter + 0.5 * side
        )


@pytest.mark.parametrize(
    ("yaw", "yaw_ref", "expected_deg"),
    [
        (0.0, 0.1, 5.729578),
        (math.pi - 0.05, 3 * math.pi + 0.05, 5.729578),  # across +-180 deg, reference unwrapped
        (-math.pi + 0.05, 2 * math.pi + math.pi - 0.05, -5.729578),
    ],
)
def test_tracking_errors_are_reference_minus_actual_wrapped(yaw, yaw_ref, expected_deg):
    tr = tracking(1.0, 10.0, yaw, 10.07, yaw_ref)
    assert tr.depth_error == pytest.approx(0.07)
    assert math.degrees(tr.yaw_error) == pytest.approx(expected_deg, abs=1e-5)


def test_wrap_angle():
    assert wrap_angle(4 * math.pi + 0.1) == pytest.approx(0.1)
    assert wrap_angle(-0.1) == pytest.approx(-0.1)
    assert wrap_angle(math.pi) == pytest.approx(-math.pi)


def test_reference_buffer_takes_the_latest_not_after_the_tick():
    buf = ReferenceBuffer(keep=4)
    assert buf.at(0) is None
    buf.add(100, 1.0, 0.1)
    buf.add(200, 2.0, 0.2)  # sent ahead of tick 200
    assert buf.at(150) == (1.0, 0.1)
    assert buf.at(200) == (2.0, 0.2)
    buf.add(100, 1.5, 0.15)  # a re-sent older tick replaces its entry
    assert buf.at(199) == (1.5, 0.15)
    assert buf.at(99) is None


def test_desired_path_follows_the_references_at_the_vehicles_speed():
    """Straight line at 1.5 m/s north with a 90 deg yaw reference: desired heads east at 1.5 m/s."""
    path = PathTracker(spacing=1.0, max_points=100)
    for k in range(11):
        t = 0.5 * k
        path.add(t, (1.5 * t, 0.0, 2.0), (3.0, math.pi / 2))
    assert len(path.actual) == len(path.desired) == 6  # t = 0, 1, ..., 5
    assert path.actual[-1] == pytest.approx((7.5, 0.0, 2.0))
    assert path.desired[-1] == pytest.approx((0.0, 7.5, 3.0), abs=1e-9)


def test_path_keeps_the_newest_points():
    path = PathTracker(spacing=0.0, max_points=3)
    for k in range(5):
        path.add(float(k), (float(k), 0.0, 0.0), None)
    assert [p[0] for p in path.actual] == [2.0, 3.0, 4.0]
    path.resize(0.0, 2)
    assert [p[0] for p in path.actual] == [3.0, 4.0]


def test_config_ranges():
    from auv_contract.errors import ConfigError

    with pytest.raises(ConfigError, match="port = 70000 is outside"):
        ViewConfig(port=70000)
    with pytest.raises(ConfigError, match=r"transform_rate = -1\.0 Hz is outside"):
        dataclasses.replace(ViewConfig(), transform_rate=-1.0)
