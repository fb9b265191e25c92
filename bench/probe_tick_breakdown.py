"""Where a graph tick's wall time goes: timed wrappers around the nodes' callbacks.

``--mode composed`` runs the spiral-dive graph (300 s, 20 Hz, with the recorder) in one process
with wall-clock wrappers (``time.perf_counter_ns``) around the callbacks and the physics core,
and prints each one's inclusive time per tick [us]. Inclusive: the recorder is called inside
every publisher's ``publish`` on the bus, so its time is also part of its publishers' lines.

``--mode grouped`` runs the tuner's process grouping (simulator + recorder | guidance +
controllers) with the same wrappers loaded into both group processes (a ``sitecustomize`` on
their ``PYTHONPATH``), each writing time-stamped begin/end events; both processes read one
monotonic clock, so the events of one tick line up across them. Printed: the median of each step
of the tick's critical path - the odometry's DDS write in the simulator's process, the hop to
the controllers' process, each controller up to and through its command's DDS write, the hop
back, the simulator's work up to its next odometry - and the tick period (median, mean).

The wrappers cost about 0.3 us a call; the totals are a little above an unwrapped run's.

    python bench/probe_tick_breakdown.py [--mode composed|grouped] [--end-time 300]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import textwrap
from collections import Counter
from pathlib import Path

GRAPH = Path(__file__).resolve().parents[1] / "auv_launch" / "graphs" / "spiral_dive.yaml"

# (module, class, method, label); a label with {0} names the first argument (a topic or fin)
WRAPPED = (
    ("auv_sim_node.simulator", "VehicleSimulator", "advance", "physics (VehicleSimulator.advance)"),
    ("auv_sim_node.ros.node", "SimNode", "_integrate", "simulator step (_integrate)"),
    ("auv_sim_node.ros.node", "SimNode", "_on_cmd", "simulator command intake (with the step)"),
    ("auv_sim_node.ros.node", "SimNode", "_on_ack", "simulator ack intake"),
    ("auv_control_node.ros.node", "ControllerNode", "_on_odom", "controllers on odometry"),
    ("auv_control_node.ros.node", "ControllerNode", "_on_ref", "controllers on reference"),
    ("guidance_node.ros.node", "GuidanceNode", "_on_tick", "guidance on odometry"),
    ("auv_bag.ros.recorder_node", "RecorderNode", "_on_message", "recorder, every message"),
    ("auv_bag.ros.recorder_node", "RecorderNode", "_ack", "recorder ack"),
    ("auv_control_node.axis", "AxisController", "step", "controllers' laws (AxisController.step)"),
    ("auv_contract.ros.bus", "Outlet", "publish", "outlet publish (with the bus's work)"),
)

_TRACER = """
import atexit, importlib, os, sys, time

if "auv_launch.ros.group" in " ".join(getattr(sys, "orig_argv", sys.argv)):
    _events, _now = [], time.perf_counter_ns

    def _wrap(cls, name, label):
        orig = getattr(cls, name)

        def wrapper(self, *args, **kwargs):
            tag = label(self, args)
            _events.append((_now(), "b", tag))
            try:
                return orig(self, *args, **kwargs)
            finally:
                _events.append((_now(), "e", tag))

        setattr(cls, name, wrapper)

    import rclpy.publisher
    import auv_contract.ros.bus as bus
    import auv_sim_node.ros.node as sim

    _wrap(rclpy.publisher.Publisher, "publish", lambda s, a: "write " + s.topic_name)
    _wrap(bus.LocalBus, "_from_dds", lambda s, a: "take " + a[0])
    _wrap(sim.SimNode, "_step_lockstep", lambda s, a: "step")

    def _dump():
        with open(os.path.join(os.environ["TICK_TRACE_DIR"], f"{os.getpid()}.txt"), "w") as f:
            f.writelines(f"{t} {k} {tag}\\n" for t, k, tag in _events)

    atexit.register(_dump)
"""


def _overrides(end_time: float) -> dict[str, object]:
    return {"auv_sim.end_time": end_time}


def composed(end_time: float) -> None:
    """In-process wrappers; inclusive time per tick of each callback."""
    import functools
    import importlib
    import time

    from auv_launch import load_description
    from auv_launch.launch import launch

    total: Counter[str] = Counter()
    calls: Counter[str] = Counter()
    clock = time.perf_counter_ns
    for module, cls_name, method, label in WRAPPED:
        cls = getattr(importlib.import_module(module), cls_name)
        orig = getattr(cls, method)

        @functools.wraps(orig)
        def wrapper(*args, _orig=orig, _label=label, **kwargs):
            t0 = clock()
            try:
                return _orig(*args, **kwargs)
            finally:
                total[_label] += clock() - t0
                calls[_label] += 1

        setattr(cls, method, wrapper)
    with tempfile.TemporaryDirectory() as tmp:
        result = launch(
            load_description(GRAPH), mode="composed", bus=True, run_dir=tmp,
            overrides=_overrides(end_time),
        )  # fmt: skip
    if not result.ok:
        raise SystemExit(f"graph failed: {result.message}")
    ticks = round(end_time / 0.05)
    print(f"composed graph, {ticks} ticks, wall {result.wall_time:.2f} s (with start-up); "
          f"load average {os.getloadavg()[0]:.2f}")  # fmt: skip
    print(f"{'callback (inclusive)':38s} {'us/tick':>8s} {'calls/tick':>11s} {'us/call':>8s}")
    for _, _, _, label in WRAPPED:
        if calls[label]:
            print(
                f"{label:38s} {total[label] / ticks / 1e3:8.1f} {calls[label] / ticks:11.2f} "
                f"{total[label] / calls[label] / 1e3:8.2f}"
            )


def _load(path: Path) -> dict[str, list[int]]:
    events: dict[str, list[int]] = {}
    for line in path.read_text().splitlines():
        t, kind, tag = line.split(" ", 2)
        events.setdefault(f"{kind} {tag}", []).append(int(t))
    return events


def grouped(end_time: float) -> None:
    """Traced group processes; the medians of the tick's critical path."""
    from auv_launch import load_description
    from auv_launch.groups import TUNER_GROUPING, TUNER_OVERRIDES
    from auv_launch.launch import launch

    with tempfile.TemporaryDirectory() as tmp:
        tracer, trace = Path(tmp) / "tracer", Path(tmp) / "trace"
        tracer.mkdir()
        trace.mkdir()
        (tracer / "sitecustomize.py").write_text(textwrap.dedent(_TRACER))
        os.environ["PYTHONPATH"] = os.pathsep.join(
            p for p in (str(tracer), os.environ.get("PYTHONPATH", "")) if p
        )
        os.environ["TICK_TRACE_DIR"] = str(trace)
        result = launch(
            load_description(GRAPH), mode="process", run_dir=tmp, groups=TUNER_GROUPING,
            overrides={**TUNER_OVERRIDES, **_overrides(end_time)},
        )  # fmt: skip
        if not result.ok:
            raise SystemExit(f"graph failed: {result.message}")
        runs = [_load(p) for p in sorted(trace.glob("*.txt"))]
    sim = next(r for r in runs if "b step" in r)
    ctl = next(r for r in runs if "b take /odom_ned" in r)
    odom = sim["b write /odom_ned"]
    n = min(len(odom), len(ctl["b take /odom_ned"]), len(sim["b step"])) - 1
    skip = min(100, n // 10)  # start-up ticks

    def median(a: list[int], b: list[int], shift: int = 0) -> float:
        return statistics.median((b[i + shift] - a[i]) / 1e3 for i in range(skip, n - 1))

    steps = (
        ("odometry DDS write (simulator process)", odom, sim["e write /odom_ned"], 0),
        ("hop to the controllers' process", sim["e write /odom_ned"], ctl["b take /odom_ned"], 0),
        ("heading controller up to its write", ctl["b take /odom_ned"],
         ctl["b write /fins/rudder_cmd"], 0),
        ("rudder command DDS write", ctl["b write /fins/rudder_cmd"],
         ctl["e write /fins/rudder_cmd"], 0),
        ("depth controller up to its write", ctl["e write /fins/rudder_cmd"],
         ctl["b write /fins/stern_cmd"], 0),
        ("stern command DDS write", ctl["b write /fins/stern_cmd"],
         ctl["e write /fins/stern_cmd"], 0),
        ("hop back (stern written -> taken)", ctl["e write /fins/stern_cmd"],
         sim["b take /fins/stern_cmd"], 0),
        ("simulator: stern taken -> step", sim["b take /fins/stern_cmd"], sim["b step"], 0),
        ("simulator: step -> next odometry write", sim["b step"], odom, 1),
    )  # fmt: skip
    period = [(odom[i + 1] - odom[i]) / 1e3 for i in range(skip, n - 1)]
    print(f"2 processes (tuner grouping), {n + 1} ticks, wall {result.wall_time:.2f} s (with "
          f"start-up); load average {os.getloadavg()[0]:.2f}")  # fmt: skip
    print(f"{'critical path step':42s} {'median us':>10s}")
    for label, a, b, shift in steps:
        print(f"{label:42s} {median(a, b, shift):10.1f}")
    print(
        f"{'tick period (odometry to odometry)':42s} {statistics.median(period):10.1f}  "
        f"(mean {statistics.fmean(period):.1f}: {1e6 / statistics.fmean(period):.0f} ticks/s)"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mode", default="composed", choices=("composed", "grouped"))
    ap.add_argument("--end-time", type=float, default=300.0, help="mission length [s sim time]")
    args = ap.parse_args()
    (composed if args.mode == "composed" else grouped)(args.end_time)


if __name__ == "__main__":
    sys.exit(main())
