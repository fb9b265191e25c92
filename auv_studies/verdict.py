"""The verdict when the vehicle is not the model: paper-objective and robust tuning of every
type, judged on held-out scenarios; the robustness of the shipped sets; the robust sets.

    nice -n 10 python -m auv_studies.verdict                       # seeds 1-5, 10 x 20 (full)
    nice -n 10 python -m auv_studies.verdict --seeds 1 2 3 --generations 10   # a reduced run
    python -m auv_studies.verdict --ship                           # also write the robust sets
    python -m auv_studies.verdict --scenario FILE --held-out FILE  # other scenario sets

Run it from the repository root (the report and the shipped files are relative paths).

* **Tunings.** For every controller type and seed, two tuning methods in one search space (the
  cascade, the aids searched with the feed-forward from the speed through the water, the robust
  ranges, the error filters and the gyro rate damping: :func:`tuner.search.space.build_space`
  with ``aids``, ``robust_ranges``, ``filters`` and ``damping``), each
  :func:`tuner.search.tune.tune` on the plain loop (``engine="mission"``, bit-identical to the
  graph) with two workers, both warm-started from the same three sets (:func:`starts`) and both
  refusing, unflown, what the nodes' gain check refuses (``gain_check``): ``paper`` scores each
  particle by the paper's Eq. 12 on the nominal run alone; ``robust`` by the ``tracking``
  objective with the fin constraints (``auv_score/data/objectives.yaml``) in each of the 8
  ``training`` scenarios, aggregated as the mean (:data:`AGGREGATE`). So the two differ in what
  a particle is scored on, nothing else. Each tuning has its results file under
  ``<out>/tuning/`` and resumes.
* **Judged on the held-out set.** Each seed's best is flown in every ``held_out`` scenario
  (:mod:`tuner.search.validate`; other coefficient draws, current directions, noise seeds,
  slower fins, latency) and scored by ``tracking`` with the constraints, the same yardstick for
  both methods; per method and type: median and best of the held-out CVaR, and the counts of
  relay cycles and of runs that violate a constraint (the score is their mean: an infeasible run
  adds 100 / 8); rank tests: Kruskal-Wallis across the
  types per method, two-sided Mann-Whitney U of paper against robust per type
  (:mod:`auv_studies.equal_terms.stats`).
* **The best of each type and method in the recorded graph**, nominally: its score must be the
  plain loop's (printed with the difference).
* **The robustness of the shipped sets** in one table: the working cascade sets, the aided sets
  (``aids_water.yaml``), the equal-terms tuned bests (``docs/stability_output/
  study_tuning_params``) and the robust bests of this study, on the nominal run and on every
  held-out scenario: depth RMS nominally, in the ballast, current, coefficient (the worse draw)
  and noise cases, and how many of the 8 held-out runs are feasible or in a relay cycle.
* **The robust sets** (``--ship``): the robust best of each type (the lowest training score,
  never the held-out one, among the seeds' bests that the controller nodes' runtime gain check,
  :mod:`auv_control_node.safety`, accepts at the cruise: a set a node would refuse to swap to is
  not shipped; and of those, first the ones whose training ballast run meets the ballast check,
  :func:`training_ballast_ok`) written to ``auv_control_node/params/<type>_robust.yaml``, complete
  when loaded after the graph's own controller files; checked: its file alone (loaded after the
  graph's files, no override) reproduces the tuning's training fitness to 1e-9, the graph
  reproduces the plain loop, and on every held-out scenario no fin is at its limit more than 1 %
  of the steady window, no relay cycle, and the +7 N ballast case is within 2x of the nominal
  depth RMS (or 1 mm).

A run with fewer seeds or a smaller budget than seeds 1-5 and 10 x 20 says so in its first lines
(``reduced``): it is never the full study.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from auv_control_node.registry import CONTROLLER_TYPES, display_name
from auv_score.objectives import score_run
from auv_studies.equal_terms.render import load_average
from auv_studies.equal_terms.stats import describe, min_mwu_p, rank_tests
from auv_studies.missions import TUNED_BESTS, param_file
from tuner.mission import MissionSpec, axis_setup_from_files, run_mission
from tuner.scenarios import NOMINAL, Scenario, resolve
from tuner.search.evaluate import (
    EvaluationOptions,
    EvaluationTask,
    evaluate,
    first_refusal,
    training_scenarios,
)
from tuner.search.results import EvaluationRecord, read_results
from tuner.search.tune import TuneResult, fitness_label, tune, write_param_file
from tuner.search.validate import validate

METHODS = ("paper", "robust")
OBJECTIVE = "tracking"
TRAINING, HELD_OUT = "training", "held_out"
AGGREGATE = "mean"
"""How the training scores combine and how the held-out ones are judged (a CVaR of the worst
quarter would be decided by the noise scenarios alone, which no set meets: it saw nothing of the
others in a trial run)."""
FULL = {"seeds": (1, 2, 3, 4, 5), "particles": 10, "generations": 20}
"""The full study: seeds 1-5 at the paper's budget."""
CONTROLLER_NODES = ("heading_controller", "depth_controller")
LIMIT_SHARE = 0.01
"""The shipped sets' check: no fin at its limit more than 1 % of the steady window."""


def evaluation(method: str, end_time: float = 300.0, training: str = TRAINING) -> EvaluationOptions:
    """How ``method`` scores a particle (module docstring); ``training``: the robust method's
    scenarios (a :mod:`tuner.scenarios` reference). Both refuse, unflown, what the nodes' gain
    check would refuse."""
    if method == "paper":
        return EvaluationOptions(engine="mission", end_time=end_time, gain_check=True)
    if method == "robust":
        return EvaluationOptions(engine="mission", end_time=end_time, scenarios=training,
                                 objective=OBJECTIVE, aggregate=AGGREGATE,
                                 gain_check=True)  # fmt: skip
    raise ValueError(f"method {method!r}; expected one of: {', '.join(METHODS)}")


def starts(type_name: str) -> tuple[Path, ...]:
    """The warm starts of both methods' tunings of a type (``tuner/data/starts``): the robust set
    of the search without measurement filters, the quiet set of :mod:`auv_studies.quiet_starts`
    and that set with filters and gyro rate damping (``<type>_damped.yaml``, its rule in the
    file)."""
    folder = Path(str(resources.files("tuner") / "data" / "starts"))
    return tuple(folder / f"{type_name}_{kind}.yaml" for kind in ("unfiltered", "quiet", "damped"))


def judging(end_time: float = 300.0) -> EvaluationOptions:
    """The one yardstick of the held-out runs: tracking with constraints, their mean."""
    return evaluation("robust", end_time)


@dataclass(frozen=True)
class Plan:
    """What the study tunes, with how many workers, and where its files go."""

    out: Path
    types: tuple[str, ...] = CONTROLLER_TYPES
    seeds: tuple[int, ...] = (1, 2, 3, 4, 5)
    particles: int = 10
    generations: int = 20
    workers: int = 2
    end_time: float = 300.0
    training: str = TRAINING
    """The robust method's training scenarios (a :mod:`tuner.scenarios` reference)."""
    held_out: str = HELD_OUT
    """The scenarios every best is judged on."""

    @property
    def full(self) -> bool:
        """Seeds 1-5 at the paper's budget, the 300 s dive (else: a reduced run)."""
        return (tuple(self.seeds) == FULL["seeds"] and self.particles == FULL["particles"]
                and self.generations == FULL["generations"] and self.end_time == 300.0
                and (self.training, self.held_out) == (TRAINING, HELD_OUT))  # fmt: skip

    def results_path(self, method: str, type_name: str, seed: int) -> Path:
        """The results file of one tuning."""
        return self.out / "tuning" / f"{type_name}_{method}_seed{seed}.jsonl"

    def cases(self) -> list[tuple[str, str, int]]:
        """Every (method, type, seed), in the order they are tuned."""
        return [(m, t, s) for m in METHODS for t in self.types for s in self.seeds]


def run_tuning(plan: Plan, method: str, type_name: str, seed: int) -> TuneResult:
    """One tuning (resumed when its results file exists)."""
    path = plan.results_path(method, type_name, seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    return tune(type_name, structure="cascade", seed=seed, workers=plan.workers,
                backend="local" if plan.workers > 1 else "inline", results_path=path,
                resume=path.exists(), end_time=plan.end_time, generations=plan.generations,
                particles=plan.particles,
                evaluation=evaluation(method, plan.end_time, plan.training),
                aids=True, robust_ranges=True, filters=True, damping=True,
                initial=starts(type_name)[: plan.particles])  # fmt: skip


@dataclass(frozen=True)
class Judged:
    """One seed's best and its held-out runs."""

    method: str
    type_name: str
    seed: int
    train: float
    """The tuning's best fitness (its own objective and scenarios)."""
    result: TuneResult
    nominal: EvaluationRecord
    held: EvaluationRecord
    """Every held-out scenario (``summary["scenarios"]``), fitness = their CVaR."""

    @property
    def scenarios(self) -> dict[str, dict[str, Any]]:
        """The held-out runs by scenario name."""
        return self.held.summary.get("scenarios", {})

    @property
    def relays(self) -> int:
        """Held-out runs with a fin in a relay cycle."""
        return sum(1 for e in self.scenarios.values() if e.get("relay"))

    @property
    def infeasible(self) -> int:
        """Held-out runs that violate a constraint."""
        return sum(1 for e in self.scenarios.values() if not e.get("feasible"))


def judge(plan: Plan, method: str, type_name: str, seed: int, result: TuneResult) -> Judged:
    """The held-out runs of one tuning's best (plain loop, the judging yardstick)."""
    folder = plan.out / "held_out" / f"{type_name}_{method}_seed{seed}"
    check = validate(result.space, result.best_position, judging(plan.end_time), folder,
                     held_out=plan.held_out, graph=False)  # fmt: skip
    return Judged(method, type_name, seed, result.best_fitness, result, check.nominal,
                  check.held_out)  # fmt: skip


# -- sets and their robustness ---------------------------------------------------------------------
@dataclass(frozen=True)
class ShippedSet:
    """A parameter-file stack, flown with ``type_name`` active on both controllers."""

    label: str
    type_name: str
    files: tuple[Path, ...]


def shipped_sets(robust: dict[str, Path]) -> list[ShippedSet]:
    """The working, aided, equal-terms tuned and this study's robust sets, per type."""
    out = []
    for t in CONTROLLER_TYPES:
        work = param_file(f"{t}_cascade")
        out.append(ShippedSet(f"{t} working", t, (work,)))
        out.append(ShippedSet(f"{t} aided (water speed)", t, (work, param_file("aids_water"))))
        for aids in ("none", "aids"):
            tuned = TUNED_BESTS / f"{t}_cascade_{aids}_best.yaml"
            if tuned.is_file():
                extra = (param_file("aids"),) if aids == "aids" else ()
                label = f"{t} tuned{' + aids' if aids == 'aids' else ''} (Eq. 12)"
                out.append(ShippedSet(label, t, (work, *extra, tuned)))
        if t in robust:
            graph_files = tuple(param_file(f"{x}_cascade") for x in _graph_order())
            out.append(ShippedSet(f"{t} robust (this study)", t, (*graph_files, robust[t])))
    return out


def _graph_order() -> tuple[str, ...]:
    """The types whose cascade files the default graph loads, in its order."""
    default = resources.files("auv_launch") / "graphs" / "spiral_dive.yaml"
    doc = yaml.safe_load(default.read_text(encoding="utf-8"))
    files = doc["nodes"]["heading_controller"]["param_files"]
    return tuple(Path(f).stem.removesuffix("_cascade") for f in files)


@dataclass(frozen=True)
class SetRun:
    """One set in one scenario: the judging objective's result and the summary figures."""

    scenario: str
    score: float
    feasible: bool
    relay: tuple[str, ...]
    violations: tuple[str, ...]
    eq12: float
    depth_rms: float
    yaw_rms: float
    at_limit: dict[str, float]


def fly(s: ShippedSet, scenario: Scenario, end_time: float = 300.0) -> SetRun:
    """Fly a set in a scenario (plain loop) and score it by the judging objective."""
    from auv_score.summary import summarize

    heading = axis_setup_from_files(*s.files, controller_type=s.type_name)
    depth = axis_setup_from_files(*s.files, controller_type=s.type_name)
    spec = scenario.apply(MissionSpec(heading=heading, depth=depth, end_time=end_time))
    rec = run_mission(spec, shadow=False)
    fin_limit = scenario.physics_config().fin_limit
    if rec.diverged:
        return SetRun(scenario.name, math.inf, False, (), ("diverged",), math.nan, math.nan,
                      math.nan, {})  # fmt: skip
    run = rec.to_run(s.label)
    summary = summarize(run, fin_limit=fin_limit)
    res = score_run(run, OBJECTIVE, summary=summary, fin_limit=fin_limit)
    at_limit = {k: v for k, v in res.constraints.items() if k.endswith("_at_limit")}
    return SetRun(scenario.name, res.value, res.feasible, res.relay, res.violations, res.eq12,
                  summary.rms_depth_error_last200_m, summary.rms_yaw_error_last200_deg,
                  at_limit)  # fmt: skip


def robustness(
    sets: Sequence[ShippedSet], end_time: float = 300.0, held_out: str = HELD_OUT
) -> dict[str, list[SetRun]]:
    """Every set on the nominal run and on each held-out scenario."""
    scenarios = (NOMINAL, *resolve(held_out))
    return {s.label: [fly(s, sc, end_time) for sc in scenarios] for s in sets}


# -- the robust sets -------------------------------------------------------------------------------
def gain_check(files: Sequence[Path], type_name: str) -> str:
    """Why the controller nodes' runtime gain check (:mod:`auv_control_node.safety`) would refuse
    a swap to this stack at the cruise ("" if it would not)."""
    setup = axis_setup_from_files(*files, controller_type=type_name)
    check = first_refusal(setup, setup)
    return "" if check is None else check.reason


def training_ballast_ok(j: Judged) -> bool:
    """Whether a robust best keeps the training ``ballast_thesis`` run within max(2x, 1 mm) of
    its training nominal depth RMS: the ship check's ballast rule on the training scenarios
    (so a set that drifts under the ballast is not shipped; the held-out set decides nothing
    here). True when the training set has no such pair."""
    record = j.result.best_record
    runs = record.summary.get("scenarios", {}) if record is not None else {}
    nominal, ballast = runs.get("nominal", {}), runs.get("ballast_thesis", {})
    key = "rms_depth_error_last200_m"
    if key not in nominal or key not in ballast:
        return True
    return ballast_within_rule(ballast[key], nominal[key])


def ballast_within_rule(ballast: float, nominal: float) -> bool:
    """The ship check's ballast rule: the +7 N ballast run's depth RMS within max(2x, 1 mm) of
    the nominal run's [m]."""
    return bool(ballast <= max(2.0 * nominal, 1e-3))


def tuned_files(j: Judged) -> tuple[Path, ...]:
    """The stack a tuning's best flies: the graph's controller files, then its parameter file."""
    return (*(param_file(f"{x}_cascade") for x in _graph_order()), j.result.params_path)


def robust_file(type_name: str) -> Path:
    """``auv_control_node/params/<type>_robust.yaml`` (relative to the repository root)."""
    return Path("auv_control_node") / "params" / f"{type_name}_robust.yaml"


def ship(plan: Plan, best: Judged, path: Path, nominal_score: float) -> Path:
    """Write the robust best of one type as a complete parameter file (loaded after the graph's
    own controller files and nothing else)."""
    r = best.result
    path.parent.mkdir(parents=True, exist_ok=True)
    label = fitness_label(evaluation("robust", plan.end_time, plan.training))
    write_param_file(path, r.space, r.best_position, seed=best.seed, fitness=r.best_fitness,
                     results=r.results_path, label=label)  # fmt: skip
    budget = f"seeds {', '.join(map(str, plan.seeds))}, {plan.particles} x {plan.generations}"
    note = (
        f"# Robust {display_name(best.type_name)} set (python -m auv_studies.verdict --ship): the\n"
        f"# robust tuning's best of {budget}{'' if plan.full else ' (a reduced run)'}: the lowest\n"
        f"# training score among the seeds' bests the nodes' runtime gain check accepts\n"
        f"# (auv_control_node.safety), first among those whose training ballast run is within\n"
        f"# max(2x, 1 mm) of their training nominal depth RMS; objective {OBJECTIVE} with the\n"
        f"# fin constraints over the 8 training scenarios (tuner/data/scenarios/training.yaml),\n"
        f"# their {AGGREGATE}.\n"
        f"# Search space: cascade, the aids (integral ki, yaw_rate_ff_gain; feed-forward from the\n"
        f"# speed through the water), tuner/data/robust_ranges.yaml, the error filters\n"
        f"# (tuner/data/filter_ranges.yaml) and the gyro rate damping\n"
        f"# (tuner/data/damping_ranges.yaml); the gain check on, warm-started from\n"
        f"# tuner/data/starts/{best.type_name}_unfiltered.yaml, _quiet.yaml and _damped.yaml.\n"
        f"# Load after the graph's own controller files (auv_launch/graphs/spiral_dive.yaml:\n"
        f"# fopid_cascade, ts_flc_cascade, sifoflc_cascade) and nothing else.\n"
        f"# training fitness ({AGGREGATE} over the scenarios): {r.best_fitness!r}\n"
        f"# nominal {OBJECTIVE} score: {nominal_score!r}\n"
    )
    path.write_text(note + path.read_text(encoding="utf-8"), encoding="utf-8")
    return path


def graph_file(plan: Plan, shipped: Path, type_name: str) -> Path:
    """The default graph with ``shipped`` loaded after both controllers' own files."""
    default = resources.files("auv_launch") / "graphs" / "spiral_dive.yaml"
    doc = yaml.safe_load(default.read_text(encoding="utf-8"))
    for node in CONTROLLER_NODES:
        doc["nodes"][node]["param_files"].append(str(shipped.resolve()))
        doc["nodes"][node].setdefault("parameters", {})["controller_type"] = type_name
    path = plan.out / f"graph_{type_name}_robust.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def file_alone(plan: Plan, shipped: Path, type_name: str, options: EvaluationOptions,
               engine: str = "mission") -> EvaluationRecord:  # fmt: skip
    """Evaluate the shipped file with no override (the graph's files, then the file)."""
    graph = graph_file(plan, shipped, type_name)
    opts = dataclasses.replace(options, graph=str(graph), engine=engine, mode="composed")
    folder = plan.out / "shipped" / f"{type_name}_{engine}_{opts.scenarios or 'nominal'}"
    if folder.exists():
        shutil.rmtree(folder)
    task = EvaluationTask(0, 0, (), {}, {"auv_sim.end_time": plan.end_time}, str(folder), opts)
    return evaluate(task)[-1]


@dataclass(frozen=True)
class TuningCost:
    """What one tuning cost, from its results file."""

    minutes: float
    """From the first evaluation's start to the last one's end (the records' time stamps) [min]."""
    flown: int
    """Evaluations flown (every one but the refused)."""
    refused: int
    """Evaluations the gain check refused (not flown)."""


def tuning_cost(path: Path) -> TuningCost:
    """The wall time and the flown / refused evaluations of a results file
    (:func:`tuner.search.results.read_results`)."""
    records = read_results(path).evaluations
    if not records:
        return TuningCost(math.nan, 0, 0)
    stamps = [datetime.fromisoformat(r.time) for r in records]
    span = (max(stamps) - min(stamps)).total_seconds() + records[0].wall_time
    refused = sum(r.status == "refused" for r in records)
    return TuningCost(span / 60.0, len(records) - refused, refused)


# -- formatting ------------------------------------------------------------------------------------
def _f(x: float, fmt: str = ".4g") -> str:
    return format(x, fmt) if isinstance(x, int | float) and math.isfinite(x) else "-"


def _rms(by: dict[str, SetRun], name: str) -> float:
    return by[name].depth_rms if name in by else math.nan


def _md_table(head: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    return ["| " + " | ".join(head) + " |", "|" + "---|" * len(head),
            *("| " + " | ".join(r) + " |" for r in rows)]  # fmt: skip


def render(
    plan: Plan,
    judged: Sequence[Judged],
    graph_checks: dict[tuple[str, str], tuple[float, float]],
    table: dict[str, list[SetRun]],
    shipped: dict[str, dict[str, Any]],
    *,
    command: str,
    started: str,
    load: str,
    wall: float,
    refused: dict[tuple[str, str, int], str] | None = None,
    history: Sequence[dict[str, str]] = (),
) -> str:
    """The report (markdown)."""
    refused = refused or {}
    budget = (f"seeds {', '.join(map(str, plan.seeds))}, {plan.particles} particles x "
              f"{plan.generations} generations ({plan.particles * (plan.generations + 1)} "
              "evaluations per tuning)")  # fmt: skip
    kind = "the full study" if plan.full else (
        "a REDUCED run (the full study is seeds 1-5 at 10 particles x 20 generations): "
        "its statistics have fewer seeds and a smaller budget than the full one")  # fmt: skip
    earlier = [h for h in history if h.get("started") != started]
    resumed = ("; it resumed the tunings of " + ", ".join(
        f"an invocation started {h['started']} (load average {h['load']})" for h in earlier)
        + ", whose wall time is not in the figure") if earlier else ""  # fmt: skip
    lines = [
        f"`{command}`, started {started}, load average {load}, {wall / 60:.0f} min on "
        f"{plan.workers} worker(s){resumed}: {kind}; {budget}.",
        "",
        "Both methods tune the same space (cascade, the aids with the feed-forward from the speed "
        "through the water, the robust ranges, the error filters, the gyro rate damping) on the "
        "plain loop, warm-started from the same three sets (`tuner/data/starts/"
        "<type>_unfiltered.yaml`, `<type>_quiet.yaml`, `<type>_damped.yaml`) and refusing, "
        "unflown, what the nodes' gain check refuses; "
        "`paper` scores Eq. 12 on the "
        "nominal dive, `robust` the `tracking` objective with the fin constraints over the 8 "
        "training scenarios (their mean). Every seed's best is judged on the 8 held-out "
        "scenarios by `tracking` with the constraints (their mean; an infeasible run scores above "
        "100, so each adds 100 / 8): lower is better.",
        "",
    ]
    rows = []
    groups: dict[tuple[str, str], list[Judged]] = {}
    for j in judged:
        groups.setdefault((j.method, j.type_name), []).append(j)
    for (method, t), js in groups.items():
        held = describe([j.held.fitness for j in js])
        nominal_eq12 = describe([j.nominal.summary.get("scenarios", {}).get("nominal", {})
                                 .get("eq12", math.nan) for j in js])  # fmt: skip
        runs = len(js) * 8
        accepted = sum(1 for j in js if not refused.get((method, t, j.seed), ""))
        rows.append([display_name(t), method, _f(held.median), _f(held.min),
                     _f(nominal_eq12.median), f"{sum(j.relays for j in js)} of {runs}",
                     f"{sum(j.infeasible for j in js)} of {runs}",
                     f"{sum(1 for j in js if j.infeasible == 0)} of {len(js)}",
                     f"{accepted} of {len(js)}"])  # fmt: skip
    lines += ["Held-out score of each seed's best (median, best), its nominal Eq. 12 (median), "
              "relay cycles and constraint-violating runs among the held-out runs, seeds "
              "whose best is feasible in all 8, and seeds whose best the controller nodes' "
              "runtime gain check accepts (auv_control_node.safety, at the cruise):",
              ""]  # fmt: skip
    lines += _md_table(["type", "method", "held-out median", "held-out best",
                        "nominal Eq. 12 median", "relay cycles", "infeasible runs",
                        "feasible seeds", "gain check"], rows)  # fmt: skip
    why = [f"{display_name(t)} {m} seed {seed}: {reason}"
           for (m, t, seed), reason in refused.items() if reason]  # fmt: skip
    if why:
        lines += ["", "Refused by the runtime gain check:", "", *(f"* {w}" for w in why)]
    lines += ["", f"Rank tests on the held-out score (two-sided; with n = {len(plan.seeds)} per "
              f"group the smallest Mann-Whitney p is {min_mwu_p(*[len(plan.seeds)] * 2):.4f}):",
              ""]  # fmt: skip
    for method in METHODS:
        tests = rank_tests({display_name(t): [j.held.fitness for j in groups.get((method, t), [])]
                            for t in plan.types})  # fmt: skip
        pairs = "; ".join(f"{p.a} vs {p.b} p {_f(p.p, '.3g')}" for p in tests.pairs)
        lines.append(f"* {method}: Kruskal-Wallis across the types p {_f(tests.p, '.3g')}; {pairs}")
    for t in plan.types:
        pr = rank_tests({m: [j.held.fitness for j in groups.get((m, t), [])] for m in METHODS})
        if pr.pairs:
            p = pr.pairs[0]
            lines.append(f"* {display_name(t)}: paper vs robust, Mann-Whitney U {_f(p.u, '.3g')}, "
                         f"p {_f(p.p, '.3g')}")  # fmt: skip
    lines += _claims(plan, groups)
    lines += _costs(plan)
    lines += ["", "Each type's best of each method (by its training score) nominally in the "
              "recorded graph (composed, bag) against the plain loop, same objective:",
              ""]  # fmt: skip
    for (method, t), (graph, loop) in graph_checks.items():
        lines.append(f"* {display_name(t)} {method}: graph {graph!r}, plain loop {loop!r}, "
                     f"|difference| {abs(graph - loop):.3g}")  # fmt: skip
    lines += ["", "The robustness of the shipped sets (plain loop, 300 s; depth RMS over the last "
              "200 s [m]; mismatch: the worse of the two pure coefficient draws; noise: 5 cm / "
              "1 deg / 0.3 deg / 0.2 deg/s, a 0.05 deg/s gyro bias and one tick of latency; "
              "feasible and relay: of the 8 held-out runs; F: nominal Eq. 12):", ""]  # fmt: skip
    rows = []
    for label, runs in table.items():
        by = {r.scenario: r for r in runs}
        held = [r for r in runs if r.scenario != "nominal"]
        mism = max((by[n].depth_rms for n in ("coefficients_c", "coefficients_d") if n in by),
                   default=math.nan)  # fmt: skip
        noise = by.get("noise_latency")
        rows.append([label, _f(by["nominal"].eq12, ".2f"), _f(by["nominal"].depth_rms, ".3g"),
                     _f(_rms(by, "ballast_thesis"), ".3g"),
                     _f(_rms(by, "current_030_from_135"), ".3g"), _f(mism, ".3g"),
                     _f(_rms(by, "noise_latency"), ".3g"),
                     _f(100 * max(noise.at_limit.values(), default=math.nan) if noise else
                        math.nan, ".1f"),
                     f"{sum(r.feasible for r in held)}/{len(held)}",
                     f"{sum(bool(r.relay) for r in held)}/{len(held)}",
                     _f(float(np.mean([r.score for r in held])), ".2f")])  # fmt: skip
    lines += _md_table(["set", "F", "nominal", "ballast +7 N", "current 0.3", "mismatch",
                        "noise", "noise: fin at limit [%]", "feasible", "relay",
                        "held-out mean score"], rows)  # fmt: skip
    sifo = {k: v for k, v in table.items() if k.startswith("sifoflc")}
    if sifo:
        best = min(sifo, key=lambda k: float(np.mean([r.score for r in sifo[k]
                                                      if r.scenario != "nominal"])))  # fmt: skip
        lines += ["", f"The SIFOFLC set that holds best on the held-out scenarios (lowest mean "
                  f"score): {best}."]  # fmt: skip
    if shipped:
        lines += ["", "The shipped robust sets (`auv_control_node/params/<type>_robust.yaml`: "
                  "of each type the robust best with the lowest training score among those the "
                  "runtime gain check accepts, first among those whose training ballast run is "
                  "within max(2x, 1 mm) of their training nominal depth RMS), each "
                  "checked:", ""]  # fmt: skip
        for t, c in shipped.items():
            lines.append(f"* {display_name(t)}: {c['path']}: the file alone reproduces the "
                         f"training fitness {c['train']!r} as {c['alone']!r} (|difference| "
                         f"{abs(c['alone'] - c['train']):.3g}); recorded graph {c['graph']!r} vs "
                         f"plain loop {c['loop']!r} nominally; held-out: fin at its limit at most "
                         f"{100 * c['max_limit']:.2f} % of the steady window (check <= 1 %: "
                         f"{'yes' if c['limit_ok'] else 'NO'}), relay cycles {c['relays']} (check "
                         f"none: {'yes' if c['relays'] == 0 else 'NO'}), ballast depth RMS "
                         f"{c['ballast']:.3g} m vs nominal {c['nominal']:.3g} m (check <= "
                         f"max(2x, 1 mm): {'yes' if c['ballast_ok'] else 'NO'})")  # fmt: skip
    return "\n".join(lines) + "\n"


def _held_eq12(j: Judged) -> float:
    """The mean Eq. 12 fitness of a best over its held-out runs."""
    vals = [e.get("eq12", math.nan) for e in j.scenarios.values()]
    return float(np.mean(vals)) if vals else math.nan


def _claims(plan: Plan, groups: dict[tuple[str, str], list[Judged]]) -> list[str]:
    """The paper's Sect. 5 claim (the SIFOFLC tunes to the best fitness of the three laws),
    re-asked on the held-out set for each method: by the held-out score and by Eq. 12 there."""
    if "sifoflc" not in plan.types or len(plan.types) < 2:
        return []
    lines = ["", "The paper's Sect. 5 claim, re-asked on the held-out set: \"the SIFOFLC gives the "
             "best fitness of the three laws\" (per method: each type's median over the seeds of "
             "the held-out score, and of the mean held-out Eq. 12; the claim holds when the "
             "SIFOFLC's is the lowest, and the two-sided Mann-Whitney p against each other type "
             "says how sure):", ""]  # fmt: skip
    for method in METHODS:
        for label, value in (("held-out score", lambda j: j.held.fitness),
                             ("held-out Eq. 12", _held_eq12)):  # fmt: skip
            by = {t: [value(j) for j in groups.get((method, t), [])] for t in plan.types}
            med = {t: float(np.median(v)) if v else math.nan for t, v in by.items()}
            best = min(med, key=lambda t: med[t] if math.isfinite(med[t]) else math.inf)
            tests = rank_tests({display_name(t): v for t, v in by.items()})
            sifo = display_name("sifoflc")
            ps = "; ".join(f"vs {p.b if p.a == sifo else p.a} p {_f(p.p, '.3g')}"
                           for p in tests.pairs if sifo in (p.a, p.b))  # fmt: skip
            meds = ", ".join(f"{display_name(t)} {_f(m)}" for t, m in med.items())
            verdict = "holds" if best == "sifoflc" else f"does not hold ({display_name(best)})"
            lines.append(f"* {method}, {label}: {meds}: {verdict}; SIFOFLC {ps}")
    return lines


def _costs(plan: Plan) -> list[str]:
    """The tunings' wall times (from their results files) and what they flew."""
    rows = []
    for method in METHODS:
        n = len(training_scenarios(plan.training)) if method == "robust" else 1
        for t in plan.types:
            costs = [tuning_cost(plan.results_path(method, t, s)) for s in plan.seeds
                     if plan.results_path(method, t, s).is_file()]  # fmt: skip
            if not costs:
                continue
            mins = [c.minutes for c in costs]
            med = _f(float(np.median(mins)), ".3g")
            flown = sum(c.flown for c in costs)
            rows.append([method, display_name(t), str(len(costs)), med, _f(max(mins), ".3g"),
                         str(flown), str(sum(c.refused for c in costs)),
                         str(n * flown)])  # fmt: skip
    if not rows:
        return []
    return ["", "Tuning wall times (each tuning's results file: first evaluation's start to last "
            "one's end, two workers on this shared 2-core machine; the gain check's refusals are "
            "not flown):", "",
            *_md_table(["method", "type", "seeds", "median [min]", "max [min]",
                        "evaluations flown", "refused", "missions flown"], rows)]  # fmt: skip


def _invocations(out: Path, started: str, load: str) -> list[dict[str, str]]:
    """This invocation appended to ``<out>/invocations.jsonl``; every one so far (a study killed
    and resumed runs in several)."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "invocations.jsonl"
    with path.open("a", encoding="utf-8") as f:
        f.write(json.dumps({"started": started, "load": load}) + "\n")
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m auv_studies.verdict",
                                description=__doc__.split("\n\n")[0])  # fmt: skip
    p.add_argument("--out", default="bags/study_verdict", help="work folder (git-ignored)")
    p.add_argument("--report", default="docs/stability_output/study_verdict.txt")
    p.add_argument("--types", nargs="+", choices=CONTROLLER_TYPES, default=list(CONTROLLER_TYPES))
    p.add_argument("--seeds", nargs="+", type=int, default=list(FULL["seeds"]))
    p.add_argument("--particles", type=int, default=FULL["particles"])
    p.add_argument("--generations", type=int, default=FULL["generations"])
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--end-time", type=float, default=300.0)
    p.add_argument(
        "--scenario",
        default=TRAINING,
        metavar="NAME|FILE",
        help="the robust method's training scenarios (default: training)",
    )
    p.add_argument(
        "--held-out",
        default=HELD_OUT,
        metavar="NAME|FILE",
        help="the scenarios every best is judged on (default: held_out)",
    )
    p.add_argument(
        "--ship", action="store_true", help="write auv_control_node/params/*_robust.yaml"
    )
    return p


def main(argv: Sequence[str] | None = None, log: Callable[[str], None] = print) -> int:
    args = _parser().parse_args(argv)
    t0, load = time.monotonic(), load_average()
    started = datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")
    plan = Plan(Path(args.out), tuple(args.types), tuple(args.seeds), args.particles,
                args.generations, args.workers, args.end_time, args.scenario,
                args.held_out)  # fmt: skip
    command = " ".join(["python -m auv_studies.verdict", *(sys.argv[1:] if argv is None else argv)])
    log(f"{command}: {'full' if plan.full else 'REDUCED'} run, {len(plan.cases())} tunings")
    history = _invocations(plan.out, started, load)
    judged = []
    for method, t, seed in plan.cases():
        log(f"  tuning {t} {method} seed {seed}")
        result = run_tuning(plan, method, t, seed)
        judged.append(judge(plan, method, t, seed, result))
        log(f"  -> training {result.best_fitness:.6g}, held-out {judged[-1].held.fitness:.6g}")
    bests: dict[tuple[str, str], Judged] = {}
    for j in judged:
        key = (j.method, j.type_name)
        if key not in bests or (j.train, j.seed) < (bests[key].train, bests[key].seed):
            bests[key] = j
    refused = {(j.method, j.type_name, j.seed): gain_check(tuned_files(j), j.type_name)
               for j in judged}  # fmt: skip
    graph_checks = {}
    for key, b in bests.items():
        log(f"  graph re-run of the best {key}")
        check = validate(b.result.space, b.result.best_position, judging(plan.end_time),
                         plan.out / "graph" / f"{key[1]}_{key[0]}", held_out="nominal")  # fmt: skip
        graph_checks[key] = (check.graph.fitness, check.nominal.fitness)
    robust_paths, shipped = {}, {}
    for t in plan.types:  # by training score among the bests the runtime check accepts
        ok = sorted((j for j in judged if j.method == "robust" and j.type_name == t
                     and not refused[("robust", t, j.seed)]),
                    key=lambda j: (j.train, j.seed))  # fmt: skip
        if not ok:
            continue
        held_ballast = [j for j in ok if training_ballast_ok(j)]
        b = (held_ballast or ok)[0]
        nominal = b.nominal.fitness
        path = robust_file(t) if args.ship else plan.out / "params" / f"{t}_robust.yaml"
        robust_paths[t] = ship(plan, b, path, nominal)
        train = file_alone(plan, path, t, evaluation("robust", plan.end_time, plan.training))
        nom_opts = dataclasses.replace(judging(plan.end_time), scenarios="nominal")
        loop = file_alone(plan, path, t, nom_opts)
        graph = file_alone(plan, path, t, nom_opts, engine="graph")
        held = b.scenarios
        max_limit = max(v for e in held.values() for k, v in e.get("constraints", {}).items()
                        if k.endswith("_at_limit"))  # fmt: skip
        nominal_rms = b.nominal.summary["scenarios"]["nominal"]["rms_depth_error_last200_m"]
        ballast = held.get("ballast_thesis", {}).get("rms_depth_error_last200_m", math.nan)
        shipped[t] = {"path": str(path), "train": b.train, "alone": train.fitness,
                      "graph": graph.fitness, "loop": loop.fitness, "max_limit": max_limit,
                      "limit_ok": max_limit <= LIMIT_SHARE,
                      "relays": sum(1 for e in held.values() if e.get("relay")),
                      "nominal": nominal_rms, "ballast": ballast,
                      "ballast_ok": ballast_within_rule(ballast, nominal_rms)}  # fmt: skip
    log("  the shipped sets on every held-out scenario")
    table = robustness(shipped_sets(robust_paths), plan.end_time, plan.held_out)
    text = render(plan, judged, graph_checks, table, shipped if args.ship else {},
                  command=command, started=started, load=load, wall=time.monotonic() - t0,
                  refused=refused, history=history)  # fmt: skip
    log(text)
    if args.report:
        Path(args.report).parent.mkdir(parents=True, exist_ok=True)
        Path(args.report).write_text(text, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
