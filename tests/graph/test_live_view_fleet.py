"""The live view of two vehicles in one world over the real Foxglove WebSocket protocol: each
vehicle in its prefixed frames, with its own hull, paths and plot channels (``foxglove_client``,
not the SDK, reads what the server sends)."""

from __future__ import annotations

import json
import socket
import threading
from pathlib import Path

import pytest
from conftest import wait_for
from foxglove_client import (
    FoxgloveClient,
    connect_when_up,
    frame_transforms,
    protobuf_fields,
    scene_entities,
)
from graph_helpers import RESPONDER_SOURCES, Responder, odom_state, run_nodes_until
from rclpy.parameter import Parameter

from auv_bag import open_bag
from auv_contract.cdr import decode_odometry
from auv_contract.vehicles import VehicleNaming, vehicle_names
from auv_launch import launch, load_description
from auv_launch.live import LIVE_VIEW, with_live_view
from auv_sim_node.ros.node import SimNode
from auv_view import LiveView, ViewConfig
from auv_view.live import channels
from auv_view.ros.node import ViewNode
from guidance_node.ros.node import GuidanceNode

NAMES = ("remus1", "remus2")
PAIR = tuple(vehicle_names(n, VehicleNaming()) for n in NAMES)
EAST = 20.0  # remus2 starts 20 m east of remus1 [m]
SCENE = ("/tf", "/vehicle/model", "/paths")
GRAPHS = Path(__file__).resolve().parents[2] / "auv_launch" / "graphs"


def _frames(prefix: str) -> set[tuple[str, str]]:
    """The view's transforms of the vehicle with frame prefix ``prefix``."""
    p = prefix
    return {
        (f"{p}odom", f"{p}base_link"),
        (f"{p}odom_ned", f"{p}base_link_fsd"),
        (f"{p}odom", f"{p}odom_ned"),
        ("odom", f"{p}odom"),
    }


def _by_vehicle(client: FoxgloveClient) -> dict[str, dict[int, dict]]:
    """Each vehicle's /tf messages by stamp (a message holds one vehicle's transforms)."""
    out: dict[str, dict[int, dict]] = {n: {} for n in NAMES}
    for t_ns, payload in client.received("/tf"):
        frames = frame_transforms(payload)
        (name,) = [n for n in NAMES if set(frames) == _frames(f"{n}/")]
        out[name][t_ns] = frames
    return out


def _entities(client: FoxgloveClient, topic: str) -> dict[str, dict[int, list]]:
    """The latest version of every scene entity received on ``topic``."""
    out: dict[str, dict[int, list]] = {}
    for _, payload in client.received(topic):
        out.update(scene_entities(payload))
    return out


def _stamp(msg) -> int:
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def test_each_vehicle_is_rate_limited_on_its_own_and_drawn_with_its_ids():
    """10 Hz on /tf per vehicle over 1 s of (fake) wall time: both vehicles' frames go out."""
    now = [0.0]
    cfg = ViewConfig(port=0, transform_rate=10.0, path_rate=2.0, plot_rate=0.0)
    view = LiveView(cfg, PAIR, clock=lambda: now[0])
    client = FoxgloveClient(view.url)
    try:
        assert wait_for(lambda: len(client.channels) == len(view.channels), 10.0)
        client.subscribe(list(view.channels))
        assert wait_for(lambda: view.subscribed() == set(view.channels), 10.0)
        for k in range(100):
            t_ns = k * 50_000_000
            for name, east in zip(NAMES, (0.0, EAST), strict=True):
                view.reference(t_ns, 1.0, 0.0, vehicle=name)
                view.fins(t_ns, 0.01, -0.02, vehicle=name)
                view.odometry(t_ns, (0.1 * k, east, 0.5), (0.0, 0.0, 0.0, 1.0), vehicle=name)
            now[0] += 0.01
        expected = {"/tf": 20, "/vehicle/model": 20, "/paths": 4}
        expected |= {f"/{n}/{kind}": 100 for n in NAMES for kind in ("tracking", "fins")}
        assert view.sent == expected
        assert wait_for(
            lambda: {t: len(client.received(t)) for t in view.channels} == expected, 10.0
        )
    finally:
        client.close()
        view.close()
    tf = _by_vehicle(client)
    assert [len(tf[n]) for n in NAMES] == [10, 10]
    last = tf["remus2"][max(tf["remus2"])]
    assert last[("remus2/odom_ned", "remus2/base_link_fsd")][0] == pytest.approx((9.0, EAST, 0.5))
    _check_scene(client)
    fins = json.loads(client.received("/remus2/fins")[-1][1])
    assert fins["rudder_deg"] == pytest.approx(0.573, abs=1e-3)


@pytest.mark.graph
def test_two_hosted_vehicles_each_in_its_prefixed_frames(ros_context):
    """The simulator hosts remus1 and remus2; the view shows each vehicle's odometry of every
    tick in its own frames, hull and paths, and plots each one's errors on its own channel."""
    ctx = ros_context
    every_tick = [Parameter(n, value=0.0) for n in ("transform_rate", "plot_rate", "path_rate")]
    view = ViewNode(
        context=ctx,
        parameter_overrides=[
            Parameter("port", value=0),
            Parameter("vehicles", value=list(NAMES)),
            *every_tick,
        ],
    )
    assert view.view.channels == channels(PAIR)
    client = FoxgloveClient(view.view.url)
    assert wait_for(lambda: len(client.channels) == len(view.view.channels), 10.0)
    client.subscribe(list(view.view.channels))
    assert wait_for(lambda: view.view.subscribed() == set(view.view.channels), 10.0)
    sim = SimNode(
        context=ctx,
        parameter_overrides=[
            Parameter("end_time", value=2.0),
            Parameter("vehicles", value=list(NAMES)),
            Parameter("remus2.initial_position", value=[0.0, EAST, 0.0]),
            Parameter("min_subscribers", value=8),  # per vehicle: responder 2, guidance, view
            *(Parameter(k, value=v) for k, v in RESPONDER_SOURCES.items()),
        ],
    )
    resp = {n: Responder(rudder=0.05, stern=-0.03, context=ctx, namespace=f"/{n}") for n in NAMES}
    guidance = [GuidanceNode(context=ctx, namespace=f"/{n}") for n in NAMES]
    nodes = [sim, *resp.values(), *guidance, view]
    ticks = 2 * 41  # 0 .. 2 s at 50 ms, each vehicle

    def everything_in() -> bool:
        heard = sum(len(r.odom_enu) for r in resp.values())
        return sim.state == "finished" and view.view.sent["/tf"] == heard == ticks

    try:
        done = run_nodes_until(ctx, nodes, everything_in, 60.0)
        assert done, (sim.state, view.view.sent)
        view.close()
        assert wait_for(lambda: sum(map(len, _by_vehicle(client).values())) == ticks, 10.0)
    finally:
        client.close()

    tf = _by_vehicle(client)
    for name in NAMES:
        odom = {_stamp(m): odom_state(m) for m in resp[name].odom_enu}
        assert sorted(tf[name]) == sorted(odom) and len(odom) == 41  # 0 .. 2 s at 50 ms
        for t_ns, frames in tf[name].items():
            pos, _ = frames[(f"{name}/odom", f"{name}/base_link")]
            assert pos == pytest.approx(odom[t_ns][0:3], abs=1e-9), (name, t_ns)
            assert frames[("odom", f"{name}/odom")] == ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    first = min(tf["remus1"])
    start = [tf[n][first][(f"{n}/odom", f"{n}/base_link")][0] for n in NAMES]
    assert start[1][0] - start[0][0] == pytest.approx(EAST)  # ENU x is east
    for name in NAMES:
        track = json.loads(client.received(f"/{name}/tracking")[-1][1])
        assert track["depth_error_m"] == pytest.approx(track["depth_ref_m"] - track["depth_m"])
        assert client.received(f"/{name}/fins")
    paths = _check_scene(client)
    for entity in paths.values():  # the final paths: a point every 0.5 s over 0 .. 2 s
        assert len(protobuf_fields(entity[11][0])[5]) == 5


def _check_scene(client: FoxgloveClient) -> dict[str, dict[int, list]]:
    """Each vehicle's hull in its base_link and paths in its odom_ned; the path entities."""
    models = _entities(client, "/vehicle/model")
    assert {i: m[2][0].decode() for i, m in models.items()} == {
        "remus1/remus100": "remus1/base_link",
        "remus2/remus100": "remus2/base_link",
    }
    paths = _entities(client, "/paths")
    assert {i: e[2][0].decode() for i, e in paths.items()} == {
        f"{n}/{p}_path": f"{n}/odom_ned" for n in NAMES for p in ("actual", "desired")
    }
    return paths


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.mark.graph
def test_the_two_spirals_graph_runs_with_the_live_view_of_both_vehicles(tmp_path):
    """``python -m auv_launch two_spirals.yaml --live``'s graph: the launcher hands the
    simulator's vehicles to the view; a client sees both vehicles' prefixed transforms."""
    port = _free_port()
    desc = load_description(GRAPHS / "two_spirals.yaml").with_overrides({"auv_sim.end_time": 60.0})
    layout = tmp_path / "foxglove_layout.json"
    live = with_live_view(desc, port=port, layout=layout)
    # a composed run flies 60 s in about a wall second: send every tick the view receives
    live = live.with_overrides({f"{LIVE_VIEW}.transform_rate": 0.0})
    assert live.node(LIVE_VIEW).parameters["vehicles"] == NAMES
    assert live.end_node.parameters["min_subscribers"] == 12  # 10 + the view's two
    done = threading.Event()
    found: list[FoxgloveClient] = []

    def watch() -> None:
        client = connect_when_up(
            f"ws://127.0.0.1:{port}", lambda: not done.is_set(), channels=len(channels(PAIR))
        )
        if client is not None:
            client.subscribe(list(SCENE))
            found.append(client)

    watcher = threading.Thread(target=watch, daemon=True)
    watcher.start()
    try:
        result = launch(live, mode="composed", run_dir=tmp_path, timeout=120)
    finally:
        done.set()
        watcher.join(timeout=30.0)
    assert result.ok, result.message
    assert found, "no client connected to the live view"
    client = found[0]
    try:
        tf = _by_vehicle(client)
    finally:
        client.close()
    assert all(tf[n] for n in NAMES), {n: len(tf[n]) for n in NAMES}
    # each transform shows the pose its vehicle's odometry of that tick has in the bag
    odom = {n: {} for n in NAMES}
    for m in open_bag(tmp_path / "two_spirals.mcap").messages():
        for n in NAMES:
            if m.topic == f"/{n}/odom_ned":
                odom[n][m.log_time_ns] = decode_odometry(m.data)[1]
    for n in NAMES:
        for t_ns, frames in tf[n].items():
            pos, rot = frames[(f"{n}/odom_ned", f"{n}/base_link_fsd")]
            assert pos == pytest.approx(odom[n][t_ns][0:3], abs=1e-12), (n, t_ns)
            assert rot == pytest.approx(odom[n][t_ns][3:7], abs=1e-12), (n, t_ns)
    assert odom["remus2"][0][1] - odom["remus1"][0][1] == EAST  # NED y is east
    _check_scene(client)
    panels = json.loads(layout.read_text())["content"]["items"]
    assert panels[0]["content"]["config"]["followTf"] == "remus1/base_link"
