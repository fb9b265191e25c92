"""Simulator benchmark in one run: physics steps/s of the fast core and of the plain numpy version
(``bench/bench_physics.py``), then lockstep ticks per second of the simulator node answered by a
trivial command responder.

One process, one EventsExecutor, the real SimNode and a responder that answers every odometry
tick with fixed fin commands (raw subscription, pre-built command messages), 20 Hz ticks; and, for
comparison in the same run, the simulator core alone (``VehicleSimulator.advance`` per tick).

    python bench/bench_sim_node.py [--ticks 4000]
"""

from __future__ import annotations

import argparse
import os
import time

import rclpy
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from auv_contract import convert
from auv_contract.interface import FIN_RUDDER, FIN_STERN, ODOM_NED, RUDDER_CMD, STERN_CMD
from auv_contract.ros.qos import msg_class, qos_profile
from auv_sim_node.plant import PhysicsConfig
from auv_sim_node.ros.node import SimNode
from auv_sim_node.simulator import VehicleSimulator
from auv_sim_node.vehicle import load_vehicle


class _Responder(Node):
    def __init__(self, **kw: object) -> None:
        super().__init__("bench_responder", **kw)
        self._r = self.create_publisher(
            msg_class(RUDDER_CMD), RUDDER_CMD.name, qos_profile(RUDDER_CMD)
        )
        self._s = self.create_publisher(
            msg_class(STERN_CMD), STERN_CMD.name, qos_profile(STERN_CMD)
        )
        self._rm = convert.fin_command(FIN_RUDDER, 0.01, convert.time_msg(0))
        self._sm = convert.fin_command(FIN_STERN, 0.0, convert.time_msg(0))
        self.create_subscription(
            msg_class(ODOM_NED), ODOM_NED.name, self._on, qos_profile(ODOM_NED), raw=True
        )

    def _on(self, data: bytes) -> None:
        t_ns = convert.ned_pose_bytes(data)[0]
        self._rm.header.stamp = self._sm.header.stamp = convert.time_msg(t_ns)
        self._r.publish(self._rm)
        self._s.publish(self._sm)


def _node_rate(ticks: int, domain: int) -> float:
    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain)
    try:
        sim = SimNode(
            context=ctx,
            parameter_overrides=[
                Parameter("end_time", value=ticks * 0.05),
                Parameter("rudder_source", value="bench_responder"),
                Parameter("stern_source", value="bench_responder"),
            ],
        )
        resp = _Responder(context=ctx)
        ex = EventsExecutor(context=ctx)
        ex.add_node(sim)
        ex.add_node(resp)
        while sim.state == "discovering":
            ex.spin_once(timeout_sec=0.05)
        t0, k0 = time.perf_counter(), sim._lock.tick
        while sim.state == "running":
            ex.spin_once(timeout_sec=0.1)
        wall = time.perf_counter() - t0
        done = sim._lock.tick - k0
        ex.shutdown(timeout_sec=0.1)
        return done / wall
    finally:
        rclpy.try_shutdown(context=ctx)


def _core_rate(ticks: int) -> float:
    sim = VehicleSimulator(load_vehicle(), PhysicsConfig())
    t0 = time.perf_counter()
    for _ in range(ticks):
        sim.advance(0.05, 0.01, 0.0)
    return ticks / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ticks", type=int, default=4000)
    args = ap.parse_args()
    import bench_physics  # same folder

    bench_physics.main(["--repeat", "3"])
    print()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    domain = 1 + os.getpid() % 100
    node = _node_rate(args.ticks, domain)
    core = _core_rate(args.ticks)
    print(f"lockstep, 20 Hz ticks (5 RK4 steps of 0.01 s each), {args.ticks} ticks")
    print(f"  simulator core alone (advance per tick)      {core:9.0f} ticks/s")
    print(
        f"  SimNode + trivial responder, one process      {node:9.0f} ticks/s"
        f"   ({node * 0.05:.0f}x real time)"
    )
    print(f"  ratio core / node                             {core / node:9.1f}")


if __name__ == "__main__":
    main()
