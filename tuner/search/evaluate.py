"""One evaluation of one particle: run the mission with its parameters and score it (Eq. 12).

Engines (``EvaluationOptions.engine``):

* ``graph`` (the tuner's): :func:`auv_launch.launch` of the spiral-dive graph (composed mode by
  default, process mode as an option) with the particle's overrides, in its own ROS domain and
  run folder; the recorded bag is read with :func:`auv_score.bagdata.load_run` and scored
  with :func:`auv_score.summary.summarize`. rclpy is imported by the launcher only when a
  graph runs, never by this module.
* ``mission``: the same mission in :func:`tuner.mission.run_mission` (plain loop, no ROS, no
  bag; about 1 s per 300 s mission) with the controller settings the graph description gives its
  ``heading_controller`` and ``depth_controller`` (parameter files, inline parameters, then the
  overrides) and the simulator's ``sensors.*`` options (the same sources) - for fast tests of the
  search, not for tuning results.

Scenarios and objectives (a robust tuning, beyond the paper): with ``scenarios`` (a
:mod:`tuner.scenarios` reference, e.g. ``training``) the particle is flown in each scenario of
the set (graph: one graph per scenario, its simulator overridden, bags of all but the first
deleted once scored; mission: :meth:`~tuner.scenarios.Scenario.apply`), each run is scored by
``objective`` (:mod:`auv_score.objectives`; default ``eq12``, the paper's) and the fitness is the
``aggregate`` of the scores (:mod:`tuner.search.robust`). A scenario that diverges scores the
``penalty``; the evaluation fails if every scenario does. The record's ``metrics`` are the Eq. 12
metrics of the first scenario, its ``summary`` that run's figures plus ``scenarios``: every
scenario's score, feasibility, violated constraints, relay cycles and headline figures. Without
scenarios and with ``eq12`` an evaluation is exactly the paper's (one nominal run, its Eq. 12).

Failures never stop the search. A run that does not give a fitness gets ``penalty`` (default
1000): the Eq. 12 fitness of any finished 300 s run is bounded by about 60 (settling times
<= 300 s, oscillation counts <= the 6000 ticks, ITAE <= max error x T^2/2), so a penalised point
can never look better than a flown one. Statuses: ``ok``; ``diverged`` (non-finite state, or
|z_ref - z| > ``max_depth_error`` anywhere); ``timeout`` (the wall-clock limit passed); ``failed``
(a node died or faulted, the bag is missing or short or has gaps - ticks the recorder lost, see
:attr:`auv_score.bagdata.RunData.gaps` -, the bag's verdict is not ``finished`` or is missing -
:attr:`auv_score.bagdata.RunData.verdict` -, scoring raised, any other exception);
``interrupted`` (the graph was stopped by a signal: the search stops, the point is re-run on
resume); ``refused`` (``gain_check``: the controller nodes would refuse the set,
:func:`auv_control_node.safety.check_law` at the cruise, so it is not flown: its fitness is
``penalty / 2`` plus :func:`~auv_control_node.safety.refusal_grade` times ``penalty / 10``,
above every flown run and graded towards acceptance). ``timeout`` and ``failed`` are retried
``retries`` times (default once); a divergence is a deterministic property of the parameters
and is not retried. Every attempt is returned; :func:`tuner.search.tune.tune` stores each one
and logs the failures (logger ``tuner.search``).
An attempt runs in a fresh folder ``<run_dir>/a<attempt>`` (left-overs of a killed run are
removed first, so a resumed evaluation never trips over an old bag).
"""

from __future__ import annotations

import dataclasses
import functools
import importlib.resources
import math
import shutil
import time
import traceback
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from auv_contract.paramspec import check_ranges, param
from auv_score import ScoringOptions
from auv_score.bagdata import RunData
from tuner.scenarios import NOMINAL, Scenario, resolve, scenario_run_overrides
from tuner.search.results import EvaluationRecord
from tuner.search.robust import AGGREGATES, aggregate

if TYPE_CHECKING:
    from auv_control_node.safety import LoopCheck
    from tuner.mission import AxisSetup
    from tuner.search.space import SearchSpace

ENGINES = ("graph", "mission")
RETRIED = ("failed", "timeout")


@dataclass(frozen=True, kw_only=True)
class EvaluationOptions:
    """How a particle is evaluated (all fields but ``timeout`` go into the results header)."""

    end_time: float = param(300.0, "Mission length (auv_sim.end_time)", unit="s", lo=0.05, hi=1e5)
    engine: str = param("graph", "graph: ROS graph + bag | mission: plain loop", choices=ENGINES)
    mode: str = param(
        "composed",
        "Graph mode: composed | process (the default graph then runs in the two processes of "
        "auv_launch.groups.TUNER_GROUPING)",
        choices=("composed", "process"),
    )
    graph: str = param("", "Graph description file; empty = auv_launch/graphs/spiral_dive.yaml")
    bag_name: str = param("spiral_dive.mcap", "Bag file the recorder writes in the run folder")
    timeout: float = param(
        0.0, "Wall-clock limit per run; 0 = 60 s + end_time", unit="s", lo=0.0, hi=1e6
    )
    retries: int = param(1, "Re-runs of a failed or timed-out evaluation", lo=0, hi=10)
    penalty: float = param(1000.0, "Fitness of a run without a score", lo=0.0, hi=1e12)
    max_depth_error: float = param(
        50.0, "A run with |z_ref - z| above this has diverged", unit="m", lo=0.0, hi=1e6
    )
    scenarios: str = param(
        "", "Training scenarios (a tuner.scenarios reference); empty = the nominal run only"
    )
    objective: str = param(
        "eq12", "Objective of each run (auv_score/data/objectives.yaml); eq12 = the paper's"
    )
    aggregate: str = param(
        "mean", "How the scenarios' scores combine: worst | mean | cvar", choices=AGGREGATES
    )
    cvar_fraction: float = param(
        0.25, "cvar: the mean of the worst ceil(fraction n) scores", lo=0.01, hi=1.0
    )
    gain_check: bool = param(
        False,
        "Refuse a particle the controller nodes' runtime gain check (auv_control_node.safety) "
        "would refuse, before any run: status refused, fitness penalty / 2 + its grade",
    )
    scoring: ScoringOptions = field(default_factory=ScoringOptions)

    def __post_init__(self) -> None:
        check_ranges(self)

    @property
    def wall_limit(self) -> float:
        """The effective wall-clock limit of one run [s]."""
        return self.timeout or 60.0 + self.end_time

    @property
    def paper(self) -> bool:
        """The paper's evaluation: the nominal run scored by Eq. 12 alone."""
        return not self.scenarios and self.objective == "eq12"


ROBUST_FIELDS = ("scenarios", "objective", "aggregate", "cvar_fraction", "gain_check")
"""The fields beyond the paper's evaluation; a results header leaves them out while they are at
their defaults, so files written before them still resume."""


@functools.cache
def training_scenarios(ref: str) -> tuple[Scenario, ...]:
    """The scenarios of a reference (``""``: the nominal run), resolved once per process."""
    return resolve(ref) if ref else (NOMINAL,)


@dataclass(frozen=True)
class EvaluationTask:
    """What a worker needs to evaluate one particle (picklable plain data)."""

    generation: int
    particle: int
    position: tuple[float, ...]
    params: dict[str, float]
    """Tuned values by override key."""
    overrides: dict[str, Any]
    """All graph overrides (fixed ones, tuned values; ``auv_sim.end_time`` is added here)."""
    run_dir: str
    """Folder of this particle's runs; attempt n runs in ``<run_dir>/a<n>``."""
    options: EvaluationOptions


def _check_run(run: RunData, options: EvaluationOptions) -> tuple[str, str]:
    """(status, message) of a run before scoring: ``ok``, ``diverged`` or ``failed``."""
    bad = ~np.all(np.isfinite(run.state), axis=1)
    if bad.any():
        return "diverged", f"non-finite state from t = {run.t[np.argmax(bad)]:.3f} s"
    err = np.abs(run.depth_ref - run.state[:, 2])
    if float(err.max()) > options.max_depth_error:
        k = int(np.argmax(err > options.max_depth_error))
        return "diverged", (
            f"|depth error| {err[k]:.1f} m > {options.max_depth_error} m at t = {run.t[k]:.2f} s"
        )
    if run.t[-1] < options.end_time - 1e-6 or run.truncated:
        return "failed", f"record ends at t = {run.t[-1]:.3f} s, before {options.end_time} s"
    if run.gaps:
        return "failed", "bag has gaps: " + "; ".join(str(g) for g in run.gaps)
    return "ok", ""


def _run_graph(
    task: EvaluationTask, run_dir: Path, scenario: Scenario = NOMINAL
) -> tuple[str, str, RunData | None, str | None]:
    from auv_launch import GraphStatus, launch
    from auv_launch.groups import TUNER_GROUPING, TUNER_OVERRIDES
    from auv_score.bagdata import load_run

    opts = task.options
    if run_dir.exists():  # a run of this attempt cut short earlier (killed, then resumed)
        shutil.rmtree(run_dir)
    grouped = opts.mode == "process" and not opts.graph  # the default graph: two processes
    flown = {} if scenario.nominal else scenario_run_overrides(scenario, run_dir / "vehicle")
    result = launch(
        graph_path(opts),
        mode=opts.mode,
        overrides={**(TUNER_OVERRIDES if grouped else {}), **task.overrides, **flown},
        run_dir=run_dir,
        timeout=opts.wall_limit,
        groups=TUNER_GROUPING if grouped else None,
    )
    bag = run_dir / opts.bag_name
    bag_path = str(bag) if bag.exists() else None
    if result.status is GraphStatus.TIMEOUT:
        return "timeout", result.summary, None, bag_path
    if result.status is GraphStatus.INTERRUPTED:
        return "interrupted", result.summary, None, bag_path
    if not result.ok:
        return "failed", result.message, None, bag_path
    if bag_path is None:
        return "failed", f"no bag {bag} after {result.summary}", None, None
    run = load_run(bag)
    if run.verdict is None or not run.verdict.finished:  # the bag's word on how the run ended
        why = run.verdict or "none (how the run ended is unknown)"
        return "failed", f"{bag}: the run did not finish: verdict {why}", None, bag_path
    return "ok", "", run, bag_path


def graph_path(options: EvaluationOptions) -> str:
    """The graph description file a run flies (the default spiral dive unless given)."""
    return options.graph or str(
        importlib.resources.files("auv_launch") / "graphs" / "spiral_dive.yaml"
    )


def _run_mission(
    task: EvaluationTask, scenario: Scenario = NOMINAL
) -> tuple[str, str, RunData | None, str | None]:
    """The graph's mission in the plain loop (controller files, inline parameters, overrides),
    flown in ``scenario``."""
    from tuner.mission import run_mission

    spec = _mission_spec(task)
    rec = run_mission(scenario.apply(spec), divergence_depth=task.options.max_depth_error + 100.0,
                      shadow=False)  # fmt: skip
    state = rec.state.copy()
    state[:, 5] = np.unwrap(state[:, 5]) if np.all(np.isfinite(state[:, 5])) else state[:, 5]
    run = RunData(Path(), rec.t, state, rec.depth_ref, rec.yaw_ref, rec.rudder, rec.stern,
                  False, "mission")  # fmt: skip
    return "ok", "", run, None


_SPECS: dict[int, Any] = {}
"""The mission spec of the task being evaluated (one entry: its scenarios share it)."""


def _mission_spec(task: EvaluationTask) -> Any:
    """The :class:`tuner.mission.MissionSpec` the graph description and overrides give."""
    cached = _SPECS.get(id(task))
    if cached is not None and cached[0] is task:
        return cached[1]
    from auv_launch import load_description
    from auv_sim_node.sensors import sensor_config_from_files
    from tuner.mission import AXIS_RUN_KEYS, AxisSetup, MissionSpec, axis_setup_from_files

    desc = load_description(graph_path(task.options))
    setups = {}
    for node in ("heading_controller", "depth_controller"):
        spec = desc.node(node)
        given = dict(spec.parameters)
        given.update({k.partition(".")[2]: v for k, v in task.overrides.items()
                      if k.partition(".")[0] == node})  # fmt: skip
        setup = axis_setup_from_files(
            *spec.param_files, **{k: v for k, v in given.items() if k in AXIS_RUN_KEYS}
        )
        params = {s: {t: dict(v) for t, v in types.items()} for s, types in setup.params.items()}
        for key, value in given.items():
            if key.count(".") == 2:
                stage, type_name, name = key.split(".")
                params.setdefault(stage, {}).setdefault(type_name, {})[name] = value
        setups[node] = AxisSetup(setup.cfg, params)
    sim = desc.end_node  # the simulator: its sensors.* options (files, inline, overrides)
    sim_given = {**sim.parameters, **{k.partition(".")[2]: v for k, v in task.overrides.items()
                                      if k.partition(".")[0] == sim.name}}  # fmt: skip
    spec = MissionSpec(heading=setups["heading_controller"], depth=setups["depth_controller"],
                       end_time=task.options.end_time,
                       sensors=sensor_config_from_files(sim.param_files, sim_given))  # fmt: skip
    _SPECS.clear()
    _SPECS[id(task)] = (task, spec)
    return spec


@dataclass
class _Flown:
    """One scenario's run of an attempt."""

    status: str
    message: str
    bag: str | None
    metrics: dict[str, float] | None = None
    summary: dict[str, Any] = field(default_factory=dict)
    score: dict[str, Any] = field(default_factory=dict)
    value: float = math.nan


def _fly(task: EvaluationTask, attempt: int, scenario: Scenario, folder: Path) -> _Flown:
    """Run and score one scenario of an attempt (raises on an unexpected failure)."""
    from auv_score.objectives import score_run
    from auv_score.summary import summarize

    opts = task.options
    if opts.engine == "graph":
        status, message, run, bag = _run_graph(task, folder, scenario)
    else:
        status, message, run, bag = _run_mission(task, scenario)
    if run is not None:
        status, message = _check_run(run, opts)
    flown = _Flown(status, message, bag)
    if status != "ok" or run is None:
        return flown
    fin_limit = scenario.physics_config().fin_limit
    s = summarize(run, options=opts.scoring, fin_limit=fin_limit)
    flown.metrics = dict(s.metrics)
    flown.summary = {k: v for k, v in s.as_dict().items() if k not in ("metrics", "fitness")}
    if opts.paper:
        flown.value = float(s.fitness)
    else:
        res = score_run(run, opts.objective, options=opts.scoring, summary=s, fin_limit=fin_limit)
        flown.value = res.value
        flown.score = {"value": res.value, "raw": res.raw, "feasible": res.feasible,
                       "violations": list(res.violations), "relay": list(res.relay),
                       "eq12": res.eq12, "terms": res.terms,
                       "constraints": res.constraints}  # fmt: skip
    if not math.isfinite(flown.value):
        flown.status, flown.message = "failed", f"non-finite fitness {flown.value}"
    return flown


SCENARIO_FIGURES = (
    "rms_depth_error_last200_m",
    "rms_yaw_error_last200_deg",
    "stern_saturated_pct",
    "rudder_saturated_pct",
    "peak_abs_pitch_deg",
)
"""The summary figures kept for each scenario of a robust evaluation."""


def _robust_summary(flown: dict[str, _Flown], opts: EvaluationOptions) -> dict[str, Any]:
    out = {}
    for name, f in flown.items():
        entry: dict[str, Any] = {"status": f.status, "score": f.value if f.status == "ok"
                                 else opts.penalty}  # fmt: skip
        entry.update({k: v for k, v in f.score.items() if k != "value"})
        entry.update({k: f.summary[k] for k in SCENARIO_FIGURES if k in f.summary})
        out[name] = entry
    return out


def first_refusal(heading: AxisSetup, depth: AxisSetup) -> LoopCheck | None:
    """The first axis the controller nodes' runtime gain check
    (:func:`auv_control_node.safety.check_law`) refuses at the cruise; ``None``: both accepted."""
    from auv_control_node.safety import check_law

    for axis, setup in (("heading", heading), ("depth", depth)):
        check = check_law(setup.law(axis))
        if not check.safe:
            return check
    return None


def gain_refusal(task: EvaluationTask) -> tuple[str, float]:
    """(reason, grade) of the runtime gain check of the particle's set (:func:`first_refusal`);
    ``("", 0.0)``: accepted."""
    from auv_control_node.safety import refusal_grade

    spec = _mission_spec(task)
    check = first_refusal(spec.heading, spec.depth)
    return ("", 0.0) if check is None else (check.reason, refusal_grade(check))


def _refused(task: EvaluationTask, attempt: int, reason: str, grade: float) -> EvaluationRecord:
    penalty = task.options.penalty
    return EvaluationRecord(
        generation=task.generation, particle=task.particle, attempt=attempt, final=False,
        status="refused", fitness=penalty / 2 + grade * penalty / 10, params=dict(task.params),
        position=task.position, message=f"the runtime gain check refuses it: {reason}",
        summary={"refused": reason, "refusal_grade": grade},
    )  # fmt: skip


def _attempt(task: EvaluationTask, attempt: int) -> EvaluationRecord:
    opts, t0 = task.options, time.monotonic()
    if opts.gain_check:
        reason, grade = gain_refusal(task)
        if reason:
            return _refused(task, attempt, reason, grade)
    status, message, bag, metrics, summary = "failed", "", None, None, {}
    fit = opts.penalty
    scenarios = training_scenarios(opts.scenarios)
    base = Path(task.run_dir) / f"a{attempt}"
    flown: dict[str, _Flown] = {}
    try:
        for sc in scenarios:
            folder = base if len(scenarios) == 1 else base / sc.name
            f = flown[sc.name] = _fly(task, attempt, sc, folder)
            if f.status in ("interrupted", *RETRIED):
                where = f"{sc.name}: " if len(scenarios) > 1 else ""
                status, message, bag = f.status, where + f.message, f.bag
                break
        else:
            ok = [f for f in flown.values() if f.status == "ok"]
            first = next(iter(flown.values()))
            if not ok:
                status, message, bag = first.status, first.message, first.bag
            else:
                status, bag, lead = "ok", first.bag, ok[0]
                metrics = lead.metrics
                scores = [f.value if f.status == "ok" else opts.penalty for f in flown.values()]
                fit = scores[0] if opts.paper else aggregate(scores, opts.aggregate,
                                                             opts.cvar_fraction)  # fmt: skip
                summary = dict(lead.summary)
                if not opts.paper:
                    summary["objective"] = opts.objective
                    summary["aggregate"] = opts.aggregate
                    summary["scenarios"] = _robust_summary(flown, opts)
                bad = [f"{n}: {f.status}" for n, f in flown.items() if f.status != "ok"]
                message = "; ".join(bad)
        for f in list(flown.values())[1:]:  # a robust graph evaluation keeps one bag
            if f.bag:
                Path(f.bag).unlink(missing_ok=True)
    except Exception as err:  # any failure is a penalised point, never a crash
        trace = traceback.format_exc(limit=4)
        status, message = "failed", f"{type(err).__name__}: {err}\n{trace}"
        fit, metrics = opts.penalty, None
    if status != "ok":
        fit, metrics = opts.penalty, None
    return EvaluationRecord(
        generation=task.generation,
        particle=task.particle,
        attempt=attempt,
        final=False,
        status=status,
        fitness=fit,
        params=dict(task.params),
        position=task.position,
        metrics=metrics,
        message=message.strip(),
        bag=bag,
        wall_time=time.monotonic() - t0,
        summary=summary,
    )


def evaluate(task: EvaluationTask) -> list[EvaluationRecord]:
    """Evaluate one particle; returns every attempt, the last one marked ``final``.

    Runs in a worker process (module-level, picklable). Never raises for a failed run.
    """
    records = []
    for attempt in range(1, task.options.retries + 2):
        rec = _attempt(task, attempt)
        records.append(rec)
        if rec.status not in RETRIED:
            break
    last = records[-1]
    records[-1] = dataclasses.replace(last, final=last.status != "interrupted")
    return records


def make_task(
    generation: int,
    particle: int,
    position: np.ndarray,
    space: SearchSpace,
    options: EvaluationOptions,
    runs_dir: str | Path,
) -> EvaluationTask:
    """The task of particle ``particle`` of generation ``generation`` at ``position``.

    Runs go to ``<runs_dir>/g<generation>_p<particle>/a<attempt>``.
    """
    pos = tuple(float(x) for x in position)
    overrides: Mapping[str, Any] = {**space.overrides(pos), "auv_sim.end_time": options.end_time}
    run_dir = Path(runs_dir) / f"g{generation:03d}_p{particle:03d}"
    return EvaluationTask(
        generation, particle, pos, space.values(pos), dict(overrides), str(run_dir), options
    )
