"""Flood benchmark: what a flood of stale fin commands does to a lockstep mission.

The spiral-dive graph (``auv_launch/graphs/spiral_dive.yaml``, process mode, no recorder) runs a
mission of ``--end-time`` s of sim time three ways, side by side in one run:

* ``quiet``: no flood;
* ``flood, sources open``: a flooder process publishes stale rudder commands (stamp 0, 0.2 rad)
  at ``--rate`` Hz on the graph's domain, with the graph's own local-only DDS profile (a
  participant without it may not discover a local-only graph at all), and the simulator accepts
  any publisher
  (``rudder_source:=''``), i.e. the stale commands reach the intake (a misbehaving source, or an
  open configuration): they must change nothing and cost little;
* ``flood, default sources``: the same flooder against the default ``rudder_source``: the
  simulator refuses to run with a publisher it cannot attribute (fault, exit 3); with
  ``--mode composed`` the source publishes on the graph's in-process bus, so every DDS publisher
  on the topic is foreign: the simulator never subscribes on DDS, counts the flooder in
  ``foreign_publishers`` and the mission runs as if quiet.

Prints the wall time, the ratio to ``quiet``, the exit code and the simulator's final status line.
Run it with another tree on ``PYTHONPATH`` for a before/after comparison (an older simulator
ignores the source parameter with a warning).

    python bench/bench_flood.py [--end-time 60] [--rate 10000] [--mode process|composed]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from auv_launch.processes import child_env

GRAPH = Path(__file__).resolve().parents[1] / "auv_launch" / "graphs" / "spiral_dive.yaml"


def flood(domain: int, rate: float) -> None:
    """Publish stale rudder commands at ``rate`` Hz until SIGTERM, then print the simulator's last
    ``sim/status`` values as one JSON line (the flooder process)."""
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
    from rclpy.serialization import serialize_message

    from auv_contract import convert
    from auv_contract.interface import FIN_RUDDER, RUDDER_CMD, SIM_STATUS
    from auv_contract.ros.qos import msg_class, qos_profile

    rclpy.init(domain_id=domain)
    node = rclpy.create_node("flooder")
    pub = node.create_publisher(msg_class(RUDDER_CMD), RUDDER_CMD.name, qos_profile(RUDDER_CMD))
    last: dict[str, str] = {}

    def on_status(msg: object) -> None:
        last.clear()
        last.update({kv.key: kv.value for kv in msg.values}, message=msg.message)

    node.create_subscription(
        msg_class(SIM_STATUS), SIM_STATUS.name, on_status, qos_profile(SIM_STATUS)
    )
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    data = serialize_message(convert.fin_command(FIN_RUDDER, 0.2, convert.time_msg(0)))
    batch, sent, t0 = 10, 0, time.monotonic()
    print("flooding", flush=True)  # the caller starts the graph now
    try:
        # the simulator's reader (process mode) or, in a composed graph whose simulator does not
        # read a command topic its source publishes on the bus, the source's publisher
        while pub.get_subscription_count() == 0 and node.count_publishers(RUDDER_CMD.name) < 2:
            ex.spin_once(timeout_sec=0.001)
        t0 = time.monotonic()
        while True:
            for _ in range(batch):
                pub.publish(data)
            sent += batch
            if sent % 1000 == 0:
                ex.spin_once(timeout_sec=0.0)
            ahead = sent / rate - (time.monotonic() - t0)
            if ahead > 0:
                time.sleep(ahead)
    except (KeyboardInterrupt, ExternalShutdownException, RuntimeError):
        pass  # SIGTERM: rclpy shut the context down (publish raises RCLError, a RuntimeError)
    print(json.dumps({"sent": sent, **last}), flush=True)


def mission(domain: int, end_time: float, mode: str, *extra: str) -> tuple[float, int, str]:
    """Run the graph once; ``(wall [s], exit code, sim status message)``."""
    cmd = [
        sys.executable, "-m", "auv_launch", str(GRAPH), "--json", "--domain-id", str(domain),
        "--mode", mode,
        "--without", "recorder", "-p", f"auv_sim.end_time:={end_time}",
        "-p", "auv_sim.min_subscribers:=3", "-p", "auv_sim.wait_recorder:=false",
        "-p", "auv_sim.command_timeout:=60.0", *extra,
    ]  # fmt: skip
    t0 = time.monotonic()
    out = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall = time.monotonic() - t0
    line = next((ln for ln in reversed(out.stdout.splitlines()) if ln.startswith("{")), "{}")
    return wall, out.returncode, str(json.loads(line).get("message", ""))[:140]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--end-time", type=float, default=60.0, help="mission length [s sim time]")
    ap.add_argument("--rate", type=float, default=10_000.0, help="flood rate [msg/s]")
    ap.add_argument("--domain-id", type=int, default=93, help="first of three domains")
    ap.add_argument("--mode", default="process", choices=("process", "composed"))
    args = ap.parse_args()
    where = os.environ.get("PYTHONPATH", "")
    print(
        f"PYTHONPATH={where}  {args.mode} mode, mission {args.end_time} s, flood {args.rate:.0f}/s"
    )
    base = None
    cases = (
        ("quiet", False, ()),
        ("flood, sources open", True, ("-p", "auv_sim.rudder_source:=''")),
        ("flood, default sources", True, ()),
    )
    for case, (label, flooding, extra) in enumerate(cases):
        domain = args.domain_id + case  # a fresh domain per case: no participant of the last one
        flooder = None
        if flooding:
            flooder = subprocess.Popen(
                [sys.executable, __file__, "--flooder", str(domain), str(args.rate)],
                env=child_env(domain),  # the graph's local-only DDS profile: the worst case
                stdout=subprocess.PIPE,
                stderr=subprocess.DEVNULL,
                text=True,
            )
            assert flooder.stdout is not None and flooder.stdout.readline() == "flooding\n"
        try:
            wall, code, message = mission(domain, args.end_time, args.mode, *extra)
        finally:
            counts = ""
            if flooder is not None:
                flooder.terminate()
                out, _ = flooder.communicate(timeout=20)
                status = json.loads(out.strip().splitlines()[-1]) if out.strip() else {}
                keys = (
                    "sent",
                    "tick",
                    "stale",
                    "rejected_foreign",
                    "foreign_publishers",
                    "rejected",
                )
                counts = " ".join(f"{k}={status[k]}" for k in keys if k in status)
        base = base or wall
        print(f"{label:24s} {wall:7.2f} s wall  x{wall / base:5.2f}  exit {code}  {message}")
        if counts:
            print(f"{'':24s} flooder saw: {counts}")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--flooder":
        flood(int(sys.argv[2]), float(sys.argv[3]))
    else:
        main()
