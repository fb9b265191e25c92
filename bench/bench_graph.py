"""Wall time of the 300 s spiral-dive mission three ways, side by side in one run.

1. the pure cores in a plain Python loop (``tuner.mission.run_mission``: the limit),
2. the composed graph (all five nodes in one process, one EventsExecutor), with recording,
3. the multi-process graph (one process per node, as in a real stack), with recording,

with the SIFOFLC working cascade set (the default graph's), at 20 Hz control (tick 0.05 s) and
at other tick rates given with ``--rates``. Wall times of the
graphs are measured by the launcher (from the first process start to the last exit, including
start-up and discovery); ticks/s is computed on the run's wall time and, separately, without the
start-up (``--startup`` measures a 0.05 s mission to estimate it).

    python bench/bench_graph.py [--end-time 300] [--rates 20,50] [--repeat 1]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from auv_control_node.paramfile import packaged_param_file
from auv_launch import load_description
from auv_launch.launch import launch
from auv_sim_node.simulator import PhysicsConfig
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


def _graph(mode: str, end_time: float, period: float) -> float:
    overrides = {
        "auv_sim.end_time": end_time,
        "auv_sim.tick_period": period,
        "auv_sim.dt": min(0.01, period),
        "heading_controller.control_period": period,
        "depth_controller.control_period": period,
    }
    with tempfile.TemporaryDirectory() as tmp:
        result = launch(load_description(GRAPH), mode=mode, overrides=overrides, run_dir=tmp)
        if not result.ok:
            raise SystemExit(f"{mode} graph failed: {result.message}")
        return result.wall_time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--end-time", type=float, default=300.0)
    ap.add_argument("--rates", default="20", help="comma-separated tick/control rates [Hz]")
    ap.add_argument("--repeat", type=int, default=1, help="runs per cell; the best is shown")
    args = ap.parse_args()
    print(
        f"300 s spiral dive (end_time {args.end_time} s), SIFOFLC working cascade set, "
        f"best of {args.repeat}"
    )
    print(
        f"{'rate':>6} {'way':>22} {'wall [s]':>9} {'ticks/s':>9} {'x real time':>11}"
        f" {'ticks/s w/o start-up':>21}"
    )
    for hz in (float(r) for r in args.rates.split(",")):
        period = 1.0 / hz
        ticks = round(args.end_time / period)
        startup = {
            m: min(_graph(m, period, period) for _ in range(args.repeat))
            for m in ("composed", "process")
        }
        rows = [
            (
                "plain loop (cores)",
                min(_plain(args.end_time, period) for _ in range(args.repeat)),
                0.0,
            )
        ]
        for mode, label in (("composed", "composed graph + bag"), ("process", "5 processes + bag")):
            wall = min(_graph(mode, args.end_time, period) for _ in range(args.repeat))
            rows.append((label, wall, startup[mode]))
        for label, wall, start in rows:
            net = wall - start
            print(
                f"{hz:6.0f} {label:>22} {wall:9.2f} {ticks / wall:9.0f} "
                f"{args.end_time / wall:11.1f} {ticks / net if net > 0 else float('nan'):21.0f}"
            )


if __name__ == "__main__":
    main()
