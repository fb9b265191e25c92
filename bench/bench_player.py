"""How closely ``auv-play`` keeps the recorded pace, measured at an outside subscriber.

A bag of ``--duration`` s with ``/odom_ned`` at ``--hz`` (BagWriter, the recorder's format) and a
``std_msgs/String`` at irregular 20-70 ms steps (rosbags writer, a second bag) is played by
``auv-play`` in its own process at each ``--rates`` value; a raw subscriber in this process takes
the arrival time of every message. Per message, the pacing error is its arrival minus the first
arrival against its log time minus the first log time over the rate; the table gives the wall time
of the playback against the bag's duration over the rate, and the median, 99th percentile and
largest |error|.

    python bench/bench_player.py [--duration 10] [--hz 100] [--rates 1 2 4]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def _odometry_bag(path: Path, duration: float, hz: float) -> list[int]:
    from auv_bag import BagWriter
    from auv_contract import convert

    step = round(1e9 / hz)
    times = list(range(0, round(duration * 1e9) + 1, step))
    with BagWriter(path) as w:
        w.add_topic("/odom_ned", "nav_msgs/msg/Odometry")
        for t in times:
            w.write("/odom_ned", t, convert.odometry_pair_bytes((0.0,) * 12, t)[0])
    return times


def _measure(bag: Path, topic: str, msg_type: str, rate: float, domain: int) -> np.ndarray:
    """Arrival times [s, monotonic] of every message of ``topic`` played at ``rate`` (a
    best-effort reader: it matches reliable and best-effort offers)."""
    import rclpy
    from rclpy.context import Context
    from rclpy.experimental import EventsExecutor
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from auv_contract.ros.qos import msg_class

    ctx = Context()
    rclpy.init(context=ctx, domain_id=domain)
    node = rclpy.create_node("bench_listener", context=ctx)
    arrivals: list[float] = []
    node.create_subscription(
        msg_class(msg_type), topic, lambda _: arrivals.append(time.monotonic()),
        QoSProfile(depth=10000, reliability=ReliabilityPolicy.BEST_EFFORT), raw=True,
    )  # fmt: skip
    executor = EventsExecutor(context=ctx)
    executor.add_node(node)
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "auv_bag.ros.player_node", str(bag), "--rate", str(rate),
         "--topics", topic, "--wait-for-subscribers", "--no-progress",
         "--disable-keyboard-controls"],
        cwd=ROOT, env=env, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        while proc.poll() is None:
            executor.spin_once(timeout_sec=0.001)
        end = time.monotonic() + 0.5
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.01)
    finally:
        executor.remove_node(node)
        node.destroy_node()
        executor.shutdown(timeout_sec=0.1)
        rclpy.try_shutdown(context=ctx)
    return np.array(arrivals)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--duration", type=float, default=10.0)
    p.add_argument("--hz", type=float, default=100.0)
    p.add_argument("--rates", type=float, nargs="+", default=[1.0, 2.0, 4.0])
    p.add_argument("--domain-id", type=int, default=93)
    args = p.parse_args()
    from foreign_bags import foreign_log_times, write_foreign_bag

    with tempfile.TemporaryDirectory() as tmp:
        odom = Path(tmp) / "odom.mcap"
        n_irregular = 200
        cases = [
            ("/odom_ned", "nav_msgs/msg/Odometry", odom,
             _odometry_bag(odom, args.duration, args.hz), f"{args.hz:g} Hz odometry"),
        ]  # fmt: skip
        trial = Path(tmp) / "trial"
        write_foreign_bag(trial, n=n_irregular)
        cases.append(
            ("/sonar/range", "sensor_msgs/msg/Range", trial, foreign_log_times(n_irregular),
             "irregular 20-70 ms (rosbags)")
        )  # fmt: skip
        print(
            "| messages | rate | n | wall [s] | bag/rate [s] | wall error | median |err| | "
            "p99 |err| | max |err| |"
        )
        print("|---|---|---|---|---|---|---|---|---|")
        for topic, msg_type, bag, times, what in cases:
            log = (np.array(times) - times[0]) * 1e-9
            for rate in args.rates:
                arr = _measure(bag, topic, msg_type, rate, args.domain_id)
                if len(arr) != len(log):
                    print(f"| {what} | {rate:g} | {len(arr)} of {len(log)} received | | | | | | |")
                    continue
                err = (arr - arr[0]) - log / rate
                err -= np.median(err)  # the first arrival is one sample of the latency
                wall, want = arr[-1] - arr[0], log[-1] / rate
                a = np.abs(err) * 1e3
                print(
                    f"| {what} | {rate:g} | {len(arr)} | {wall:.4f} | {want:.4f} | "
                    f"{(wall - want) * 1e3:+.2f} ms | {np.median(a):.3f} ms | "
                    f"{np.percentile(a, 99):.3f} ms | {a.max():.3f} ms |",
                    flush=True,
                )


if __name__ == "__main__":
    main()
