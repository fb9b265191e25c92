"""Tuning on equal terms: HPSO of every controller type in the cascade, without and with the
structural aids, seeds 1-5; statistics, rank tests, graph re-runs, the paper's claims.

    python -m auv_studies.tuning                 # everything (about 80 min on one core)
    python -m auv_studies.tuning --tune-only     # the tunings only
    python -m auv_studies.tuning --rerun none    # the tables without re-runs and claims

Run it from the repository root: the default report (``--report``) and the kept parameter files
(``--params-out``) are relative to the current directory.

The bests' parameter files (tuner format) go to ``<out>/params/`` and, as the kept record, to
``--params-out`` (default ``docs/stability_output/study_tuning_params/``).

Resumable: every tuning has its results file under ``<out>/tuning/``; run the same command again
and finished tunings are replayed, an interrupted one continues where it stopped. What each step
does, and why the aid gains are fixed: :mod:`auv_studies.equal_terms`. Run it under
``nice -n 10``: one worker (the evaluations run in this process).
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from datetime import UTC, datetime
from pathlib import Path

from auv_control_node.registry import CONTROLLER_TYPES
from auv_studies.equal_terms.plan import (
    AIDS,
    StudyPlan,
    missing_evaluations,
    run_study,
    time_missions,
)
from auv_studies.equal_terms.render import load_average, render
from tuner.search.tune import Progress

HISTORY = "invocations.jsonl"
"""The work folder's log of invocations that had tunings to run (start, load, estimate)."""


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m auv_studies.tuning",
                                description=__doc__.split("\n\n")[0])  # fmt: skip
    p.add_argument("--out", default="bags/study_tuning", help="work folder (git-ignored)")
    p.add_argument("--report", default="docs/stability_output/study_tuning.txt",
                   help="report file ('' = print only)")  # fmt: skip
    p.add_argument("--types", nargs="+", choices=CONTROLLER_TYPES, default=list(CONTROLLER_TYPES))
    p.add_argument("--aids", nargs="+", choices=AIDS, default=list(AIDS))
    p.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3, 4, 5])
    p.add_argument("--particles", type=int, default=10)
    p.add_argument("--generations", type=int, default=20)
    p.add_argument("--end-time", type=float, default=300.0)
    p.add_argument("--params-out", default="docs/stability_output/study_tuning_params",
                   help="also copy the bests' parameter files here ('' = no copy)")  # fmt: skip
    p.add_argument("--tune-only", action="store_true", help="stop after the tunings")
    p.add_argument("--rerun", choices=("graph", "mission", "none"), default="graph",
                   help="how the bests and the claims' sets are re-run")  # fmt: skip
    return p


class _Clock:
    """Progress: a line per finished generation, with the study's ETA."""

    def __init__(self, missing: int) -> None:
        self.missing, self.fresh, self.t0 = missing, 0, time.monotonic()

    def __call__(self, p: Progress) -> None:
        self.fresh += 1
        if p.evaluations % max(1, p.total // p.generations) and p.evaluations != p.total:
            return
        rate = self.fresh / max(time.monotonic() - self.t0, 1e-9)
        left = (self.missing - self.fresh) / rate / 60.0
        print(f"    generation {p.generation}/{p.generations - 1}: {p.evaluations}/{p.total} "
              f"evaluations, best {p.best_fitness:.4f}; study: {self.fresh}/{self.missing} new "
              f"evaluations, about {left:.0f} min left", flush=True)  # fmt: skip


def _history(path: Path) -> str:
    if not path.exists():
        return ""
    lines = [json.loads(s) for s in path.read_text(encoding="utf-8").splitlines() if s.strip()]
    return "Invocations that ran tunings: " + "; ".join(
        f"{d['started']} (load average {d['load']}, {d['missing']} evaluations to run, "
        f"estimate {d['estimate_min']:.0f} min)"
        for d in lines
    ) + "."  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    t_start, load = time.monotonic(), load_average()
    started = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    plan = StudyPlan(out=Path(args.out), types=tuple(args.types), aids=tuple(args.aids),
                     seeds=tuple(args.seeds), particles=args.particles,
                     generations=args.generations, end_time=args.end_time)  # fmt: skip
    command = " ".join(["python -m auv_studies.tuning", *(sys.argv[1:] if argv is None else argv)])
    missing = missing_evaluations(plan)
    per = time_missions(plan) if missing else 0.0
    estimate = missing * per / 60.0
    print(f"{command}\nstarted {started}, load average {load}\n{len(plan.cases())} tunings x "
          f"{plan.evaluations} evaluations ({plan.particles} particles x {plan.generations} "
          f"generations + the initial swarm), {missing} still to run; one evaluation (timed, mean "
          f"of {len(plan.types)}) {per:.2f} s: estimate {estimate:.0f} min on one core",
          flush=True)  # fmt: skip
    if missing:
        plan.out.mkdir(parents=True, exist_ok=True)
        entry = {"started": started, "load": load, "missing": missing, "estimate_min": estimate}
        with (plan.out / HISTORY).open("a", encoding="utf-8") as f:
            f.write(json.dumps(entry) + "\n")
    engine = None if args.tune_only or args.rerun == "none" else args.rerun
    study = run_study(plan, rerun_engine=engine, progress=_Clock(missing),
                      log=lambda s: print(s, flush=True))  # fmt: skip
    wall = time.monotonic() - t_start
    if args.tune_only:
        print(f"tunings done in {wall / 60.0:.1f} min")
        return 0
    if args.params_out:
        keep = Path(args.params_out)
        keep.mkdir(parents=True, exist_ok=True)
        for path in study.saved.values():
            shutil.copy(path, keep / path.name)
    text = render(study, command=command, started=started, load=load, wall=wall,
                  history=_history(plan.out / HISTORY), kept=args.params_out)  # fmt: skip
    print(text)
    if args.report:
        Path(args.report).write_text(text, encoding="utf-8")
        print(f"wrote {args.report}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
