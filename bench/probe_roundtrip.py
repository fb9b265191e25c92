"""The floor of a multi-process lockstep graph: one DDS round trip between two rclpy processes.

A lockstep tick whose simulator and controllers live in different processes needs at least one
round trip (odometry out, command back; a recorder in a third process adds its acknowledgement).
This probe measures that round trip alone, with the graph's own machinery and nothing else: two
processes on one ROS domain (the launcher's local-only Fast DDS profile), raw CDR bytes of an
Odometry's size out and of a fin command's size back, each side on an ``EventsExecutor`` spun
with ``spin_once`` as the nodes are (:mod:`auv_contract.ros.spin`), reliable keep-last 10 QoS.
The answering process replies from its subscription callback, as the controllers do. Printed:
round trips per second (the most ticks per second any grouping with one cross-process hop per
tick can reach on this machine) and the median and 99th percentile round-trip time.

    python bench/probe_roundtrip.py [--count 3000] [--domain-id 97]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

PING, PONG = "probe/ping", "probe/pong"
PING_BYTES, PONG_BYTES = 732, 92  # an odom_ned Odometry and a one-fin JointState


def _node(name: str, domain: int):
    import rclpy
    from rclpy.context import Context
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node

    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = Node(name, context=ctx)
    executor = EventsExecutor(context=ctx)
    executor.add_node(node)
    return ctx, node, executor


def answer(domain: int) -> None:
    """The answering process: a pong for every ping, from the callback."""
    from std_msgs.msg import UInt8MultiArray

    ctx, node, executor = _node("probe_answer", domain)
    pub = node.create_publisher(UInt8MultiArray, PONG, 10)
    reply = b"\x00\x01\x00\x00" + bytes(PONG_BYTES - 4)
    node.create_subscription(UInt8MultiArray, PING, lambda _: pub.publish(reply), 10, raw=True)
    print("ready", flush=True)
    try:
        while ctx.ok():
            executor.spin_once(timeout_sec=0.1)
    except KeyboardInterrupt:
        pass


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--count", type=int, default=3000, help="round trips measured")
    ap.add_argument("--domain-id", type=int, default=97)
    args = ap.parse_args()
    from std_msgs.msg import UInt8MultiArray

    from auv_launch.processes import child_env

    env = child_env(args.domain_id, local_only=True)
    os.environ.update(env)  # this process's participant: the same local-only profile
    other = subprocess.Popen(
        [sys.executable, __file__, "--answer", str(args.domain_id)],
        env=env, stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert other.stdout is not None and other.stdout.readline() == "ready\n"
        _ctx, node, executor = _node("probe_ask", args.domain_id)
        got: list[float] = []
        pub = node.create_publisher(UInt8MultiArray, PING, 10)
        node.create_subscription(
            UInt8MultiArray, PONG, lambda _: got.append(time.perf_counter()), 10, raw=True
        )
        ping = b"\x00\x01\x00\x00" + bytes(PING_BYTES - 4)
        while pub.get_subscription_count() == 0 or node.count_publishers(PONG) == 0:
            executor.spin_once(timeout_sec=0.01)
        for _ in range(200):  # warm-up, and the answering side's reader matched both ways
            executor.spin_once(timeout_sec=0.01)
        rtts: list[float] = []
        t_start = time.perf_counter()
        for _ in range(args.count):
            n, sent = len(got), time.perf_counter()
            pub.publish(ping)
            while len(got) == n:
                executor.spin_once(timeout_sec=1.0)
            rtts.append(got[-1] - sent)
        wall = time.perf_counter() - t_start
    finally:
        other.terminate()
        other.wait(timeout=10)
    rtts.sort()
    print(
        f"{args.count} round trips in {wall:.3f} s: {args.count / wall:.0f} round trips/s; "
        f"round trip median {statistics.median(rtts) * 1e6:.0f} us, "
        f"p99 {rtts[int(0.99 * len(rtts))] * 1e6:.0f} us; "
        f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs"
    )


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--answer":
        answer(int(sys.argv[2]))
    else:
        main()
