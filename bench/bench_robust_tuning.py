"""A robust tuning of the paper's budget, timed: 10 particles x 20 generations over 8 scenarios.

Run: ``nice -n 10 .venv/bin/python bench/bench_robust_tuning.py [--workers 2] [--particles 10]
[--generations 20] [--controller sifoflc] [--seed 1] [--graph-check]``. One complete
:func:`tuner.search.tune.tune` with the robust configuration: the cascade, the aids searched,
the robust ranges, the packaged ``training`` scenarios (8), the ``tracking`` objective with the
fin constraints, the CVaR of the worst quarter; 210 evaluations of 8 missions each, 1,680 300 s
missions with the paper's budget, on the local process pool.

Engine: the plain loop :func:`tuner.mission.run_mission` (``engine="mission"``, without the
inactive types' shadow cores), the same cores on the graph's tick order: bit-identical to the
graph (``tests/graph/test_determinism.py`` for the nominal run,
``tests/graph/test_scenario_runs.py`` under every scenario condition at once,
``tests/tuner/test_mission_speed.py`` with and without the shadow cores). With
``--graph-check`` the best is re-run nominally as a recorded composed graph and on the held-out
scenarios after the clock stops (:mod:`tuner.search.validate`), and the graph's score is printed
beside the plain loop's.

Printed: wall time of the tuning, missions per second, mean evaluation time per worker, the
load average before and after (the machine is shared: the figure is the machine's at that
load), and the best. Timing depends on the machine and its load; tests never assert on it.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from tuner.search.evaluate import EvaluationOptions
from tuner.search.tune import tune
from tuner.search.validate import format_validation

SCENARIOS = "training"


def main() -> None:
    """Parse the arguments, run the tuning, print the figures."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--particles", type=int, default=10)
    p.add_argument("--generations", type=int, default=20)
    p.add_argument("--controller", default="sifoflc")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--graph-check", action="store_true", help="re-run the best in the graph")
    p.add_argument("--out", default="", help="results folder (default: a temporary one)")
    args = p.parse_args()
    options = EvaluationOptions(engine="mission", scenarios=SCENARIOS, objective="tracking",
                                aggregate="mean")  # fmt: skip
    evaluations = args.particles * (args.generations + 1)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(args.out or tmp)
        out.mkdir(parents=True, exist_ok=True)
        load0 = os.getloadavg()
        t0 = time.perf_counter()
        result = tune(args.controller, structure="cascade", seed=args.seed, workers=args.workers,
                      generations=args.generations, particles=args.particles, backend="local",
                      results_path=out / "bench_robust.jsonl", evaluation=options, aids=True,
                      robust_ranges=True)  # fmt: skip
        wall = time.perf_counter() - t0
        load1 = os.getloadavg()
        finals = [r for r in result.records if r.final]
        missions = len(finals) * 8
        per_eval = sum(r.wall_time for r in finals) / len(finals)
        print(f"robust tuning: {args.controller}, cascade + aids, robust ranges, scenarios "
              f"{SCENARIOS} (8), objective tracking, mean; {args.particles} particles x "
              f"{args.generations} generations = {evaluations} evaluations, {missions} missions "
              f"of 300 s; engine mission (tuner.mission, bit-identical to the graph); "
              f"{args.workers} worker(s)")  # fmt: skip
        print(f"wall {wall:.1f} s ({wall / 60:.2f} min), {missions / wall:.2f} missions/s, "
              f"{per_eval:.2f} s per evaluation in a worker ({per_eval / 8:.3f} s per mission); "
              f"load average before {load0[0]:.2f} {load0[1]:.2f}, after {load1[0]:.2f} "
              f"{load1[1]:.2f} (1, 5 min) on {os.cpu_count()} cores")  # fmt: skip
        print(f"best fitness {result.best_fitness:.6g}; statuses: "
              f"{sorted({r.status for r in finals})}")  # fmt: skip
        if args.graph_check:
            from tuner.search.validate import validate

            check = validate(result.space, result.best_position, options, out / "check")
            print(format_validation(check))


if __name__ == "__main__":
    main()
