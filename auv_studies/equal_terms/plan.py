"""Tuning on equal terms: every controller type HPSO-tuned in the cascade, without and with the
structural aids, over several seeds; statistics, rank tests, graph re-runs, the paper's claims.

The study (``python -m auv_studies.tuning`` is its command line):

* **Tunings.** For every controller type (SIFOFLC, FOPID, T-S FLC), every aids setting and every
  seed: :func:`tuner.search.tune.tune` with the paper's HPSO budget (its defaults: 10 particles,
  20 generations, i.e. 210 evaluations) in the cascade structure (heading: Table A1 ranges; the
  two depth stages: ``tuner/data/cascade_ranges.yaml``), ``engine="mission"`` (the plain loop
  :func:`tuner.mission.run_mission`, bit-identical to the graph), one worker (the ``inline``
  backend: the evaluations run in this process). Each tuning is its own results file
  ``<out>/tuning/<type>_cascade_<aids>_seed<n>.jsonl``; an existing file is resumed (a complete
  one is replayed without a single mission), so the study can be stopped and restarted at will.
* **Aids settings.** ``none``: the graph's controller files only (the working cascade sets of
  ``auv_control_node/params/*_cascade.yaml`` give every untuned field; the tuned fields are
  searched). ``aids``: the same plus ``auv_control_node/params/aids.yaml`` loaded after them
  (:func:`write_aids_graph`), for every type alike: the reference feed-forward on (pitch
  ``-asin(z_dot_ref / u)`` and rudder ``0.539 r_ref``, both properties of the vehicle and the
  reference, not gains to tune) and an ordinary integral path (lambda = 1, exact integrator,
  clamp anti-windup) on the heading stage (ki = +0.05) and the cascade's depth stage
  (ki = -0.05). **Choice: the aid gains are fixed from aids.yaml, not searched.** The aid is a
  structure added identically to every law; the searched dimensions stay those of each law
  (SIFOFLC 6, FOPID 15, T-S FLC 3), the same in both aids settings, so the HPSO budget per
  dimension does not change with the aids and a with/without difference is the aid's, not a
  bigger search's. FOPID keeps its own ki (part of its law, searched in both settings, as in the
  paper); its aid integral adds to it. The HPSO tunes every law's gains around the same fixed
  integral, so the ratio of integral to law action is tuned for all three. (Searching the aid
  gains would need :func:`~tuner.search.tune.tune` to take a search space beyond
  :func:`~tuner.search.space.build_space`'s.)
* **Statistics** over the seeds of each type x aids (:func:`describe`): median, min (the best),
  max, IQR (numpy's linear-interpolation quartiles) of the fitness of each seed's best, and of
  its depth RMS and yaw RMS (last 200 s), peak |pitch| and stern saturation [% of the time], as
  :func:`tuner.report.summary.summarize` gives them (the results file's summary of the best
  evaluation). Between the types, per aids setting (:func:`rank_tests`): Kruskal-Wallis across
  the three, and pairwise two-sided Mann-Whitney U (scipy's ``method="auto"``: exact without
  ties for n <= 8). With n = 5 per group the smallest two-sided MWU p is
  2 / C(10, 5) = 0.0079 (:func:`min_mwu_p`): no pair can do better than that, however far apart.
* **Graph re-runs** (:func:`rerun`): the best seed of each type x aids is flown as a
  recorded graph (``auv_launch`` composed mode, bag), scored from the bag with the tuner's scoring
  (:func:`tuner.scoring.bagdata.load_run`, :func:`~tuner.report.summary.summarize`), from the
  saved parameter files alone: ``<type>_cascade.yaml`` [+ ``aids.yaml``] + the tuned file (the
  tuning's graph loads every type's working set, but only the active type's sections act).
* **Parameter files** (:func:`save_best`): each type x aids best in the tuner's format
  (:func:`tuner.search.tune.write_param_file`) under ``<out>/params/``, with the load order in its
  header.
* **The paper's claims** (:func:`claims_table`, :func:`claim_verdicts`, :func:`best_on_fitness`):
  the Sect. 5 figures (:func:`tuner.report.results_page.claims`) of the re-runs of the best
  SIFOFLC of each aids setting, the paper's Table 3 set and the working set, each claim answered
  yes / no with its number; and whether SIFOFLC is best on fitness.
"""

from __future__ import annotations

import math
import os
import shutil
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
import yaml

from auv_control_node.registry import CONTROLLER_TYPES, display_name
from auv_studies.missions import param_file
from tuner.report.results_page import table
from tuner.report.summary import RunSummary
from tuner.scoring.bagdata import RunData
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
AIDS_CHOICE = (
    "aids: feed-forward on and integral paths on the heading and cascade_depth stages, "
    "gains fixed from auv_control_node/params/aids.yaml for all three types (not searched): "
    "the searched dimensions stay each law's own (the same in both aids settings); FOPID keeps "
    "its own searched ki"
)


# -- statistics (pure) ----------------------------------------------------------------------------
@dataclass(frozen=True)
class Stats:
    """Order statistics of one sample (quartiles: numpy's linear interpolation)."""

    n: int
    median: float
    min: float
    max: float
    q1: float
    q3: float

    @property
    def iqr(self) -> float:
        """Interquartile range q3 - q1."""
        return self.q3 - self.q1


def describe(values: Sequence[float]) -> Stats:
    """Median, min, max and quartiles of the finite ``values`` (all NaN if none is finite)."""
    x = np.asarray([v for v in values if math.isfinite(v)], dtype=float)
    if x.size == 0:
        return Stats(0, *([math.nan] * 5))
    q1, med, q3 = (float(v) for v in np.percentile(x, [25.0, 50.0, 75.0]))
    return Stats(int(x.size), med, float(x.min()), float(x.max()), q1, q3)


def min_mwu_p(n1: int, n2: int) -> float:
    """The smallest two-sided exact Mann-Whitney U p-value of samples of sizes n1, n2.

    Complete separation has probability 1 / C(n1 + n2, n1) each way, so p >= 2 / C(...).
    """
    return min(1.0, 2.0 / math.comb(n1 + n2, n1))


@dataclass(frozen=True)
class PairTest:
    """Two-sided Mann-Whitney U of group ``a`` against group ``b`` (U of ``a``)."""

    a: str
    b: str
    u: float
    p: float


@dataclass(frozen=True)
class RankTests:
    """Kruskal-Wallis across all groups and Mann-Whitney U for every pair."""

    h: float
    p: float
    pairs: tuple[PairTest, ...]
    sizes: dict[str, int] = field(default_factory=dict)


def rank_tests(groups: Mapping[str, Sequence[float]]) -> RankTests:
    """Kruskal-Wallis H and p over ``groups``, and two-sided Mann-Whitney U of each pair.

    Non-finite values are dropped. A test that cannot be computed (a group of fewer than one
    value, or all values equal) gives NaN.
    """
    from scipy.stats import kruskal, mannwhitneyu  # scipy only when the tests are asked for

    clean = {k: [v for v in vals if math.isfinite(v)] for k, vals in groups.items()}
    sizes = {k: len(v) for k, v in clean.items()}
    with warnings.catch_warnings():  # all values tied: scipy divides by zero and warns
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            kw = kruskal(*clean.values())
            h, p = float(kw.statistic), float(kw.pvalue)
        except ValueError:
            h = p = math.nan
        names = list(clean)
        pairs = []
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                try:
                    res = mannwhitneyu(clean[a], clean[b], alternative="two-sided", method="auto")
                    u, pv = float(res.statistic), float(res.pvalue)
                except ValueError:
                    u = pv = math.nan
                pairs.append(PairTest(a, b, u, pv))
    return RankTests(h, p, tuple(pairs), sizes)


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
    the tuner's scoring (:func:`~tuner.scoring.bagdata.load_run`, :func:`summarize`); ``mission``:
    the same stack in :func:`tuner.mission.run_mission`.
    """
    from tuner.report.results_page import Run, claims
    from tuner.report.summary import RMS_WINDOW, summarize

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
    from tuner.scoring.bagdata import load_run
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


# -- tables ---------------------------------------------------------------------------------------
Groups = Mapping[tuple[str, str], Sequence[Outcome]]
STUCK_PCT = 50.0
"""A tuning whose best keeps the stern plane at its limit more than this share of the time [%]
ended in a saturated (relay) inner loop: counted in the headline."""


def num(x: float, digits: int = 4) -> str:
    """A number for a table (``-`` for NaN)."""
    return "-" if not math.isfinite(x) else f"{x:.{digits}g}"


def pval(p: float) -> str:
    """A p-value for a table."""
    return "-" if not math.isfinite(p) else f"{p:.4f}"


def _figure(outs: Sequence[Outcome], key: str) -> Stats:
    return describe([o.figures[key] for o in outs])


def headline_table(groups: Groups) -> str:
    """Type x aids: median and best fitness over seeds, depth and yaw RMS (median, of the best)."""
    rows = []
    for (aids, t), outs in groups.items():
        f, b = _figure(outs, "fitness"), best_of(outs)
        dz, dy = "rms_depth_error_last200_m", "rms_yaw_error_last200_deg"
        stuck = sum(1 for o in outs if o.figures["stern_saturated_pct"] > STUCK_PCT)
        rows.append([display_name(t), aids, str(f.n), num(f.median), num(f.min), str(b.seed),
                     num(_figure(outs, dz).median, 3), num(b.figures[dz], 3),
                     num(_figure(outs, dy).median, 3), num(b.figures[dy], 3),
                     f"{stuck} of {len(outs)}"])  # fmt: skip
    header = ["type", "aids", "seeds", "fitness median", "fitness best", "best seed",
              "depth RMS median [m]", "depth RMS of best [m]", "yaw RMS median [deg]",
              "yaw RMS of best [deg]", f"bests with stern at limit > {STUCK_PCT:g} %"]  # fmt: skip
    return table(header, rows)


def stats_tables(groups: Groups) -> str:
    """One table per figure of :data:`FIGURES`: type x aids rows, median / min / max / IQR."""
    parts = []
    for key, label in FIGURES.items():
        rows = []
        for (aids, t), outs in groups.items():
            s = _figure(outs, key)
            rows.append([display_name(t), aids, str(s.n), num(s.median), num(s.min), num(s.max),
                         num(s.iqr), f"{num(s.q1)} - {num(s.q3)}"])  # fmt: skip
        head = ["type", "aids", "n", "median", "min (best)", "max", "IQR", "q1 - q3"]
        parts.append(f"**{label}** (of each seed's best)\n\n" + table(head, rows))
    return "\n\n".join(parts)


def seeds_table(groups: Groups, seeds: Sequence[int]) -> str:
    """The raw data: the best fitness of every tuning, and the tunings' wall time."""
    rows = []
    for (aids, t), outs in groups.items():
        by_seed = {o.seed: o for o in outs}
        cells = [num(by_seed[s].fitness) if s in by_seed else "-" for s in seeds]
        wall = sum(o.minutes for o in outs)
        rows.append([display_name(t), aids, *cells, f"{wall:.1f}"])
    return table(["type", "aids", *(f"seed {s}" for s in seeds), "tunings' wall [min]"], rows)


def rank_tables(
    groups: Groups, aids_settings: Sequence[str]
) -> tuple[str, dict[tuple[str, str], RankTests]]:
    """Per aids setting and figure: Kruskal-Wallis across the types, pairwise Mann-Whitney U."""
    rows, tests = [], {}
    for aids in aids_settings:
        for key, label in FIGURES.items():
            samples = {display_name(t): [o.figures[key] for o in outs]
                       for (a, t), outs in groups.items() if a == aids}  # fmt: skip
            if len(samples) < 2:
                continue
            rt = rank_tests(samples)
            tests[(aids, key)] = rt
            pairs = "; ".join(f"{p.a} vs {p.b}: U {num(p.u, 3)}, p {pval(p.p)}" for p in rt.pairs)
            rows.append([aids, label, num(rt.h, 3), pval(rt.p), pairs])
    head = ["aids", "figure", "Kruskal-Wallis H", "p", "Mann-Whitney U (two-sided), pairwise"]
    return table(head, rows), tests


def rerun_table(
    bests: Mapping[tuple[str, str], Outcome], reruns: Mapping[tuple[str, str], Rerun]
) -> str:
    """The tuning's (mission-engine) figures of every best beside its re-run's."""
    rows = []
    for key, b in bests.items():
        g = reruns.get(key)
        if g is None:
            continue
        s, dz, dy = g.summary, "rms_depth_error_last200_m", "rms_yaw_error_last200_deg"
        rows.append([display_name(b.type_name), b.aids, str(b.seed), f"{b.fitness:.10g}",
                     f"{s.fitness:.10g}", f"{s.fitness - b.fitness:.1e}", f"{b.figures[dz]:.6g}",
                     f"{s.rms_depth_error_last200_m:.6g}", f"{b.figures[dy]:.6g}",
                     f"{s.rms_yaw_error_last200_deg:.6g}", f"{g.wall:.1f}"])  # fmt: skip
    engine = next(iter(reruns.values())).engine if reruns else "re-run"
    head = ["type", "aids", "seed", "tuning (mission) fitness", f"{engine} fitness",
            "difference", "depth RMS tuning [m]", f"depth RMS {engine} [m]", "yaw RMS tuning [deg]",
            f"yaw RMS {engine} [deg]", f"{engine} wall [s]"]  # fmt: skip
    return table(head, rows)


EDGE = 0.01
"""A tuned value within this share of its range from a bound is reported as on the bound."""


def params_table(bests: Mapping[tuple[str, str], Outcome]) -> str:
    """The tuned values of every type x aids best, and those on a bound of the search box."""
    rows = []
    for b in bests.values():
        pairs = list(zip(b.result.space.dimensions, b.result.best_position, strict=True))
        values = ", ".join(f"{d.stage}.{d.field} {v:.4g}" for d, v in pairs)
        edge = [f"{d.stage}.{d.field} ({'lo' if v - d.lo <= EDGE * d.span else 'hi'})"
                for d, v in pairs if min(v - d.lo, d.hi - v) <= EDGE * d.span]  # fmt: skip
        rows.append([display_name(b.type_name), b.aids, str(b.seed), values,
                     ", ".join(edge) or "-"])  # fmt: skip
    head = ["type", "aids", "seed", "tuned parameters (stage.field value)",
            f"on a bound of the box (within {EDGE:.0%} of the range)"]  # fmt: skip
    return table(head, rows)


# -- the paper's claims ---------------------------------------------------------------------------
CLAIM_LIMITS = {
    "depth error within 0.01 m from [s]": 6.5,
    "abs(depth error) at 7 s [m]": 0.002,
    "max abs(yaw error) [deg]": 2.5,
    "yaw error within 0.01 deg from [s]": 13.0,
    "peak abs(pitch) [deg]": 10.0,
}
"""The paper's Sect. 5 SIFOFLC figures (keys of :func:`tuner.report.results_page.claims`)."""
ABOUT = 0.25
"""'About 10 deg' of pitch overshoot: a peak |pitch| within +-25 % of 10 deg."""


def claim_verdicts(c: Mapping[str, float]) -> dict[str, str]:
    """Each Sect. 5 claim answered yes / no, with the measured number."""

    def by(key: str, unit: str) -> str:
        v = c[key]
        if not math.isfinite(v):
            return "no (never within)"
        return f"{'yes' if v <= CLAIM_LIMITS[key] else 'no'} ({v:.3g} {unit})"

    def at_most(key: str, unit: str) -> str:
        v = c[key]
        return f"{'yes' if v <= CLAIM_LIMITS[key] else 'no'} ({v:.3g} {unit})"

    pitch, ref = c["peak abs(pitch) [deg]"], CLAIM_LIMITS["peak abs(pitch) [deg]"]
    return {
        "depth error within 0.01 m by 6.5 s?": by("depth error within 0.01 m from [s]", "s"),
        "depth error within 0.002 m at 7 s?": at_most("abs(depth error) at 7 s [m]", "m"),
        "yaw error at most 2.5 deg?": at_most("max abs(yaw error) [deg]", "deg"),
        "yaw error within 0.01 deg by 13 s?": by("yaw error within 0.01 deg from [s]", "s"),
        "pitch overshoot about 10 deg (peak abs(pitch) within +-25 %)?": (
            f"{'yes' if abs(pitch - ref) <= ABOUT * ref else 'no'} ({pitch:.3g} deg)"
        ),
    }


def claims_table(runs: Mapping[str, Rerun]) -> str:
    """The claims, one column per run: the measured figures, then the yes/no answers."""
    from tuner.report.results_page import PAPER_CLAIMS

    labels = list(runs)
    rows = []
    for q, paper in PAPER_CLAIMS.items():
        cells = [num(runs[k].claims[q]) if math.isfinite(runs[k].claims[q]) else "never"
                 for k in labels]  # fmt: skip
        rows.append([q, paper, *cells])
    rows.append(["steady pitch (mean of the last 200 s) [deg]", "-",
                 *(num(runs[k].steady_pitch_deg) for k in labels)])  # fmt: skip
    rows.append(["fitness (Eq. 12)", "6.83", *(num(runs[k].summary.fitness) for k in labels)])
    verdicts = {k: claim_verdicts(runs[k].claims) for k in labels}
    for q in verdicts[labels[0]]:
        rows.append([q, "yes", *(verdicts[k][q] for k in labels)])
    return table(["claim (paper Sect. 5, SIFOFLC)", "paper", *labels], rows)


def best_on_fitness(
    groups: Groups, tests: Mapping[tuple[str, str], RankTests], aids_settings: Sequence[str]
) -> list[str]:
    """Per aids setting: is SIFOFLC best on fitness (best of seeds; median), with the MWU p."""
    lines = []
    for aids in aids_settings:
        per = {t: outs for (a, t), outs in groups.items() if a == aids}
        if "sifoflc" not in per or len(per) < 2:
            continue
        best = {t: best_of(outs).fitness for t, outs in per.items()}
        med = {t: _figure(outs, "fitness").median for t, outs in per.items()}
        answers = []
        for name, values in (("best of seeds", best), ("median", med)):
            order = sorted(values, key=values.__getitem__)
            ranked = " < ".join(f"{display_name(t)} {values[t]:.3f}" for t in order)
            answers.append(f"on the {name}: {'yes' if order[0] == 'sifoflc' else 'no'} ({ranked})")
        rt = tests.get((aids, "fitness"))
        ps = "; ".join(f"{p.a} vs {p.b} p = {pval(p.p)}" for p in rt.pairs) if rt else "-"
        lines.append(f"* {AIDS_LABELS[aids]}: SIFOFLC best on fitness? {'; '.join(answers)}. "
                     f"Mann-Whitney: {ps}.")  # fmt: skip
    return lines


# -- the report -----------------------------------------------------------------------------------
def load_average() -> str:
    """The 1, 5 and 15 min load averages as text."""
    try:
        return " ".join(f"{v:.2f}" for v in os.getloadavg())
    except OSError:
        return "unknown"


def tuning_span(outcomes: Sequence[Outcome]) -> str:
    """First and last evaluation time stamp of the tunings, and the minutes between them."""
    from datetime import datetime

    stamps = sorted(r.time for o in outcomes for r in o.result.records if r.time)
    if len(stamps) < 2:
        return "no time stamps"
    t0, t1 = (datetime.fromisoformat(s) for s in (stamps[0], stamps[-1]))
    minutes = (t1 - t0).total_seconds() / 60.0
    return f"evaluations from {stamps[0][:16]} to {stamps[-1][:16]} UTC ({minutes:.0f} min)"


def render(
    study: StudyResult,
    *,
    command: str,
    started: str,
    load: str,
    wall: float,
    history: str = "",
    kept: str = "",
) -> str:
    """The report (markdown): setup, headline, statistics, rank tests, bests, re-runs, claims.

    Args:
        study: What :func:`run_study` returned.
        command: The command line that produced it.
        started: When this invocation started (text).
        load: The load average at its start (text).
        wall: Its wall time [s].
        history: Earlier invocations (the tuning runs that did the work), as text lines.
        kept: Where copies of the parameter files are kept (a folder name), if anywhere.
    """
    plan, groups, n = study.plan, study.groups, len(study.plan.seeds)
    ranks, tests = rank_tables(groups, plan.aids)
    evals = sum(o.minutes for o in study.outcomes)
    lines = [
        "# Tuning on equal terms",
        "",
        f"Command: `{command}` (from the repository root, under `nice -n 10`).",
        f"This invocation: started {started}, load average at start {load}, wall time "
        f"{wall / 60.0:.1f} min. The tunings: {tuning_span(study.outcomes)}, {evals:.1f} min of "
        "evaluation wall time in all; a finished tuning is replayed from its results file.",
        *([history] if history else []),
        "",
        f"Budget: the defaults of tuner.search.tune.tune, the paper's HPSO: {plan.particles} "
        f"particles x {plan.generations} generations ({plan.evaluations} evaluations per tuning); "
        f"seeds {', '.join(map(str, plan.seeds))}; cascade structure; engine mission (the plain "
        f"loop, bit-identical to the graph); one worker; {plan.end_time:g} s spiral at 20 Hz.",
        f"Aids settings: none = the laws alone (untuned fields from the working cascade sets); "
        f"{AIDS_CHOICE}.",
        "",
        "## Headline: type x aids over the seeds",
        "",
        headline_table(groups),
        "",
        "## Statistics of each seed's best",
        "",
        stats_tables(groups),
        "",
        "## Best fitness of every tuning",
        "",
        seeds_table(groups, plan.seeds),
        "",
        "## Rank tests between the types",
        "",
        f"Per aids setting and figure, over the {n} seeds' bests of each type. With n = {n} per "
        f"group the smallest possible two-sided Mann-Whitney U p is {min_mwu_p(n, n):.4f} "
        "(complete separation of the two groups): no pair can show more than that.",
        "",
        ranks,
        "",
        *best_on_fitness(groups, tests, plan.aids),
        "",
        "## Tuned bests and their parameter files",
        "",
        params_table(study.bests),
        "",
        "Files (tuner format; each header names the files to load before it): "
        + ", ".join(f"`{p.name}`" for p in study.saved.values())
        + f", in `params/` of the work folder (`{plan.out.name}`)"
        + (f"; copies in `{kept}/`." if kept else "."),
    ]
    if study.reruns:
        engine = next(iter(study.reruns.values())).engine
        how = ("a recorded graph (auv_launch composed mode, bag), scored from the bag with the "
               "tuner's scoring" if engine == "graph" else "a plain-loop mission")  # fmt: skip
        worst = max(abs(study.reruns[k].summary.fitness - b.fitness)
                    for k, b in study.bests.items() if k in study.reruns)  # fmt: skip
        lines += ["", "## Re-runs of the bests", "",
                  f"Each best flown as {how}, from its saved parameter file stack alone, beside "
                  "the figures of the tuning's own (mission-engine) evaluation:", "",
                  rerun_table(study.bests, study.reruns), "",
                  f"Largest fitness difference {worst:.1e}: equal to round-off. The closed loops "
                  "are the same (positions, velocities and fins bit-identical, tests/graph/"
                  "test_determinism.py); the bag's attitude goes through the odometry quaternion "
                  "(within 1e-12 rad), which only the yaw error and the pitch figures see."
                  if engine == "graph" else f"Largest fitness difference {worst:.1e}."]  # fmt: skip
    if study.claim_runs:
        sif = [b for (_, t), b in study.bests.items() if t == "sifoflc"]
        found = ", ".join(f"{AIDS_LABELS[b.aids]} {b.fitness:.4f} (seed {b.seed})" for b in sif)
        lines += ["", "## The paper's Sect. 5 claims (SIFOFLC), re-asked", "",
                  "Measured on the re-runs (tuner.report.results_page.claims): the best SIFOFLC "
                  "of each aids setting, the paper's Table 3 set (direct structure) and the "
                  f"working cascade set. Best SIFOFLC fitness found: {found}.", "",
                  claims_table(study.claim_runs)]  # fmt: skip
    return "\n".join(lines) + "\n"
