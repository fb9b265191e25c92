"""A domain has one clock: a second simulator that finds ``/clock`` published refuses to start.

Two simulators in one domain (namespaces ``/remus1`` and ``/remus2``, as a team tries to fly two
vehicles) used to publish two absolute ``/clock`` streams, and every ``use_sim_time`` node saw
time jump back and forth. The first one runs (real time, no commands waited for); the second,
started while it runs, faults before its first tick with a message that says what to do, and
the first goes on.
"""

from __future__ import annotations

import pytest
from graph_helpers import spin_until
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from auv_contract.interface import SIM_STATUS
from auv_contract.ros.qos import msg_class, qos_profile
from auv_sim_node.ros.node import SimNode

pytestmark = pytest.mark.graph


def _sim(ctx: object, namespace: str, **values: object) -> SimNode:
    params = {"wait_rudder": False, "wait_stern": False, "min_subscribers": 0, **values}
    return SimNode(
        context=ctx,
        namespace=namespace,
        parameter_overrides=[Parameter(k, value=v) for k, v in params.items()],
    )


def test_a_second_simulator_in_the_domain_refuses_to_publish_a_second_clock(ros_context):
    first = _sim(ros_context, "/remus1", time_mode="realtime", real_time_factor=1.0)
    watcher = Node("watcher", context=ros_context)
    status: list = []
    watcher.create_subscription(
        msg_class(SIM_STATUS), "/remus2/sim/status", status.append, qos_profile(SIM_STATUS)
    )
    ex = EventsExecutor(context=ros_context)
    ex.add_node(first)
    ex.add_node(watcher)
    second = None
    try:
        assert spin_until(ex, lambda: first.state == "running", 15.0)
        second = _sim(ros_context, "/remus2")
        ex.add_node(second)
        assert spin_until(ex, lambda: second.state == "fault", 15.0), second.state
        tick = first._lock.tick
        spin_until(ex, lambda: False, 0.3)
        assert first.state == "running" and first._lock.tick > tick  # the first clock goes on
        assert second._lock.tick == 0 and second.exit_code == 3
        assert spin_until(ex, lambda: any(m.message.startswith("another") for m in status), 5.0)
    finally:
        ex.shutdown(timeout_sec=0.1)
        for node in (second, watcher, first):
            if node is not None:
                node.destroy_node()
    (refusal,) = {m.message for m in status if m.message.startswith("another")}
    assert refusal.startswith("another node publishes /clock in this domain (/remus1/auv_sim)")
    assert "own ROS_DOMAIN_ID" in refusal and "publish_clock:=false" in refusal
