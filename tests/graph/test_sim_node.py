"""The simulator node with real rclpy and DDS: lockstep, frames, faults, bad input, shutdown."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from graph_helpers import (
    RESPONDER_SOURCES,
    Responder,
    finite,
    odom_state,
    spin_until,
    wait_for_line,
)
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter

from auv_contract.frames import euler_from_quat, state_to_enu
from auv_sim_node.ros.node import EXIT_FAULT, SimNode

pytestmark = pytest.mark.graph


def _sim(ctx: object, **params: object) -> SimNode:
    params = {**RESPONDER_SOURCES, **params}
    overrides = [Parameter(k, value=v) for k, v in params.items()]
    return SimNode(context=ctx, parameter_overrides=overrides)


def _run(ctx: object, responder_kw: dict, timeout: float = 20.0, **params: object):
    sim = _sim(ctx, **params)
    resp = Responder(context=ctx, **responder_kw)
    ex = EventsExecutor(context=ctx)
    ex.add_node(sim)
    ex.add_node(resp)
    spin_until(ex, lambda: sim.state in ("finished", "fault"), timeout)
    spin_until(ex, lambda: False, 0.1)  # drain the last messages
    ex.shutdown(timeout_sec=0.1)
    for node in (resp, sim):  # gone from the graph: a next run in this domain sees no twin
        node.destroy_node()
    return sim, resp


def test_commands_in_odometry_out_frames_consistent(ros_context):
    sim, resp = _run(ros_context, {"rudder": 0.05, "stern": 0.02}, end_time=2.0, initial="cruise")
    assert sim.state == "finished"
    assert len(resp.odom_ned) == 41  # ticks 0 .. 40 at 20 Hz
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in resp.odom_ned]
    assert stamps == [k * 50_000_000 for k in range(41)]
    assert {m.header.frame_id for m in resp.odom_ned} == {"odom_ned"}
    assert {m.child_frame_id for m in resp.odom_ned} == {"base_link_fsd"}
    enu = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec: m for m in resp.odom_enu}
    for ned in resp.odom_ned:
        s = odom_state(ned)
        assert finite(s)
        phi, theta, psi = euler_from_quat(s[3:7])
        state = (*s[0:3], phi, theta, psi, *s[7:13])
        pos, quat, twist = state_to_enu(state)
        e = odom_state(enu[ned.header.stamp.sec * 10**9 + ned.header.stamp.nanosec])
        assert e[0:3] == pytest.approx(pos, abs=1e-12)
        assert e[3:7] == pytest.approx(quat, abs=1e-12)
        assert e[7:13] == pytest.approx(twist, abs=1e-12)
        assert (
            enu[ned.header.stamp.sec * 10**9 + ned.header.stamp.nanosec].header.frame_id == "odom"
        )
    # moving forward at about cruise speed; positive rudder turns to port (yaw decreases in NED)
    last = odom_state(resp.odom_ned[-1])
    assert 1.3 < last[7] < 1.7
    assert euler_from_quat(last[3:7])[2] < 0.0
    # the applied fins are the commands (within the limit)
    assert [tuple(m.position) for m in resp.fins][-1] == pytest.approx((0.05, 0.02))


def test_frame_prefix_and_covariance(ros_context):
    sim, resp = _run(ros_context, {}, end_time=0.2, frame_prefix="remus1/", odom_variance=2.5e-7)
    assert sim.state == "finished"
    frames = {(m.header.frame_id, m.child_frame_id) for m in resp.odom_ned + resp.odom_enu}
    assert frames == {
        ("remus1/odom_ned", "remus1/base_link_fsd"),
        ("remus1/odom", "remus1/base_link"),
    }
    for m in resp.odom_ned + resp.odom_enu:
        for cov in (m.pose.covariance, m.twist.covariance):
            matrix = [list(cov[6 * i : 6 * i + 6]) for i in range(6)]
            assert matrix == [[2.5e-7 if i == j else 0.0 for j in range(6)] for i in range(6)]


def test_two_lockstep_runs_identical(ros_domain):
    import rclpy
    from rclpy.context import Context

    runs = []
    for _ in range(2):
        ctx = Context()
        rclpy.init(context=ctx, domain_id=ros_domain)
        try:
            _, resp = _run(ctx, {"rudder": -0.1, "stern": 0.05}, end_time=3.0, initial="cruise")
            runs.append([odom_state(m) for m in resp.odom_ned])
        finally:
            rclpy.try_shutdown(context=ctx)
    assert len(runs[0]) == 61
    assert runs[0] == runs[1]


def test_missing_command_faults_with_status(ros_context):
    sim, resp = _run(
        ros_context,
        {"rudder": 0.0, "stern": None},
        command_timeout=0.3,
        discovery_timeout=0.5,
        wait_stern=True,
        end_time=5.0,
    )
    assert sim.state == "fault"
    assert sim.exit_code == EXIT_FAULT
    status = resp.last_status()
    assert status["level"] == 2
    assert "stern" in status["message"]


def test_a_mid_run_timeout_names_the_source_and_centres_the_fins_in_fins_state(ros_context):
    sim = _sim(ros_context, command_timeout=0.3, end_time=10.0)
    resp = Responder(context=ros_context, rudder=0.05, stern=0.02)
    ex = EventsExecutor(context=ros_context)
    for node in (sim, resp):
        ex.add_node(node)
    spin_until(ex, lambda: len(resp.odom_ned) >= 10, 20.0)
    resp.stern = None  # the depth controller goes silent
    spin_until(ex, lambda: sim.state == "fault", 20.0)
    spin_until(ex, lambda: False, 0.1)
    ex.shutdown(timeout_sec=0.1)
    assert sim.state == "fault" and sim.exit_code == EXIT_FAULT
    message = resp.last_status()["message"]
    assert "no stern command from responder for tick" in message  # the node, not just the input
    last = resp.fins[-1]
    assert tuple(last.position) == (0.0, 0.0)  # "fins centred", on the topic too
    fault_tick = last.header.stamp.sec * 10**9 + last.header.stamp.nanosec
    assert fault_tick == sim._lock.t_ns  # stamped at the tick that faulted
    assert tuple(resp.fins[-2].position) == pytest.approx((0.05, 0.02))


def test_nan_rejected_and_out_of_range_saturated(ros_context):
    sim, resp = _run(ros_context, {"rudder": math.nan, "stern": 1.0}, end_time=0.5)
    assert sim.state == "finished"
    assert sim._fleet.rejected == 10
    assert sim._fleet.saturated == 10
    last = tuple(resp.fins[-1].position)
    assert last[0] == 0.0  # NaN rejected: previous (centred) command held
    assert last[1] == pytest.approx(math.radians(13.8))  # saturated at the limit
    assert finite(odom_state(resp.odom_ned[-1]))


def _spin_both(executors: tuple[EventsExecutor, ...], cond: object, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not cond():
        for ex in executors:
            ex.spin_once(timeout_sec=0.005)
    return bool(cond())


@pytest.mark.parametrize("queue", [1000, 10])
def test_a_burst_of_stale_commands_cannot_push_the_real_one_out_of_the_queue(ros_context, queue):
    """A flood on a command topic the simulator reads (sources open) lands in its command queue
    between two reads: the source's command behind it is still read (``command_queue``). With the
    publishers' depth (10) the real command is pushed out: the tick waits for ``resend_after``."""
    from rclpy.node import Node

    from auv_contract import convert
    from auv_contract.interface import FIN_RUDDER, RUDDER_CMD
    from auv_contract.ros.qos import msg_class, qos_profile

    sim = _sim(
        ros_context, rudder_source="", command_queue=queue, resend_after=60.0,
        command_timeout=60.0, end_time=10.0,
    )  # fmt: skip
    resp = Responder(context=ros_context, rudder=0.05, stern=0.02)
    flooder = Node("flooder", context=ros_context)
    pub = flooder.create_publisher(msg_class(RUDDER_CMD), RUDDER_CMD.name, qos_profile(RUDDER_CMD))
    ex_sim, ex_resp = EventsExecutor(context=ros_context), EventsExecutor(context=ros_context)
    ex_sim.add_node(sim)
    ex_resp.add_node(resp)
    try:
        assert _spin_both((ex_sim, ex_resp), lambda: len(resp.odom_ned) >= 5, 20.0)
        spin_until(ex_resp, lambda: False, 0.3)  # the sim is not read: the latest tick answered
        ticks, stale = len(resp.odom_ned), sim._lock.stale
        stale_cmd = convert.fin_command(FIN_RUDDER, 0.2, convert.time_msg(0))
        for _ in range(50):  # behind the real command, before the simulator reads its queue
            pub.publish(stale_cmd)
        time.sleep(0.5)  # delivered into the simulator's queue (nobody spins it)
        advanced = _spin_both((ex_sim, ex_resp), lambda: len(resp.odom_ned) > ticks, 3.0)
        _spin_both((ex_sim, ex_resp), lambda: sim._lock.stale - stale >= 50, 2.0)
    finally:
        ex_sim.shutdown(timeout_sec=0.1)
        ex_resp.shutdown(timeout_sec=0.1)
        flooder.destroy_node()
    if queue == 10:
        assert not advanced and sim._lock.stale - stale == 10  # the old depth: pushed out
        return
    assert advanced, "the real rudder command was pushed out of the simulator's queue"
    assert sim._lock.stale - stale == 50  # every flood message read, counted and dropped
    assert resp.fins[-1].position[0] == pytest.approx(0.05)  # the flood steered nothing


def test_invalid_runtime_parameter_refused_with_reason(ros_context):
    sim = _sim(ros_context)
    result = sim.set_parameters([Parameter("real_time_factor", value=-2.0)])[0]
    assert not result.successful
    assert "real_time_factor" in result.reason
    assert sim.get_parameter("real_time_factor").value == 1.0
    ok = sim.set_parameters([Parameter("real_time_factor", value=4)])[0]
    assert ok.successful
    sim.destroy_node()


def _node_process(*ros_args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "auv_sim_node", "--ros-args", *ros_args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=os.environ.copy(),
    )


def test_unreadable_vehicle_file_is_a_clear_error(ros_domain, tmp_path: Path):
    proc = _node_process("-p", f"vehicle_file:={tmp_path / 'missing.yaml'}")
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 2
    assert "error:" in err and "missing.yaml" in err
    assert "Traceback" not in err


def test_out_of_range_parameter_at_start_is_a_clear_error(ros_domain):
    proc = _node_process("-p", "tick_period:=5.0")
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 2
    assert "tick_period" in err and "Traceback" not in err


def test_malformed_parameter_file_is_a_clear_error(ros_domain, tmp_path: Path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    tick_period: [1, 2\n")
    proc = _node_process("--params-file", str(bad))
    _, err = proc.communicate(timeout=30)
    assert proc.returncode != 0
    assert "error" in err.lower()
    assert "Traceback" not in err


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_ends_node_cleanly_within_1s(ros_domain, sig):
    proc = _node_process("-p", "discovery_timeout:=60.0")
    assert wait_for_line(proc, "waiting for", timeout=20.0)  # the node is up and spinning
    assert proc.poll() is None
    t0 = time.monotonic()
    proc.send_signal(sig)
    proc.wait(timeout=5)
    assert time.monotonic() - t0 < 1.0
    assert proc.returncode == 0
