"""Wall time of the 300 s spiral-dive mission three ways, side by side in one run.

1. the pure cores in a plain Python loop (``tuner.mission.run_mission``: the limit),
2. the composed graph (all five nodes in one process, one EventsExecutor), with recording, on its
   in-process bus (``auv_contract.ros.bus``: DDS only for outside subscribers),
3. the same composed graph with every message through DDS (``bus=False``, the reference path),
4. the tuner's process grouping (simulator + recorder | guidance + controllers), with recording,
5. the multi-process graph (one process per node, as in a real stack), with recording,

with the SIFOFLC working cascade set (the default graph's), at 20 Hz control (tick 0.05 s) and
at other tick rates given with ``--rates``. Wall times of the
graphs are measured by the launcher (from the first process start to the last exit, including
start-up and discovery); ticks/s is computed on the run's wall time and, separately, without the
start-up (a one-tick mission of the same way estimates it); the ratio to the plain loop is taken
without start-up. The rounds are interleaved (plain, each way, again), the best of each counts,
and the load average is printed before and after (the machines are shared).

    python bench/bench_graph.py [--end-time 300] [--rates 20,50] [--repeat 3] [--markdown FILE]

``--markdown FILE`` also writes the rows as a markdown table between the markers
``<!-- bench-graph:start -->`` and ``<!-- bench-graph:end -->`` of FILE (``docs/speed.md``), with
the command and the load averages: the page always shows the table of the latest run.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import shlex
import sys
import tempfile
import time
from pathlib import Path

from auv_control_node.paramfile import packaged_param_file
from auv_launch import load_description
from auv_launch.groups import TUNER_GROUPING, TUNER_OVERRIDES
from auv_launch.launch import launch
from auv_sim_node.plant import PhysicsConfig
from tuner.mission import MissionSpec, axis_setup_from_files, run_mission

GRAPH = Path(__file__).resolve().parents[1] / "auv_launch" / "graphs" / "spiral_dive.yaml"


def _plain(end_time: float, period: float) -> float:
    f = packaged_param_file("sifoflc").with_name("sifoflc_cascade.yaml")  # the graph's default
    spec = MissionSpec(
        heading=axis_setup_from_files(f, control_period=period),
        depth=axis_setup_from_files(f, control_period=period),
        physics=PhysicsConfig(dt=min(0.01, period)),
        tick_period=period,
        end_time=end_time,
    )
    t0 = time.perf_counter()
    run_mission(spec)
    return time.perf_counter() - t0


def _graph(way: str, end_time: float, period: float) -> float:
    overrides = {
        "auv_sim.end_time": end_time,
        "auv_sim.tick_period": period,
        "auv_sim.dt": min(0.01, period),
        "heading_controller.control_period": period,
        "depth_controller.control_period": period,
    }
    _, mode, bus, without, groups = WAYS[way]
    if groups:
        overrides.update(TUNER_OVERRIDES)
    if without:
        overrides["auv_sim.wait_recorder"] = False
        overrides["auv_sim.min_subscribers"] = 3
    with tempfile.TemporaryDirectory() as tmp:
        result = launch(
            load_description(GRAPH), mode=mode, overrides=overrides, run_dir=tmp, bus=bus,
            without=without, groups=groups,
        )  # fmt: skip
        if not result.ok:
            raise SystemExit(f"{WAYS[way][0]} graph failed: {result.message}")
        return result.wall_time


WAYS = {
    "bus": ("composed graph + bag (bus)", "composed", True, (), None),
    "bus-norec": ("composed, no recorder (bus)", "composed", True, ("recorder",), None),
    "dds": ("composed graph + bag (DDS)", "composed", False, (), None),
    "grouped": ("2 processes + bag (tuner)", "process", True, (), TUNER_GROUPING),
    "process": ("5 processes + bag", "process", True, (), None),
}
"""Key -> (label, launch mode, in-process bus, nodes left out, process groups). The graph
without its recorder is the probe that isolates what recording costs per tick; ``grouped`` is the
tuner's process-mode grouping (:data:`auv_launch.groups.TUNER_GROUPING`: simulator + recorder |
guidance + both controllers)."""


MARKERS = ("<!-- bench-graph:start -->", "<!-- bench-graph:end -->")
"""The block of a markdown page that ``--markdown`` rewrites."""


def write_markdown(path: Path, rows: list[str], header: str) -> None:
    """Replace the block between :data:`MARKERS` in ``path`` by ``header`` and ``rows``.

    Raises:
        SystemExit: the file lacks the markers.
    """
    text = path.read_text(encoding="utf-8")
    start, end = (re.escape(m) for m in MARKERS)
    table = [
        "| rate | way | wall [s] | ticks/s | x real time | ticks/s w/o start-up | ratio to plain |",
        "|---|---|---|---|---|---|---|",
        *rows,
    ]
    block = "\n".join((MARKERS[0], header, "", *table, MARKERS[1]))
    new, count = re.subn(f"{start}.*?{end}", lambda _: block, text, flags=re.S)
    if count != 1:
        raise SystemExit(f"{path}: needs one {MARKERS[0]} ... {MARKERS[1]} block")
    path.write_text(new, encoding="utf-8")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--end-time", type=float, default=300.0)
    ap.add_argument("--rates", default="20", help="comma-separated tick/control rates [Hz]")
    ap.add_argument("--repeat", type=int, default=3, help="rounds (interleaved); best counts")
    ap.add_argument("--ways", default=",".join(WAYS), help=f"comma-separated, of {list(WAYS)}")
    ap.add_argument("--markdown", type=Path, help="also write the table into this page's block")
    args = ap.parse_args()
    ways = [w for w in WAYS if w in args.ways.split(",")]
    rows: list[str] = []
    load = load_before = os.getloadavg()
    print(
        f"300 s spiral dive (end_time {args.end_time} s), SIFOFLC working cascade set, best of "
        f"{args.repeat} interleaved rounds; 1/5/15-min load average before: "
        f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} CPUs"
    )
    print(
        f"{'rate':>6} {'way':>28} {'wall [s]':>9} {'ticks/s':>9} {'x real time':>11}"
        f" {'ticks/s w/o start-up':>21} {'ratio to plain':>15}"
    )
    for hz in (float(r) for r in args.rates.split(",")):
        period = 1.0 / hz
        ticks = round(args.end_time / period)
        best: dict[str, float] = {}
        startup: dict[str, float] = {}
        for _ in range(args.repeat):  # interleaved: a load drift hits every way
            best["plain"] = min(best.get("plain", math.inf), _plain(args.end_time, period))
            for way in ways:
                best[way] = min(best.get(way, math.inf), _graph(way, args.end_time, period))
                startup[way] = min(startup.get(way, math.inf), _graph(way, period, period))
        plain_net = best["plain"]
        for way, wall in best.items():
            label = WAYS[way][0] if way in WAYS else "plain loop (cores)"
            net = wall - startup.get(way, 0.0)
            rate = ticks / net if net > 0 else float("nan")
            print(
                f"{hz:6.0f} {label:>28} {wall:9.2f} {ticks / wall:9.0f} "
                f"{args.end_time / wall:11.1f} {rate:21.0f} {plain_net / net:14.2f}x"
            )
            rows.append(
                f"| {hz:.0f} Hz | {label} | {wall:.2f} | {ticks / wall:.0f} | "
                f"{args.end_time / wall:.1f} | {rate:.0f} | {plain_net / net:.2f}x |"
            )
    load = os.getloadavg()
    print(f"load average after: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    if args.markdown:
        command = shlex.join(["python", "bench/bench_graph.py", *sys.argv[1:]])
        header = (
            f"`{command}`: {args.end_time:g} s mission, best of {args.repeat} interleaved rounds "
            f"on {os.cpu_count()} CPUs; 1-min load average {load_before[0]:.2f} before, "
            f"{load[0]:.2f} after."
        )
        write_markdown(args.markdown, rows, header)
        print(f"wrote the table into {args.markdown}")


if __name__ == "__main__":
    main()
