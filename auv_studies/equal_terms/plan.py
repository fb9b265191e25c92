"""The plan of the tuning study and its run: tunings, outcomes, saved bests, re-runs.

:class:`StudyPlan` says what is tuned and where the files go; :func:`run_study` tunes every case
(resuming each results file), keeps the best of every type x aids (:func:`best_of`), saves it as
a parameter file (:func:`save_best`) and re-runs the bests and the claims' reference sets
(:func:`rerun`). The tables and the report are :mod:`auv_studies.equal_terms.render`'s.
"""

from __future__ import annotations

import math
import shutil
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import yaml

from auv_control_node.registry import CONTROLLER_TYPES
from auv_score.bagdata import RunData
from auv_score.summary import RunSummary
from auv_studies.missions import param_file
from tuner.search.evaluate import EvaluationOptions
from tuner.search.results import ResultsError, read_results
from tuner.search.space import build_space
from tuner.search.tune import Progress, TuneResult, tune, write_param_file

STRUCTURE = "cascade"
AIDS = ("none", "aids")
"""Aids settings: ``none`` (the laws alone) and ``aids`` (feed-forward + integral paths)."""
AIDS_LABELS = {"none": "without aids", "aids": "with aids"}
AIDS_FILE = "aids.yaml"
CONTROLLER_NODES = ("heading_controller", "depth_controller")
FIGURES = {
    "fitness": "fitness",
    "rms_depth_error_last200_m": "depth RMS [m]",
    "rms_yaw_error_last200_deg": "yaw RMS [deg]",
    "peak_abs_pitch_deg": "peak pitch [deg]",
    "stern_saturated_pct": "stern sat. [%]",
}
"""The figures of each seed's best that the statistics cover (summary field -> label)."""


# -- plan and tunings -----------------------------------------------------------------------------
@dataclass(frozen=True)
class StudyPlan:
    """What the study tunes and where its files go (defaults: the paper's HPSO budget)."""

    out: Path
    types: tuple[str, ...] = CONTROLLER_TYPES
    aids: tuple[str, ...] = AIDS
    seeds: tuple[int, ...] = (1, 2, 3, 4, 5)
    particles: int = 10
    generations: int = 20
    end_time: float = 300.0

    @property
    def evaluations(self) -> int:
        """Evaluations of one tuning, P (G + 1)."""
        return self.particles * (self.generations + 1)

    def cases(self) -> list[tuple[str, str, int]]:
        """Every (aids, type, seed), in the order they are tuned."""
        return [(a, t, s) for a in self.aids for t in self.types for s in self.seeds]

    def results_path(self, aids: str, type_name: str, seed: int) -> Path:
        """The results file of one tuning."""
        return self.out / "tuning" / f"{type_name}_{STRUCTURE}_{aids}_seed{seed}.jsonl"

    def graph_file(self) -> Path:
        """The graph description of the ``aids`` setting (written by :func:`write_aids_graph`)."""
        return self.out / "graph_aids.yaml"

    def params_path(self, aids: str, type_name: str) -> Path:
        """The saved parameter file of the best of one type x aids."""
        return self.out / "params" / f"{type_name}_{STRUCTURE}_{aids}_best.yaml"


def write_aids_graph(path: Path) -> Path:
    """The default spiral-dive graph with ``aids.yaml`` loaded after both controllers' files."""
    default = resources.files("auv_launch") / "graphs" / "spiral_dive.yaml"
    doc = yaml.safe_load(default.read_text(encoding="utf-8"))
    for node in CONTROLLER_NODES:
        doc["nodes"][node]["param_files"].append(f"pkg://auv_control_node/params/{AIDS_FILE}")
    head = (
        "# The default spiral-dive graph (auv_launch/graphs/spiral_dive.yaml) with the structural\n"
        "# aids (auv_control_node/params/aids.yaml) loaded after the controllers' working sets.\n"
        "# Written by auv_studies.equal_terms.plan.write_aids_graph.\n"
    )
    text = head + yaml.safe_dump(doc, sort_keys=False, default_flow_style=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")
    return path


def evaluation_options(plan: StudyPlan, aids: str) -> EvaluationOptions:
    """Mission-engine evaluation of one aids setting (``aids``: the graph of
    :func:`write_aids_graph`)."""
    if aids not in AIDS:
        raise ValueError(f"aids setting {aids!r}; expected one of: {', '.join(AIDS)}")
    graph = str(write_aids_graph(plan.graph_file())) if aids == "aids" else ""
    return EvaluationOptions(engine="mission", end_time=plan.end_time, graph=graph)


def done_evaluations(path: Path) -> int:
    """Final evaluations already in a results file (0 if there is none or it is unreadable)."""
    try:
        return sum(1 for r in read_results(path).evaluations if r.final)
    except ResultsError:
        return 0


def missing_evaluations(plan: StudyPlan) -> int:
    """Evaluations the plan still has to run (resumed files count what they hold)."""
    return sum(
        max(0, plan.evaluations - done_evaluations(plan.results_path(*case)))
        for case in plan.cases()
    )


def run_tuning(
    plan: StudyPlan,
    aids: str,
    type_name: str,
    seed: int,
    progress: Callable[[Progress], None] | None = None,
) -> TuneResult:
    """One tuning of the plan with the tuner's own :func:`tune` (resumed if its file exists)."""
    path = plan.results_path(aids, type_name, seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    return tune(
        type_name,
        structure=STRUCTURE,
        seed=seed,
        workers=1,
        backend="inline",
        results_path=path,
        resume=path.exists(),
        end_time=plan.end_time,
        generations=plan.generations,
        particles=plan.particles,
        progress=progress,
        evaluation=evaluation_options(plan, aids),
    )


def time_missions(plan: StudyPlan) -> float:
    """Mean wall time [s] of one evaluation: one mission per type at its box centre, with aids."""
    from tuner.search.evaluate import evaluate, make_task

    walls = []
    for type_name in plan.types:
        space = build_space(type_name, structure=STRUCTURE)
        task = make_task(0, 0, (space.lower + space.upper) / 2, space,
                         evaluation_options(plan, "aids"), plan.out / "timing")  # fmt: skip
        t0 = time.monotonic()
        evaluate(task)
        walls.append(time.monotonic() - t0)
    return float(np.mean(walls))


# -- outcomes -------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Outcome:
    """The best of one tuning: its fitness and the summary figures of its best evaluation."""

    aids: str
    type_name: str
    seed: int
    fitness: float
    figures: dict[str, float]
    """:data:`FIGURES` of the best evaluation (NaN where the results file has none)."""
    result: TuneResult

    @property
    def minutes(self) -> float:
        """Wall time of the tuning's evaluations [min] (their recorded wall times)."""
        return sum(r.wall_time for r in self.result.records) / 60.0


def outcome(aids: str, type_name: str, seed: int, result: TuneResult) -> Outcome:
    """The :class:`Outcome` of a finished tuning."""
    summary = result.best_record.summary if result.best_record is not None else {}
    figures = {"fitness": float(result.best_fitness)}
    for key in FIGURES:
        if key != "fitness":
            value = summary.get(key)
            figures[key] = float(value) if isinstance(value, int | float) else math.nan
    return Outcome(aids, type_name, seed, float(result.best_fitness), figures, result)


def group(outcomes: Sequence[Outcome]) -> dict[tuple[str, str], list[Outcome]]:
    """Outcomes by (aids, type): aids settings in :data:`AIDS` order, types in registry order,
    seeds ascending."""

    def order(o: Outcome) -> tuple[int, int, int]:
        return (_index(AIDS, o.aids), _index(CONTROLLER_TYPES, o.type_name), o.seed)

    out: dict[tuple[str, str], list[Outcome]] = {}
    for o in sorted(outcomes, key=order):
        out.setdefault((o.aids, o.type_name), []).append(o)
    return out


def _index(names: Sequence[str], name: str) -> int:
    return names.index(name) if name in names else len(names)


def best_of(outcomes: Sequence[Outcome]) -> Outcome:
    """The outcome of lowest fitness (the first seed on ties)."""
    return min(outcomes, key=lambda o: (o.fitness, o.seed))


def base_files(type_name: str, aids: str) -> tuple[Path, ...]:
    """The packaged files a tuned file of ``type_name`` x ``aids`` is loaded after."""
    files = (param_file(f"{type_name}_{STRUCTURE}"),)
    return files + ((param_file("aids"),) if aids == "aids" else ())


def save_best(plan: StudyPlan, best: Outcome) -> Path:
    """Write the best of one type x aids as a controller parameter file (tuner format).

    The file holds the tuned fields only; its header names the files to load before it (the
    type's working cascade set, then ``aids.yaml`` for the ``aids`` setting): with them it is what
    the tuning evaluated (:func:`base_files`).
    """
    path = plan.params_path(best.aids, best.type_name)
    path.parent.mkdir(parents=True, exist_ok=True)
    r = best.result
    write_param_file(path, r.space, r.best_position, seed=best.seed, fitness=r.best_fitness,
                     results=r.results_path)  # fmt: skip
    before = " then ".join(f.name for f in base_files(best.type_name, best.aids))
    note = (
        f"# auv_studies.equal_terms (python -m auv_studies.tuning): {best.type_name}, cascade, "
        f"aids setting '{best.aids}', the best of seeds {', '.join(map(str, plan.seeds))}.\n"
        f"# Load after auv_control_node/params/{before}: the untuned fields come from them (as\n"
        "# the tuning evaluated it), not from the code defaults of the tuner's lines below.\n"
    )
    path.write_text(note + path.read_text(encoding="utf-8"), encoding="utf-8")
    return path


# -- re-runs ------------------------------------------------------------------------------------
RERUN_ENGINES = ("graph", "mission")


@dataclass(frozen=True)
class Rerun:
    """A run of a parameter-file stack, scored like a bag (graph: from its bag)."""

    label: str
    type_name: str
    files: tuple[Path, ...]
    engine: str
    """``graph`` (composed graph, bag) or ``mission`` (the plain loop)."""
    summary: RunSummary
    claims: dict[str, float]
    """The paper's Sect. 5 figures (:func:`tuner.report.results_page.claims`)."""
    steady_pitch_deg: float
    """Mean pitch over the summary's RMS window (the last 200 s) [deg]."""
    wall: float


def rerun(
    label: str,
    type_name: str,
    files: Sequence[Path],
    run_dir: Path,
    *,
    engine: str = "graph",
    end_time: float = 300.0,
) -> Rerun:
    """Fly ``files`` (later files win) on both controllers with ``type_name`` active.

    ``graph``: the composed spiral-dive graph with a bag in ``run_dir``, scored from the bag with
    the tuner's scoring (:func:`~auv_score.bagdata.load_run`, :func:`summarize`); ``mission``:
    the same stack in :func:`tuner.mission.run_mission`.
    """
    from auv_score.summary import RMS_WINDOW, summarize
    from tuner.report.results_page import Run, claims

    if engine not in RERUN_ENGINES:
        raise ValueError(f"engine {engine!r}; expected one of: {', '.join(RERUN_ENGINES)}")
    t0 = time.monotonic()
    data = _graph_data(type_name, files, run_dir, end_time) if engine == "graph" else (
        _mission_data(type_name, files, end_time))  # fmt: skip
    wall = time.monotonic() - t0
    summary = summarize(data)
    late = data.t >= data.t[-1] - RMS_WINDOW
    steady = math.degrees(float(np.mean(data.state[late, 4])))
    run = Run(label, type_name, Path(files[-1]), data, summary)
    return Rerun(label, type_name, tuple(files), engine, summary, claims(run), steady, wall)


def _graph_data(type_name: str, files: Sequence[Path], run_dir: Path, end_time: float) -> RunData:
    from auv_launch.launch import launch
    from auv_score.bagdata import load_run
    from tuner.spiral_graph import spiral_dive_graph

    desc, overrides = spiral_dive_graph(type_name, Path(files[-1]), end_time)
    for node in CONTROLLER_NODES:
        desc = desc.with_param_files(node, files)
    if run_dir.exists():
        shutil.rmtree(run_dir)
    result = launch(desc, mode="composed", overrides=overrides, run_dir=run_dir)
    if not result.ok:
        raise RuntimeError(f"graph run of {[f.name for f in files]}: {result.message}")
    return load_run(run_dir / "spiral_dive.mcap")


def _mission_data(type_name: str, files: Sequence[Path], end_time: float) -> RunData:
    from tuner.mission import MissionSpec, axis_setup_from_files, run_mission

    heading, depth = (axis_setup_from_files(*files, controller_type=type_name) for _ in range(2))
    return run_mission(MissionSpec(heading=heading, depth=depth, end_time=end_time)).to_run()


# -- the study ------------------------------------------------------------------------------------
@dataclass
class StudyResult:
    """Everything :func:`render` needs."""

    plan: StudyPlan
    outcomes: list[Outcome]
    groups: dict[tuple[str, str], list[Outcome]]
    bests: dict[tuple[str, str], Outcome]
    saved: dict[tuple[str, str], Path]
    reruns: dict[tuple[str, str], Rerun]
    """The bests re-run (as graphs unless asked otherwise), by (aids, type)."""
    claim_runs: dict[str, Rerun]
    """The claims' runs by column label."""


def run_study(
    plan: StudyPlan,
    *,
    rerun_engine: str | None = "graph",
    progress: Callable[[Progress], None] | None = None,
    log: Callable[[str], None] = print,
) -> StudyResult:
    """Tune every case (resuming), save the bests, re-run them and the claims' reference sets.

    ``rerun_engine``: ``graph`` (recorded graphs), ``mission`` or ``None`` (no re-runs, no claims).
    """
    outcomes = []
    for aids, t, seed in plan.cases():
        log(f"  tuning {t}, cascade, aids {aids}, seed {seed}")
        result = run_tuning(plan, aids, t, seed, progress=progress)
        outcomes.append(outcome(aids, t, seed, result))
        log(f"  -> best fitness {result.best_fitness:.6g} ({result.replayed} replayed)")
    groups = group(outcomes)
    bests = {key: best_of(outs) for key, outs in groups.items()}
    saved = {key: save_best(plan, b) for key, b in bests.items()}
    reruns: dict[tuple[str, str], Rerun] = {}
    claim_runs: dict[str, Rerun] = {}
    if rerun_engine is None:
        return StudyResult(plan, outcomes, groups, bests, saved, reruns, claim_runs)
    folder = plan.out / rerun_engine
    for key, b in bests.items():
        label = f"{b.type_name}_{b.aids}"
        log(f"  {rerun_engine} re-run of the best {label} (seed {b.seed})")
        files = (*base_files(b.type_name, b.aids), saved[key])
        reruns[key] = rerun(label, b.type_name, files, folder / label, engine=rerun_engine,
                            end_time=plan.end_time)  # fmt: skip
    for aids in plan.aids:
        if (aids, "sifoflc") in reruns:
            claim_runs[f"best SIFOFLC, {AIDS_LABELS[aids]}"] = reruns[(aids, "sifoflc")]
    if claim_runs:
        for label, name in (("paper Table 3 (direct)", "sifoflc"),
                            ("working cascade set", "sifoflc_cascade")):  # fmt: skip
            log(f"  {rerun_engine} run of the SIFOFLC {label}")
            claim_runs[label] = rerun(label, "sifoflc", (param_file(name),), folder / name,
                                      engine=rerun_engine, end_time=plan.end_time)  # fmt: skip
    return StudyResult(plan, outcomes, groups, bests, saved, reruns, claim_runs)
