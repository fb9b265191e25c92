"""The floor of a multi-process lockstep graph: DDS round trips between two rclpy processes.

A lockstep tick whose simulator and controllers live in different processes needs at least one
round trip (odometry out, commands back). This probe measures those round trips alone, with the
graph's own machinery and nothing else: two processes on one ROS domain, raw CDR bytes of an
Odometry's size out and ``--answers`` messages of a fin command's size back (1: one hop each
way; 2: the tuner's grouping, whose controllers process sends the rudder and the stern-plane
command on two topics, guidance's look-ahead reference going out after them), each side on an
``EventsExecutor`` spun with ``spin_once`` as the nodes are (:mod:`auv_contract.ros.spin`),
reliable keep-last 10 QoS. The answering process replies from its subscription callback, as the
controllers do. ``--transport`` picks the Fast DDS transports of both processes: ``local`` (the
launcher's local-only profile, shared memory + UDPv4 on loopback), ``shm`` (shared memory only)
or ``udp`` (UDPv4 on loopback only); ``--transport all`` interleaves the three, ``--repeat``
times. Printed per run: round trips per second (the most ticks per second a grouping with that
hop pattern can reach on this machine, before any work per tick), the median and 99th percentile
round-trip time, and the median time of one ``publish`` call of the odometry-sized message.

    python bench/probe_roundtrip.py [--count 3000] [--answers 1] [--transport local|shm|udp|all]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PING, PONG = "probe/ping", "probe/pong"
PING_BYTES, PONG_BYTES = 732, 92  # an odom_ned Odometry and a one-fin JointState
TRANSPORTS = ("local", "shm", "udp")
_PROFILE = """<?xml version="1.0" encoding="UTF-8"?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>probe</transport_id>
      <type>{kind}</type>{whitelist}
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="probe" is_default_profile="true">
    <rtps>
      <userTransports><transport_id>probe</transport_id></userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
"""
_LOOPBACK = "\n      <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>"


def _profile(transport: str, folder: Path) -> Path | None:
    """A Fast DDS profile file with one transport (``None``: the launcher's own profile)."""
    if transport == "local":
        return None
    path = folder / f"{transport}.xml"
    kind, whitelist = ("SHM", "") if transport == "shm" else ("UDPv4", _LOOPBACK)
    path.write_text(_PROFILE.format(kind=kind, whitelist=whitelist))
    return path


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


def answer(domain: int, answers: int) -> None:
    """The answering process: ``answers`` pongs (one per topic) for every ping, from the
    callback."""
    from std_msgs.msg import UInt8MultiArray

    ctx, node, executor = _node("probe_answer", domain)
    pubs = [node.create_publisher(UInt8MultiArray, f"{PONG}{i}", 10) for i in range(answers)]
    reply = b"\x00\x01\x00\x00" + bytes(PONG_BYTES - 4)

    def on_ping(_: bytes) -> None:
        for pub in pubs:
            pub.publish(reply)

    node.create_subscription(UInt8MultiArray, PING, on_ping, 10, raw=True)
    print("ready", flush=True)
    try:
        while ctx.ok():
            executor.spin_once(timeout_sec=0.1)
    except KeyboardInterrupt:
        pass


def measure(domain: int, count: int, answers: int, transport: str, folder: Path) -> str:
    """One probe run in a fresh answering process; the printed line."""
    from auv_launch.processes import child_env

    env = child_env(domain, local_only=True)
    profile = _profile(transport, folder)
    if profile is not None:
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = env["FASTDDS_DEFAULT_PROFILES_FILE"] = str(profile)
    os.environ.update(env)  # read by Fast DDS when this process's first participant is made
    other = subprocess.Popen(
        [sys.executable, __file__, "--answer", str(domain), str(answers)],
        env=env, stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    from std_msgs.msg import UInt8MultiArray

    try:
        assert other.stdout is not None and other.stdout.readline() == "ready\n"
        ctx, node, executor = _node("probe_ask", domain)
        got = [0]

        def on_pong(_: bytes) -> None:
            got[0] += 1

        pub = node.create_publisher(UInt8MultiArray, PING, 10)
        for i in range(answers):
            node.create_subscription(UInt8MultiArray, f"{PONG}{i}", on_pong, 10, raw=True)
        ping = b"\x00\x01\x00\x00" + bytes(PING_BYTES - 4)
        while pub.get_subscription_count() == 0 or any(
            node.count_publishers(f"{PONG}{i}") == 0 for i in range(answers)
        ):
            executor.spin_once(timeout_sec=0.01)
        for _ in range(200):  # warm-up, and the answering side's readers matched both ways
            executor.spin_once(timeout_sec=0.01)
        rtts: list[float] = []
        publish: list[float] = []
        t_start = time.perf_counter()
        for _ in range(count):
            got[0], sent = 0, time.perf_counter()
            pub.publish(ping)
            publish.append(time.perf_counter() - sent)
            while got[0] < answers:
                executor.spin_once(timeout_sec=1.0)
            rtts.append(time.perf_counter() - sent)
        wall = time.perf_counter() - t_start
        node.destroy_node()
        ctx.try_shutdown()
    finally:
        other.terminate()
        other.wait(timeout=10)
    rtts.sort()
    return (
        f"{transport:5s} 1 out, {answers} back: {count} round trips in {wall:.3f} s: "
        f"{count / wall:.0f} round trips/s; round trip median {statistics.median(rtts) * 1e6:.0f}"
        f" us, p99 {rtts[int(0.99 * len(rtts))] * 1e6:.0f} us; publish median "
        f"{statistics.median(publish) * 1e6:.0f} us; load average {os.getloadavg()[0]:.2f} on "
        f"{os.cpu_count()} CPUs"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--count", type=int, default=3000, help="round trips measured per run")
    ap.add_argument("--answers", type=int, default=1, help="messages back per round trip")
    ap.add_argument("--transport", default="local", choices=(*TRANSPORTS, "all"))
    ap.add_argument("--repeat", type=int, default=1, help="runs of each transport (interleaved)")
    ap.add_argument("--domain-id", type=int, default=97)
    args = ap.parse_args()
    transports = TRANSPORTS if args.transport == "all" else (args.transport,)
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            for transport in transports:  # each run in a fresh process: Fast DDS reads the
                cmd = [sys.executable, __file__, "--one", str(args.domain_id), str(args.count),
                       str(args.answers), transport, tmp]  # fmt: skip
                subprocess.run(cmd, check=True)  # profile once, at its first participant


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--answer":
        answer(int(sys.argv[2]), int(sys.argv[3]))
    elif len(sys.argv) == 7 and sys.argv[1] == "--one":
        domain, count, answers = (int(a) for a in sys.argv[2:5])
        print(measure(domain, count, answers, sys.argv[5], Path(sys.argv[6])), flush=True)
    else:
        main()
