"""Flood benchmark: what a flood of stale fin commands does to a lockstep mission, measured only
while the flood is on.

The spiral-dive graph (``auv_launch/graphs/spiral_dive.yaml``, no recorder) runs a mission of
``--end-time`` s of sim time in each mode of ``--mode`` (process, composed or both), four ways,
side by side in one run:

* ``quiet``: no flood (the observer below only watches);
* ``flood, sources open``: a flooder process publishes stale rudder commands (stamp 0, 0.2 rad)
  at ``--rate`` Hz on the graph's domain, with the graph's own local-only DDS profile, and the
  simulator accepts any publisher (``rudder_source:=''``): the stale commands reach the intake
  (a misbehaving source, or an open configuration): they must change nothing;
* ``flood, default sources``: the same flooder against the default ``rudder_source``: in process
  mode the simulator refuses to run with a publisher it cannot attribute (a fault, exit 3); in
  composed mode the source publishes on the graph's in-process bus, the simulator never
  subscribes on DDS, so the flooder has no reader at all (it is counted in
  ``foreign_publishers_seen``);
* ``flood, source's name``: the flooder takes the heading controller's name: two publishers
  under the source's name, a fault in every mode.

So that every figure is a measurement of a flood, the simulator waits for the flooder: the
flooder (or, quiet, a watcher) opens its odometry subscription (one more ``min_subscribers``)
only after its publisher has matched a reader (or, where there is none to match, after it has
seen the graph's ``sim/status``) and it has sent its first batch. The flooder times the run
itself, from the first odometry message to the final ``sim/status`` (finished or fault), and
counts what it sent in that span. Each row prints that wall time, its ratio to ``quiet``, the
exit code, what was sent (during the run / in all) to how many matched readers, what the
simulator counted (``stale``: read and dropped; ``rejected_foreign``; ``foreign_publishers_seen``)
and its final status message (the launcher's line if the flooder saw none).

    python bench/bench_flood.py [--end-time 60] [--rate 10000] [--mode process|composed|both]
        [--repeat 2]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from auv_launch.domains import allocate_domain
from auv_launch.processes import child_env

GRAPH = Path(__file__).resolve().parents[1] / "auv_launch" / "graphs" / "spiral_dive.yaml"
GRAPH_READERS = 3  # guidance, heading and depth controller (odom_ned)
BATCH = 10  # messages per publish loop turn (the executor is spun after each)


def flood(domain: int, rate: float, name: str) -> None:
    """The flooder (``rate`` > 0) or watcher process: see the module docstring. Prints one JSON
    line and exits once the run has ended."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.serialization import serialize_message

    from auv_contract import convert
    from auv_contract.interface import FIN_RUDDER, ODOM, RUDDER_CMD, SIM_STATUS
    from auv_contract.ros.qos import msg_class, qos_profile

    rclpy.init(domain_id=domain)
    node = rclpy.create_node(name)
    pub = (
        node.create_publisher(msg_class(RUDDER_CMD), RUDDER_CMD.name, qos_profile(RUDDER_CMD))
        if rate > 0
        else None
    )
    seen: dict[str, object] = {"status": {}, "first": None, "end": None, "graph": None}

    def on_status(msg: object) -> None:
        values = {kv.key: kv.value for kv in msg.values}
        seen["status"] = {**values, "message": msg.message}
        seen["graph"] = seen["graph"] or time.monotonic()
        if values.get("state") in ("finished", "fault") and seen["end"] is None:
            seen["end"] = time.monotonic()

    def on_odom(_: object) -> None:
        seen["first"] = seen["first"] or time.monotonic()

    node.create_subscription(
        msg_class(SIM_STATUS), SIM_STATUS.name, on_status, qos_profile(SIM_STATUS)
    )
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    data = serialize_message(convert.fin_command(FIN_RUDDER, 0.2, convert.time_msg(0)))
    sent = during = matched = 0
    subscribed = False
    t0 = time.monotonic()
    print("ready", flush=True)
    while seen["end"] is None and time.monotonic() - t0 < 600.0:
        if pub is not None:
            matched = max(matched, pub.get_subscription_count())
            reachable = matched or (seen["graph"] and time.monotonic() - seen["graph"] > 1.0)
            if reachable:
                for _ in range(BATCH):
                    pub.publish(data)
                sent += BATCH
                if seen["first"] is not None:
                    during += BATCH
        if not subscribed and (pub is None or sent):  # only now may the mission start
            node.create_subscription(msg_class(ODOM), ODOM.name, on_odom, qos_profile(ODOM))
            subscribed = True
        ex.spin_once(timeout_sec=0.0 if pub is not None else 0.001)
        if pub is not None and sent:
            ahead = sent / rate - (time.monotonic() - t0)
            if ahead > 0:
                time.sleep(ahead)
    wall = (seen["end"] - seen["first"]) if seen["first"] and seen["end"] else None
    print(json.dumps({"run_wall": wall, "sent": sent, "sent_during_run": during,
                      "matched": matched, **seen["status"]}), flush=True)  # fmt: skip
    rclpy.try_shutdown()


def mission(domain: int, end_time: float, mode: str, *extra: str) -> tuple[float, int, str]:
    """Run the graph once; ``(launcher wall [s], exit code, sim status message)``."""
    cmd = [
        sys.executable, "-m", "auv_launch", str(GRAPH), "--json", "--domain-id", str(domain),
        "--mode", mode, "--without", "recorder", "-p", f"auv_sim.end_time:={end_time}",
        "-p", f"auv_sim.min_subscribers:={GRAPH_READERS + 1}",
        "-p", "auv_sim.wait_recorder:=false", "-p", "auv_sim.command_timeout:=60.0", *extra,
    ]  # fmt: skip
    t0 = time.monotonic()
    out = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall = time.monotonic() - t0
    line = next((ln for ln in reversed(out.stdout.splitlines()) if ln.startswith("{")), "{}")
    message = str(json.loads(line).get("message", "")).splitlines() or [out.stderr.strip()]
    return wall, out.returncode, message[0][:150]


def _case(
    domain: int, mode: str, args: argparse.Namespace, flooding: int, name: str, extra: tuple
) -> tuple[dict, float, int, str]:
    """One row: the flooder (or watcher) and the mission on ``domain``; ``(the flooder's report,
    launcher wall [s], exit code, launcher message)``."""
    rate = args.rate if flooding else 0.0
    flooder = subprocess.Popen(
        [sys.executable, __file__, "--flooder", str(domain), str(rate), name],
        env=child_env(domain),  # the graph's local-only DDS profile
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    assert flooder.stdout is not None and flooder.stdout.readline() == "ready\n"
    try:
        wall, code, message = mission(domain, args.end_time, mode, *extra)
    finally:
        try:
            out, _ = flooder.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            flooder.terminate()
            out, _ = flooder.communicate(timeout=10)
    report = json.loads(out.strip().splitlines()[-1]) if out.strip() else {}
    return report, wall, code, message


CASES = (
    ("quiet", 0, "watcher", ()),
    ("flood, sources open", 1, "flooder", ("-p", "auv_sim.rudder_source:=''")),
    ("flood, default sources", 1, "flooder", ()),
    ("flood, source's name", 1, "heading_controller", ()),
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--end-time", type=float, default=60.0, help="mission length [s sim time]")
    ap.add_argument("--rate", type=float, default=10_000.0, help="flood rate [msg/s]")
    ap.add_argument("--mode", default="both", choices=("process", "composed", "both"))
    ap.add_argument("--repeat", type=int, default=2, help="repeats; the fastest of each case kept")
    args = ap.parse_args()
    modes = ("process", "composed") if args.mode == "both" else (args.mode,)
    print(f"mission {args.end_time} s of sim time, flood {args.rate:.0f}/s; run = first odometry")
    print("to final status, timed by the flooder; sent = during the run / in all")
    best: dict[tuple[str, str], tuple[dict, float, int, str]] = {}
    for _ in range(args.repeat):  # the cases interleaved; the fastest run of each kept
        for mode in modes:
            for label, flooding, name, extra in CASES:
                with allocate_domain() as lease:  # a free domain, leased like the launcher's
                    row = _case(lease.domain_id, mode, args, flooding, name, extra)
                old = best.get((mode, label))
                if old is None or (row[0].get("run_wall") or 1e9) < (old[0].get("run_wall") or 1e9):
                    best[(mode, label)] = row
    for mode in modes:
        base = None
        for label, flooding, _, _ in CASES:
            report, wall, code, message = best[(mode, label)]
            run = report.get("run_wall")
            base = base or run
            ratio = f"x{run / base:5.2f}" if run and base else "    -"
            timed = f"{run:6.2f} s" if run else "     - "
            counted = " ".join(
                f"{k}={report[k]}"
                for k in ("stale", "rejected_foreign", "foreign_publishers_seen")
                if k in report
            )
            sent = (
                f"sent {report.get('sent_during_run', 0)} / {report.get('sent', 0)} to "
                f"{report.get('matched', 0)} reader(s)"
                if flooding
                else "no flood"
            )
            print(f"{mode:9s} {label:24s} run {timed} {ratio}  exit {code}  ({wall:5.2f} s launch)")
            print(f"{'':34s} {sent}; simulator counted {counted}")
            final = str(report.get("message", "")) or message  # the simulator's own words
            print(f"{'':34s} {final[:150]}")


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "--flooder":
        flood(int(sys.argv[2]), float(sys.argv[3]), sys.argv[4])
    else:
        main()
