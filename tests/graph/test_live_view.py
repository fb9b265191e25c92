"""The live view over the real Foxglove WebSocket protocol: a client built on ``websockets``
(``foxglove_client``, not the SDK) subscribes to every channel while the real simulator graph runs.
"""

from __future__ import annotations

import json
import math
import os
import re
import signal
import socket
import subprocess
import sys
import time

import pytest
from foxglove_client import (
    SUBPROTOCOL,
    FoxgloveClient,
    frame_transforms,
    protobuf_fields,
    scene_entities,
)
from graph_helpers import RESPONDER_SOURCES, Responder, odom_state, spin_until
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter

from auv_contract.interface import FRAME_BASE, FRAME_BASE_FSD, FRAME_ODOM, FRAME_ODOM_NED
from auv_sim_node.ros.node import SimNode
from auv_view import CHANNELS, LiveView, ServerError, ViewConfig, check_port
from auv_view.ros.node import ViewNode
from guidance_node.ros.node import GuidanceNode

RUDDER, STERN = 0.05, -0.03  # the responder's constant fin commands [rad]
ENCODING = {"/tf": "protobuf", "/vehicle/model": "protobuf", "/paths": "protobuf"}


def _wait(cond, timeout=10.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not cond():
        time.sleep(0.01)
    return cond()


def _subscribed_client(view: LiveView) -> FoxgloveClient:
    client = FoxgloveClient(view.url)
    assert _wait(lambda: len(client.channels) == len(CHANNELS))
    client.subscribe(list(CHANNELS))
    assert _wait(lambda: view.subscribed() == set(CHANNELS))
    return client


def test_advertises_every_channel_with_its_schema():
    view = LiveView(ViewConfig(port=0))
    client = FoxgloveClient(view.url)
    try:
        assert _wait(lambda: len(client.channels) == len(CHANNELS))
        assert client.subprotocol == SUBPROTOCOL
        assert "time" in client.server_info["capabilities"]
        for topic, schema in CHANNELS.items():
            ch = client.channel(topic)
            assert ch["schemaName"] == schema
            assert ch["encoding"] == ENCODING.get(topic, "json")
            assert ch["schemaEncoding"] == ("protobuf" if topic in ENCODING else "jsonschema")
        props = json.loads(client.channel("/tracking")["schema"])["properties"]
        assert {"depth_error_m", "yaw_error_deg", "depth_ref_m", "yaw_ref_deg"} <= set(props)
    finally:
        client.close()
        view.close()


def test_rates_are_limited_per_channel_in_wall_time():
    """10 Hz on /tf and 2 Hz on /paths over 1 s of (fake) wall time at 100 ticks/s."""
    now = [0.0]
    view = LiveView(
        ViewConfig(port=0, transform_rate=10.0, path_rate=2.0, plot_rate=0.0), clock=lambda: now[0]
    )
    client = _subscribed_client(view)
    try:
        for k in range(100):
            t_ns = k * 50_000_000
            view.reference(t_ns, 1.0, 0.0)
            view.fins(t_ns, 0.0, 0.0)
            view.odometry(t_ns, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
            now[0] += 0.01
        expected = {"/tf": 10, "/vehicle/model": 10, "/paths": 2, "/tracking": 100, "/fins": 100}
        assert view.sent == expected
        assert _wait(lambda: {t: len(client.received(t)) for t in CHANNELS} == expected)
    finally:
        client.close()
        view.close()


def test_a_port_in_use_is_a_server_error(ros_context):
    first = LiveView(ViewConfig(port=0))
    try:
        with pytest.raises(
            ServerError, match=rf"cannot serve the live view on 127\.0\.0\.1:{first.port}"
        ):
            ViewNode(context=ros_context, parameter_overrides=[Parameter("port", value=first.port)])
    finally:
        first.close()


def test_check_port_tells_a_busy_port_from_a_free_one():
    view = LiveView(ViewConfig(port=0))
    try:
        with pytest.raises(ServerError, match=rf"on 127\.0\.0\.1:{view.port}: .*in use"):
            check_port("127.0.0.1", view.port)
    finally:
        view.close()
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        free = probe.getsockname()[1]
    check_port("127.0.0.1", free)
    with pytest.raises(ServerError, match=r"cannot serve the live view on 192\.0\.2\.1:8765"):
        check_port("192.0.2.1", 8765)  # TEST-NET-1: not an address of this machine


@pytest.mark.graph
def test_every_channel_during_a_run_of_the_simulator_graph(ros_context):
    ctx = ros_context
    every_tick = [Parameter(n, value=0.0) for n in ("transform_rate", "plot_rate", "path_rate")]
    view = ViewNode(context=ctx, parameter_overrides=[Parameter("port", value=0), *every_tick])
    client = _subscribed_client(view.view)
    sim = SimNode(
        context=ctx,
        parameter_overrides=[
            Parameter("end_time", value=3.0),
            Parameter("min_subscribers", value=4),  # responder (odom, odom_ned), guidance, view
            *(Parameter(k, value=v) for k, v in RESPONDER_SOURCES.items()),
        ],
    )
    resp = Responder(rudder=RUDDER, stern=STERN, context=ctx)
    nodes = [sim, GuidanceNode(context=ctx), resp, view]
    ex = EventsExecutor(context=ctx)
    for n in nodes:
        ex.add_node(n)
    try:
        assert spin_until(ex, lambda: sim.state == "finished", 60.0)
        spin_until(ex, lambda: False, 0.2)
        view.close()  # the final paths
        stamps = sorted(
            {m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec for m in resp.odom_enu}
        )
        assert len(stamps) == 61  # 0 .. 3 s at 50 ms
        assert _wait(lambda: len(client.received("/tf")) == len(stamps))
        # /paths is large at every tick: under load the SDK's per-client queue may drop some
        # updates (it drops the oldest), so wait for the final one, not for a count
        n_paths = len(stamps) + 1  # one per tick and the final one at close()
        assert _wait(lambda: len(client.received("/paths")) == n_paths, timeout=3.0) or _wait(
            lambda: len(client.received("/paths")) >= 2
        )
    finally:
        client.close()
        for n in nodes:
            n.destroy_node()
        ex.shutdown()

    # every channel, stamped with the sim time of its tick
    for topic in CHANNELS:
        assert client.received(topic), f"nothing on {topic}"
        assert {t for t, _ in client.received(topic)} <= set(stamps), topic
    assert [t for t, _ in client.received("/tf")] == stamps
    assert client.times and max(client.times) == stamps[-1]

    # /tf: base_link in odom is the simulator's ENU odometry of the same tick; NED twin and fixed
    enu_by_stamp = {
        m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec: odom_state(m)
        for m in resp.odom_enu
    }
    ned_by_stamp = {
        m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec: odom_state(m)
        for m in resp.odom_ned
    }
    for t_ns, payload in client.received("/tf")[:: len(stamps) // 6]:
        frames = frame_transforms(payload)
        assert set(frames) == {
            (FRAME_ODOM, FRAME_BASE),
            (FRAME_ODOM_NED, FRAME_BASE_FSD),
            (FRAME_ODOM, FRAME_ODOM_NED),
        }
        pos, quat = frames[(FRAME_ODOM, FRAME_BASE)]
        enu = enu_by_stamp[t_ns]
        assert pos == pytest.approx(enu[0:3], abs=1e-9)
        dot = sum(a * b for a, b in zip(quat, enu[3:7], strict=True))
        assert abs(abs(dot) - 1.0) < 1e-9
        assert frames[(FRAME_ODOM_NED, FRAME_BASE_FSD)][0] == pytest.approx(
            ned_by_stamp[t_ns][0:3], abs=1e-12
        )
        assert frames[(FRAME_ODOM, FRAME_ODOM_NED)][1] == pytest.approx(
            (math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0)
        )

    # /tracking and /fins: plottable JSON with the sign conventions of the run summary
    last = json.loads(client.received("/tracking")[-1][1])
    assert last["depth_error_m"] == pytest.approx(last["depth_ref_m"] - last["depth_m"])
    assert last["t"] == pytest.approx(stamps[-1] * 1e-9)
    assert last["yaw_ref_deg"] > 0.0  # the spiral's yaw ramp has started
    fins = [json.loads(p) for _, p in client.received("/fins")]
    assert fins[-1]["rudder_deg"] == pytest.approx(math.degrees(RUDDER))
    assert fins[-1]["stern_plane_deg"] == pytest.approx(math.degrees(STERN))

    # /vehicle/model: the hull and four fins, locked to base_link
    model = scene_entities(client.received("/vehicle/model")[-1][1])["remus100"]
    assert model[2][0].decode() == FRAME_BASE and model[5] == [1]  # frame_id, frame_locked
    assert (len(model[8]), len(model[9]), len(model[10])) == (4, 1, 2)  # cubes, spheres, cyl.

    # /paths: actual and desired line strips in odom_ned; the final update has the whole run
    paths = scene_entities(client.received("/paths")[-1][1])
    assert set(paths) == {"actual_path", "desired_path"}
    for entity in paths.values():
        assert entity[2][0].decode() == FRAME_ODOM_NED
        line = protobuf_fields(entity[11][0])
        assert len(line[5]) == 7  # points every 0.5 s of sim time over 0 .. 3 s


@pytest.mark.graph
def test_process_serves_and_stops_on_sigterm(ros_domain):
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "auv_view", "--ros-args", "-p", "port:=0"],
        stderr=subprocess.PIPE, text=True, env=env,
    )  # fmt: skip
    try:
        url = None
        deadline = time.monotonic() + 30.0
        while url is None and time.monotonic() < deadline:
            line = proc.stderr.readline()
            if not line:
                break
            found = re.search(r"live view for Foxglove on (ws://[\d.]+:\d+)", line)
            url = found.group(1) if found else None
        assert url, "no address logged"
        client = FoxgloveClient(url)
        assert _wait(lambda: len(client.channels) == len(CHANNELS))
        client.close()
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=10.0) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
