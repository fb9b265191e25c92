"""The simulator's command intake under hostile input (real rclpy and DDS): publishers other than
the configured source, stamps off sim time, malformed JointStates, a vehicle that blows up."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
import yaml
from graph_helpers import RESPONDER_SOURCES, Responder, spin_until
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from auv_contract import convert
from auv_contract.interface import FIN_RUDDER, ODOM_NED, RUDDER_CMD
from auv_contract.ros.qos import msg_class, qos_profile
from auv_sim_node.ros.node import EXIT_FAULT, SimNode
from auv_sim_node.vehicle import PACKAGED_FILE

pytestmark = pytest.mark.graph


class Rogue(Node):
    """Publishes rudder commands ahead of the controller: on every ``/clock`` (which the simulator
    sends before the odometry), with ``make(clock_stamp)`` as the message."""

    def __init__(self, make: Any, *, name: str = "rogue", **kw: Any) -> None:
        super().__init__(name, **kw)
        self._make = make
        self._pub = self.create_publisher(
            msg_class(RUDDER_CMD), RUDDER_CMD.name, qos_profile(RUDDER_CMD)
        )
        self.create_subscription(Clock, "/clock", self._on_clock, qos_profile_sensor_data)
        self.create_subscription(  # an odometry reader like any controller
            msg_class(ODOM_NED), ODOM_NED.name, lambda _: None, qos_profile(ODOM_NED)
        )

    def _on_clock(self, msg: Clock) -> None:
        self._pub.publish(self._make(msg.clock))


def _run(ctx: object, rogue: Any | None, *, resp: dict | None = None, **params: Any):
    params = {**RESPONDER_SOURCES, "min_subscribers": 2, **params}
    sim = SimNode(
        context=ctx, parameter_overrides=[Parameter(k, value=v) for k, v in params.items()]
    )
    nodes: list[Any] = [sim]
    if rogue is not None:
        nodes.append(rogue(ctx))
    responder = Responder(context=ctx, **(resp or {"rudder": 0.05, "stern": 0.0}))
    nodes.append(responder)
    ex = EventsExecutor(context=ctx)
    for node in nodes:
        ex.add_node(node)
    try:
        spin_until(ex, lambda: sim.state in ("finished", "fault"), 30.0)
        spin_until(ex, lambda: False, 0.2)  # the last status and fin states
    finally:
        ex.shutdown(timeout_sec=0.1)
        for node in reversed(nodes):
            node.destroy_node()
    return sim, responder, responder.last_status()


def _nan_at(stamp: Any) -> JointState:
    return convert.fin_command(FIN_RUDDER, math.nan, stamp)


def test_a_foreign_publisher_cannot_take_a_lockstep_tick(ros_context):
    sim, resp, status = _run(ros_context, lambda ctx: Rogue(_nan_at, context=ctx), end_time=2.0)
    # before: every tick taken by the rogue's NaN (40/40 rejected, the real command discarded)
    assert sim.state == "fault" and sim.exit_code == EXIT_FAULT
    assert status["level"] == 2
    assert "/rogue" in status["message"] and "rudder_source = 'responder'" in status["message"]
    assert int(status["rejected_foreign"]) >= 1
    assert int(status["rejected"]) == 0  # the rogue's NaN never reached the core
    assert all(abs(m.position[0]) < 1e-12 for m in resp.fins)  # no tick steered by it


def test_a_stamp_zero_stream_cannot_take_tick_zero(ros_context):
    def zeros(ctx: object) -> Rogue:
        rogue = Rogue(
            lambda _: convert.fin_command(FIN_RUDDER, 0.2, convert.time_msg(0)), context=ctx
        )
        rogue.create_timer(0.001, lambda: rogue._on_clock(Clock()))
        return rogue

    sim, resp, status = _run(ros_context, zeros, end_time=2.0)
    assert sim.state == "fault" and "/rogue" in status["message"]
    assert not any(abs(m.position[0] - 0.2) < 1e-12 for m in resp.fins)


def test_a_nan_from_the_source_is_rejected_and_held(ros_context):
    sim, resp, status = _run(
        ros_context, None, resp={"rudder": math.nan, "stern": 0.0}, end_time=0.5
    )
    assert sim.state == "finished"
    assert int(status["rejected"]) == 10 and int(status["rejected_foreign"]) == 0
    assert all(m.position[0] == 0.0 for m in resp.fins)


def test_a_empty_source_accepts_any_publisher(ros_context):
    sim, _, status = _run(
        ros_context,
        lambda ctx: Rogue(_nan_at, context=ctx),
        end_time=0.5,
        rudder_source="",
    )
    assert sim.state == "finished" and int(status["rejected_foreign"]) == 0


@pytest.mark.parametrize(("stamp_ns", "kind"), [(0, "stale"), (10**15, "future")])
def test_b_realtime_rejects_stamps_off_sim_time(ros_context, stamp_ns, kind):
    # A source that stamps in another clock (wall time, or none): stamp 0 or 1e6 s. With any
    # publisher accepted (a second node under the source's name would be a fault instead).
    def off_clock(ctx: object) -> Rogue:
        bad = convert.fin_command(FIN_RUDDER, 0.2, convert.time_msg(stamp_ns))
        return Rogue(lambda _: bad, context=ctx)

    age = 4
    sim, resp, status = _run(
        ros_context,
        off_clock,
        time_mode="realtime",
        real_time_factor=5.0,
        end_time=3.0,
        command_max_age=age,
        rudder_source="",
    )
    assert sim.state == "finished"
    steered = sum(1 for m in resp.fins if abs(m.position[0] - 0.2) < 1e-12)
    # before: 60/60 ticks steered by it, nothing counted
    assert steered <= (age + 1 if kind == "stale" else 0)
    assert int(status[kind]) >= len(resp.fins) - age - 1


@pytest.mark.parametrize(
    ("kind", "make"),
    [
        ("empty", lambda s: JointState(header=convert.fin_command(FIN_RUDDER, 0.0, s).header)),
        ("joint", lambda s: convert.fin_command("rudder_typo", 0.2, s)),
        (
            "length",
            lambda s: JointState(
                header=convert.fin_command(FIN_RUDDER, 0.0, s).header,
                name=[FIN_RUDDER],
                position=[0.2, 0.3],
                velocity=[0.0, 0.0],
                effort=[0.0, 0.0],
            ),
        ),
    ],
)
def test_c_malformed_commands_are_counted_by_kind(ros_context, kind, make):
    sim, resp, status = _run(
        ros_context, lambda ctx: Rogue(make, context=ctx), end_time=1.0, rudder_source=""
    )
    assert sim.state == "finished"
    assert int(status[f"malformed_{kind}"]) >= 19  # one per tick (the last may come after)
    assert all(abs(m.position[0] - 0.05) < 1e-12 for m in resp.fins)  # the real command wins


def _blown_up_vehicle(tmp_path: Path) -> Path:
    """A copy of the packaged file with a finite but absurd pitch damping, its bounds widened."""
    from importlib import resources

    text = resources.files("auv_sim_node").joinpath("data", PACKAGED_FILE).read_text()
    data = yaml.safe_load(text)
    data["Mqq"]["value"] = 1e308
    data["Mqq"]["bounds"] = [-1e308, 1e308]  # widened in the file (else the packaged bounds hold)
    path = tmp_path / "vehicle.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_e_nonfinite_state_is_a_fault(ros_context, tmp_path):
    path = _blown_up_vehicle(tmp_path)
    sim, resp, status = _run(ros_context, None, end_time=2.0, vehicle_file=str(path))
    # before: NaN state from tick 1, status OK and "finished", exit 0
    assert sim.state == "fault" and sim.exit_code == EXIT_FAULT
    assert status["level"] == 2
    assert "non-finite state at tick 1" in status["message"]
    assert " q" in status["message"] or ": q" in status["message"] or "q," in status["message"]
    assert all(math.isfinite(v) for m in resp.odom_ned for v in (m.twist.twist.angular.y,))
