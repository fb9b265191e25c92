"""Tuner throughput: real graph evaluations per minute with 1 and 2 workers, side by side.

Run: ``.venv/bin/python bench/bench_tuner.py [--evaluations N] [--workers 1,2] [--repeat R]
[--end-time 300] [--mode composed]``. Each setting evaluates the same N particles (the seeded
initial swarm of the SIFOFLC search space, Table A1) as full spiral-dive graph runs - launch,
lockstep simulation, recorder bag, :func:`auv_score.bagdata.load_run`, Eq. 12 fitness -
through the local process pool (:class:`tuner.search.backends.LocalBackend`). The pool is started
and warmed up before the clock starts, as in a tuning where it lives for all generations. The
settings are run in turn, R times (interleaved, so that load drifts of a shared machine hit all),
and the best wall time of each is kept; the load average before and after is printed. Printed:
wall time, evaluations per minute, the mean wall time of one evaluation, and the projected time
of the paper's budget (10 particles x 20 generations = 200 evaluations; 210 with the initial
swarm). Fitness values must agree between the settings (lockstep runs are deterministic). Timing
depends on the machine and its load; tests never assert on it."""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time
from pathlib import Path

from tuner.search.backends import LocalBackend
from tuner.search.evaluate import EvaluationOptions, evaluate, make_task
from tuner.search.hpso import Hpso, HpsoOptions
from tuner.search.space import build_space

PAPER_BUDGET = 200


def _run(workers: int, n: int, options: EvaluationOptions, root: Path) -> tuple[float, list]:
    """Wall time [s] and final records of ``n`` evaluations on ``workers`` processes."""
    space = build_space("sifoflc")
    x = Hpso(space.lower, space.upper, HpsoOptions(particles=n), seed=2022).ask()
    tasks = [make_task(0, p, x[p], space, options, root / f"w{workers}") for p in range(n)]
    with LocalBackend(workers) as pool:
        list(pool.run(math.sqrt, [1.0] * workers))  # start and import in every worker
        t0 = time.perf_counter()
        results = dict(pool.run(evaluate, tasks))
        wall = time.perf_counter() - t0
    return wall, [results[p][-1] for p in range(n)]


def main() -> None:
    """Parse the arguments, run each worker setting, print the table."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--evaluations", type=int, default=4, help="evaluations per setting")
    p.add_argument("--workers", default="1,2", help="comma-separated worker counts")
    p.add_argument("--repeat", type=int, default=2, help="rounds; the best wall time counts")
    p.add_argument("--end-time", type=float, default=300.0, help="mission length [s]")
    p.add_argument("--mode", default="composed", choices=("composed", "process"))
    args = p.parse_args()
    options = EvaluationOptions(end_time=args.end_time, mode=args.mode)
    settings = [int(w) for w in args.workers.split(",")]
    print(f"{args.evaluations} graph evaluations per setting, {args.end_time:g} s missions, "
          f"{args.mode} mode, local process pool (spawn)")  # fmt: skip
    print(f"{'workers':>7s} {'wall [s]':>9s} {'eval/min':>9s} {'mean eval [s]':>14s} "
          f"{'200 evals [min]':>16s} {'210 evals [min]':>16s}  statuses")  # fmt: skip
    load_before = os.getloadavg()[0]
    best: dict[int, tuple[float, list]] = {}
    with tempfile.TemporaryDirectory(prefix="bench-tuner-") as tmp:
        for r in range(args.repeat):
            for w in settings:
                wall, recs = _run(w, args.evaluations, options, Path(tmp) / f"r{r}")
                if w not in best or wall < best[w][0]:
                    best[w] = (wall, recs)
    rows, rates = {}, {}
    for w in settings:
        wall, recs = best[w]
        rate = 60.0 * len(recs) / wall
        mean = sum(r.wall_time for r in recs) / len(recs)
        statuses = ",".join(sorted({r.status for r in recs}))
        rows[w], rates[w] = [r.fitness for r in recs], rate
        print(f"{w:7d} {wall:9.1f} {rate:9.2f} {mean:14.2f} {PAPER_BUDGET / rate:16.1f} "
              f"{(PAPER_BUDGET + 10) / rate:16.1f}  {statuses}")  # fmt: skip
    first = rows[settings[0]]
    same = all(v == first for v in rows.values())
    print(f"fitness identical across settings: {same}  ({', '.join(f'{f:.4f}' for f in first)})")
    for w in settings[1:]:
        print(f"speed-up {w} vs {settings[0]} worker(s): {rates[w] / rates[settings[0]]:.2f}x")
    print(f"best of {args.repeat} rounds; 1-min load average {load_before:.2f} before, "
          f"{os.getloadavg()[0]:.2f} after, {os.cpu_count()} CPUs")  # fmt: skip


if __name__ == "__main__":
    main()
