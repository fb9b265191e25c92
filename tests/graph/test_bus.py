"""The composed graph's in-process bus (``auv_contract.ros.bus``) against the DDS path.

The bus must change nothing a user can see: the same bag (every topic, every message, byte for
byte; only the wall-clock-paced ``sim/status`` count may differ), the same stream on DDS for an
outside subscriber, and commands attributed per message (a rogue on the bus is counted and
ignored; a rogue outside the graph is never read).
"""

from __future__ import annotations

import dataclasses
import threading
from pathlib import Path
from typing import Any

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from graph_helpers import spin_until
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.serialization import deserialize_message

from auv_bag import open_bag
from auv_contract import convert
from auv_contract.interface import FIN_RUDDER, ODOM, RUDDER_CMD, SIM_STATUS
from auv_contract.ros.bus import LocalBus
from auv_contract.ros.qos import msg_class, qos_profile
from auv_launch import GraphStatus, launch, load_description
from auv_launch.description import NodeSpec

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
GRAPH = ROOT / "auv_launch" / "graphs" / "spiral_dive.yaml"
END = 6.0
TICKS = round(END / 0.05)


def _bag(run_dir: Path) -> dict[str, list[tuple[int, bytes]]]:
    with open_bag(run_dir / "spiral_dive.mcap") as bag:
        out: dict[str, list[tuple[int, bytes]]] = {}
        for m in bag.messages():
            out.setdefault(m.topic, []).append((m.log_time_ns, bytes(m.data)))
    return out


def _status(run_dir: Path) -> dict[str, str]:
    with open_bag(run_dir / "spiral_dive.mcap") as bag:
        last = [bag.decode(m) for m in bag.messages("/sim/status")][-1]
    return {kv.key: kv.value for kv in last.values}


def _run(
    tmp: Path,
    name: str,
    *,
    bus: bool = True,
    desc: Any = None,
    readers: int = 5,
    end: float = END,
    **kw: Any,
) -> Path:
    run_dir = tmp / name
    overrides = {"auv_sim.end_time": end, "auv_sim.min_subscribers": readers}
    result = launch(
        desc or load_description(GRAPH), mode="composed", bus=bus, run_dir=run_dir,
        overrides=overrides, timeout=120, **kw,
    )  # fmt: skip
    assert result.status is GraphStatus.FINISHED, result.message
    return run_dir


def test_bus_and_dds_paths_record_the_same_bag(ros_domain, tmp_path: Path):
    over_bus, over_dds = _bag(_run(tmp_path, "bus")), _bag(_run(tmp_path, "dds", bus=False))
    assert over_bus.keys() == over_dds.keys()
    for topic in over_bus:
        if topic not in ("/sim/status", "/diagnostics"):  # on a wall-clock timer: counts differ
            assert over_bus[topic] == over_dds[topic], topic
    assert len(over_bus["/odom"]) == TICKS + 1
    final = [
        deserialize_message(b["/sim/status"][-1][1], DiagnosticStatus) for b in (over_bus, over_dds)
    ]
    assert final[0] == final[1]  # the final report (rclpy leaves its padding bytes undefined)


def test_a_rogue_on_the_bus_is_counted_and_ignored(ros_domain, tmp_path: Path):
    clean = _bag(_run(tmp_path, "clean"))
    desc = load_description(GRAPH)
    rogue = NodeSpec(
        name="bus_rogue", cls="bus_rogue:BusRogue", script=Path(__file__).with_name("bus_rogue.py"),
        required=False,
    )  # fmt: skip
    run_dir = _run(tmp_path, "rogue", desc=dataclasses.replace(desc, nodes=(*desc.nodes, rogue)))
    attacked = _bag(run_dir)
    assert attacked["/odom_ned"] == clean["/odom_ned"]  # the trajectory is untouched
    status = _status(run_dir)
    assert int(status["rejected_foreign"]) >= TICKS - 1  # its NaNs seen, counted, dropped
    assert int(status["rejected"]) == 0  # none reached the core


class _Outside(Node):
    """Another participant in the graph's domain: reads /odom, floods the rudder command."""

    def __init__(self, **kw: Any) -> None:
        super().__init__("outside", **kw)
        self.stamps: list[int] = []
        self.last_status: dict[str, str] = {}
        self.last_message = ""
        self.create_subscription(msg_class(ODOM), ODOM.name, self._on_odom, qos_profile(ODOM))
        self.create_subscription(
            msg_class(SIM_STATUS), SIM_STATUS.name, self._on_status, qos_profile(SIM_STATUS)
        )
        self._pub = self.create_publisher(
            msg_class(RUDDER_CMD), RUDDER_CMD.name, qos_profile(RUDDER_CMD)
        )

    def _on_odom(self, msg: Any) -> None:
        stamp = msg.header.stamp
        self.stamps.append(stamp.sec * 1_000_000_000 + stamp.nanosec)

    def _on_status(self, msg: Any) -> None:
        self.last_status = {kv.key: kv.value for kv in msg.values}
        self.last_message = msg.message

    def flood(self) -> None:
        for t_ns in range(0, round(60e9), 50_000_000):  # a command for every tick
            self._pub.publish(convert.fin_command(FIN_RUDDER, 0.2, convert.time_msg(t_ns)))


def test_outside_nodes_see_the_stream_and_cannot_steer(ros_context, ros_domain, tmp_path: Path):
    # 60 s of sim time (about 0.4 s wall on the bus): long enough for the graph to discover the
    # outside node's publisher too before the final status counts it
    clean = _bag(_run(tmp_path, "clean", end=60.0, domain_id=ros_domain))
    outside = _Outside(context=ros_context)
    executor = EventsExecutor(context=ros_context)
    executor.add_node(outside)
    box: dict[str, Path] = {}
    graph = threading.Thread(
        # the simulator waits for the outside reader too (a sixth odometry subscription)
        target=lambda: box.update(
            run=_run(tmp_path, "watched", readers=6, end=60.0, domain_id=ros_domain)
        )
    )
    graph.start()
    try:
        while graph.is_alive():
            outside.flood()
            spin_until(executor, lambda: False, timeout=0.05)
        spin_until(executor, lambda: "stopped" in outside.last_message, timeout=5.0)
    finally:
        graph.join()
        executor.shutdown()
        outside.destroy_node()
    watched = _bag(box["run"])
    assert watched["/odom_ned"] == clean["/odom_ned"]  # the flood steered nothing
    assert int(_status(box["run"])["rejected_foreign"]) == 0  # not one flood message was read
    # the simulator's last word (its close(), after the bag): the flooder counted, by then surely
    # discovered (the recorded status may come before the graph has seen the flooder's writer)
    assert outside.last_status.get("foreign_publishers") == "1", outside.last_status
    seen, recorded = set(outside.stamps), {t for t, _ in watched["/odom"]}
    # the bus's stream on DDS (a busy reader of a keep_last(10) writer may miss some)
    assert seen <= recorded and len(seen) >= 200


class _FakeInlet:
    """What :class:`LocalBus` needs of an inlet (no node, no DDS)."""

    def __init__(self, name: str, immediate: bool = False, late: bool = False) -> None:
        self.topic_name, self.immediate, self.late, self.dds = name, immediate, late, None

    def watch(self) -> None:
        pass


def test_bus_delivers_in_publish_order_without_recursion():
    bus, log = LocalBus(), []
    depth = {"now": 0, "max": 0}

    def relay(data: bytes) -> None:  # answers every "a" message with a "b" message
        depth["now"] += 1
        depth["max"] = max(depth["max"], depth["now"])
        log.append(("relay", data))
        if int(data) < 100:
            bus.publish("/b", str(int(data) + 1).encode(), ("relay", "/"), to_dds=False)
            bus.publish("/a", str(int(data) + 1).encode(), ("relay", "/"), to_dds=False)
        depth["now"] -= 1

    bus.add_inlet(_FakeInlet("/a"), relay, sourced=False)
    bus.add_inlet(_FakeInlet("/b"), lambda d, src: log.append(("b", d, src)), sourced=True)
    bus.add_inlet(_FakeInlet("/b", immediate=True), lambda d: log.append(("tap", d)), sourced=False)
    bus.publish("/a", b"0", ("origin", "/"), to_dds=False)
    assert depth["max"] == 1  # a callback that publishes only queues
    assert bus.pending == 0 and bus.delivered == 201
    assert log[:4] == [("relay", b"0"), ("tap", b"1"), ("b", b"1", ("relay", "/")), ("relay", b"1")]


def test_a_late_inlet_is_called_after_the_topics_other_inlets():
    bus, log = LocalBus(), []
    bus.add_inlet(_FakeInlet("/a", late=True), lambda d: log.append("late"), sourced=False)
    bus.add_inlet(_FakeInlet("/a"), lambda d: log.append("first"), sourced=False)
    bus.add_inlet(_FakeInlet("/a", immediate=True), lambda d: log.append("tap"), sourced=False)
    bus.add_inlet(_FakeInlet("/a"), lambda d: log.append("second"), sourced=False)
    bus.publish("/a", b"0", ("origin", "/"), to_dds=False)
    assert log == ["tap", "first", "second", "late"]


def test_bus_yields_to_the_executor_after_its_budget():
    bus, seen = LocalBus(budget=0.0), []
    bus.resumed_by_loop()  # the spin loop drains again between executor turns
    bus.add_inlet(_FakeInlet("/a"), seen.append, sourced=False)
    bus._draining = True  # queue three messages as if published from a callback
    for i in range(3):
        bus.publish("/a", bytes([i]), ("n", "/"), to_dds=False)
    bus._draining = False
    bus.drain()
    assert seen == [b"\x00"] and bus.pending == 2  # one message, then back to the executor
    bus.drain()
    bus.drain()
    assert seen == [b"\x00", b"\x01", b"\x02"] and bus.pending == 0


def test_echoes_of_the_bus_on_dds_are_recognised():
    bus = LocalBus()
    bus.publish("/a", b"tick-1", ("n", "/"), to_dds=True)
    assert bus.is_echo("/a", b"tick-1") and not bus.is_echo("/a", b"tick-2")
    assert not bus.is_echo("/b", b"tick-1")
