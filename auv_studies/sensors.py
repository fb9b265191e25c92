"""Sensors that lie: the working cascade sets, with and without the aids, on noisy, late odometry.

Part 1: each controller type's working cascade set (``params/<type>_cascade.yaml``) alone and
with the structural aids (``params/aids.yaml`` after it), each a 300 s spiral in the plain loop
(``tuner.mission.run_mission``: identical to the graph, sensors included) under: exact odometry;
depth noise 0.01 / 0.03 / 0.05 m; heading noise 0.1 / 0.5 / 1.0 deg; latency 1 and 2 ticks
(50 / 100 ms at 20 Hz); the middle depth and heading noise together, alone and with each
latency. Noisy conditions are flown with sensor seeds 1, 2, 3 (means over the seeds, +- half
their range); latency alone is deterministic (one run). Figures from the true state over the last
200 s (:mod:`auv_studies.sensor_runs`): depth and yaw RMS error, mean |fin rate|, fin reversals per
second, Eq. 12 fitness, divergences.

Part 2: the paper's HPSO (``tuner.search.tune``, 10 particles x 20 generations, seed 1, mission
engine) on the cascade structure of each ``--tune`` type, once on exact odometry and once under
the middle noise (0.03 m depth + 0.5 deg heading, sensor seed 1: the tuning graph's simulator
gets ``sensors.*`` parameters, which the mission engine applies), then both tuned sets and the
hand-set working set evaluated on exact odometry and under the middle and the high noise
(0.05 m + 1.0 deg) with fresh sensor seeds 101, 102, 103.

    python -m auv_studies.sensors [--tune sifoflc fopid ts_flc] \
        [--output docs/stability_output/study_sensors.txt]
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as dt
import os
import shlex
import sys
import tempfile
import time
from importlib import resources
from pathlib import Path

import yaml

from auv_contract.yamlfile import read_yaml
from auv_control_node.registry import CONTROLLER_TYPES
from auv_studies import missions as cl
from auv_studies import sensor_runs as st
from tuner.search import EvaluationOptions, tune

SEEDS = (1, 2, 3)
EVAL_SEEDS = (101, 102, 103)
MID = (0.03, 0.5)
HIGH = (0.05, 1.0)
GRAPH = Path(str(resources.files("auv_launch") / "graphs" / "spiral_dive.yaml"))


class Tee:
    """Print to stdout and keep the text."""

    def __init__(self) -> None:
        self.lines: list[str] = []

    def __call__(self, text: str = "") -> None:
        print(text, flush=True)
        self.lines.append(text)


def noisy_graph(folder: Path, depth: float, heading_deg: float, seed: int) -> Path:
    """The spiral-dive graph with the simulator's sensor noise set (pkg:// paths stay valid)."""
    desc = read_yaml(GRAPH)
    cfg = dataclasses.replace(st.noise(depth, heading_deg), seed=seed)
    params = desc["nodes"]["auv_sim"].setdefault("parameters", {})
    for key, value in st.sensor_overrides(cfg).items():
        params[key.partition(".")[2]] = value
    path = folder / f"spiral_dive_noise_{depth:g}m_{heading_deg:g}deg.yaml"
    path.write_text(yaml.safe_dump(desc, sort_keys=False), encoding="utf-8")
    return path


def tuned_set(type_name: str, best: Path, label: str) -> cl.ControllerSet:
    """A tuned set on the graph's controller files (every type's working set, sifoflc last)."""
    files = tuple(cl.param_file(f"{t}_cascade") for t in ("fopid", "ts_flc", "sifoflc"))
    return cl.ControllerSet(label, type_name, "cascade", (*files, best))


def part_tuning(out: Tee, types: list[str], work: Path, end_time: float) -> None:
    mid_graph = noisy_graph(work, *MID, seed=1)
    out(f"== Part 2: HPSO tuning (10 x 20, seed 1, mission engine, cascade), exact vs "
        f"{MID[0]:g} m + {MID[1]:g} deg noise (sensor seed 1) ==")  # fmt: skip
    conditions = [
        st.Condition("exact", None),
        st.Condition(f"{MID[0]:g} m + {MID[1]:g} deg", st.noise(*MID)),
        st.Condition(f"{HIGH[0]:g} m + {HIGH[1]:g} deg", st.noise(*HIGH)),
    ]
    for t in types:
        sets = [cl.working_set(t)]
        for label, graph in (("exact", ""), ("noisy", str(mid_graph))):
            t0 = time.monotonic()
            res = tune(
                t,
                structure="cascade",
                seed=1,
                particles=10,
                generations=20,
                backend="inline",
                results_path=work / f"{t}_{label}.jsonl",
                end_time=end_time,
                evaluation=EvaluationOptions(engine="mission", graph=graph),
            )
            wall = time.monotonic() - t0
            out(f"-- {t} tuned on {label} odometry: best fitness {res.best_fitness:.4f} "
                f"(scored {'with' if graph else 'without'} noise), {wall:.0f} s --")  # fmt: skip
            for name, value in res.best_params.items():
                out(f"   {name} = {value:.6g}")
            sets.append(tuned_set(t, res.params_path, f"tuned-{label} {t}"))
        runs = st.run_conditions(sets, conditions, EVAL_SEEDS, end_time=end_time)
        out()
        out(st.format_table(st.aggregate(runs), spread=True))
        out()


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        prog="python -m auv_studies.sensors", description=__doc__.splitlines()[0]
    )
    parser.add_argument("--end-time", type=float, default=300.0, help="mission length [s]")
    parser.add_argument("--types", nargs="+", default=list(CONTROLLER_TYPES),
                        choices=CONTROLLER_TYPES, help="types of part 1")  # fmt: skip
    parser.add_argument("--tune", nargs="*", default=["sifoflc"], choices=CONTROLLER_TYPES,
                        help="types to tune in part 2 (none: skip it)")  # fmt: skip
    parser.add_argument("--skip-part1", action="store_true", help="only the tuning")
    parser.add_argument("--part1-sets", choices=("working", "tuned"), default="working",
                        help="part 1: the working cascade sets, or the tuned bests of "
                        "python -m auv_studies.tuning (docs/stability_output/study_tuning_params/"
                        " under the current directory), "
                        "each without / with the aids")  # fmt: skip
    parser.add_argument("--output", type=Path, help="also write the tables to this file")
    parser.add_argument("--work-dir", type=Path, help="tuning folders (default: a temp dir)")
    args = parser.parse_args(argv)

    out, t0 = Tee(), time.monotonic()
    out("Sensors that lie: the spiral dive on measured odometry, scored on the truth")
    given = sys.argv[1:] if argv is None else argv
    out(f"command: python -m auv_studies.sensors {shlex.join(given)}".rstrip())
    out(f"date: {dt.datetime.now(dt.UTC).isoformat(timespec='seconds')}; load average at "
        f"start: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")  # fmt: skip
    out(
        "figures: true state, last 200 s of a 300 s spiral at 20 Hz; rate = mean |fin rate|, "
        "rev/s = fin sign reversals per second; F = Eq. 12 fitness; runs = seeds flown (1 if "
        "deterministic), div = diverged; means over the seeds, +- half their range"
    )
    out()
    if not args.skip_part1:
        if args.part1_sets == "tuned":
            sets = [cl.tuned_best_set(t, a) for t in args.types for a in ("none", "aids")]
        else:
            sets = [s for t in args.types for s in (cl.working_set(t), cl.aided_set(t))]
        conds = st.study_conditions()
        out(f"== Part 1: {args.part1_sets} cascade sets, without / with aids (aids.yaml), seeds "
            f"{', '.join(map(str, SEEDS))} ==")  # fmt: skip
        runs = st.run_conditions(sets, conds, SEEDS, end_time=args.end_time)
        out(st.format_table(st.aggregate(runs), spread=True))
        out()
    if args.tune:
        with tempfile.TemporaryDirectory(prefix="study_sensors-") as tmp:
            work = args.work_dir or Path(tmp)
            work.mkdir(parents=True, exist_ok=True)
            part_tuning(out, args.tune, work, args.end_time)
    out(f"wall time: {time.monotonic() - t0:.0f} s; load average at the end: "
        f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")  # fmt: skip
    if args.output:
        args.output.write_text("\n".join(out.lines) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
