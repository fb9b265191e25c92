"""``tune()``: the paper's HPSO tuning of one controller type over real graph runs (Sect. 4).

Loop: the optimizer proposes a generation (:class:`~tuner.search.hpso.Hpso`, seeded), the backend
evaluates its particles in parallel (:mod:`tuner.search.backends`, :func:`~tuner.search.evaluate.
evaluate`), each attempt is appended to the results file as it completes, the optimizer is told
the generation's fitness in particle order. With ``resume=True`` the file's header must match the
run's metric-set version (``evaluation.scoring.metric_set()``) and config; the stored fitnesses
are replayed (positions are checked bit for bit) and only the missing evaluations are run, so a
resumed run ends exactly where an uninterrupted one would.

Outputs next to ``results_path`` (``<stem>`` = its name without suffix): ``<stem>_best.yaml``
(controller parameter file, loads with :func:`auv_control_node.paramfile.load_param_file`),
``<stem>_convergence.png`` (best so far and generation mean, cf. paper Figs. 10-12),
``<stem>_summary.txt`` and the run folders ``<stem>_runs/g<gen>_p<particle>/a<attempt>/``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from auv_score import Metrics, MetricSet, fitness_terms
from tuner.errors import TunerError
from tuner.search.backends import Backend, make_backend
from tuner.search.evaluate import (
    ROBUST_FIELDS,
    EvaluationOptions,
    EvaluationTask,
    evaluate,
    graph_path,
    make_task,
    training_scenarios,
)
from tuner.search.hpso import GenerationRecord, Hpso, HpsoOptions
from tuner.search.results import (
    EvaluationRecord,
    ResultsError,
    ResultsFile,
    ResultsLog,
    tuner_version,
)
from tuner.search.space import DEPTH_NODE, HEADING_NODE, SearchSpace, build_space
from tuner.search.validate import Validation, format_scenarios, format_validation, validate

_logger = logging.getLogger("tuner.search")


class TuneInterrupted(TunerError, RuntimeError):
    """The run was interrupted (a signal to this process or to a graph); the results file is
    intact: resume it.

    Args:
        message: What happened.
        evaluations: Evaluations in the results file (replayed ones included).
        results_path: The results file to resume.
    """

    def __init__(self, message: str, *, evaluations: int, results_path: Path) -> None:
        super().__init__(message)
        self.evaluations, self.results_path = evaluations, results_path


@dataclass(frozen=True)
class Progress:
    """What the progress callback gets after each completed evaluation."""

    generation: int
    generations: int
    """Generations in the run, the initial swarm included (G + 1)."""
    evaluations: int
    """Evaluations done (replayed ones included)."""
    total: int
    best_fitness: float
    """Best fitness so far (+inf before the first)."""
    per_minute: float
    """Evaluations per minute in this session (wall clock)."""
    eta: float
    """Estimated time left [s] (NaN until the first evaluation of this session)."""
    record: EvaluationRecord


@dataclass(frozen=True)
class TuneResult:
    """The outcome of :func:`tune`."""

    best_params: dict[str, float]
    best_fitness: float
    best_position: tuple[float, ...]
    best_record: EvaluationRecord | None
    history: tuple[GenerationRecord, ...]
    records: tuple[EvaluationRecord, ...]
    """Every attempt, in file order."""
    space: SearchSpace
    results_path: Path
    params_path: Path
    plot_path: Path
    summary_path: Path
    replayed: int
    """Evaluations taken from the results file instead of being run."""
    validation: Validation | None = None
    """The best on the held-out scenarios and in the recorded graph (``held_out`` given)."""
    validation_path: Path | None = None
    """``<stem>_validation.txt`` (its table; ``.json`` beside it holds every record)."""


def initial_positions(
    space: SearchSpace, files: Sequence[str | Path], evaluation: EvaluationOptions
) -> np.ndarray:
    """A warm start: the position of each parameter file, loaded after the graph's own files of
    each controller node (as ``--params-file`` would), shape (len(files), D).

    Raises:
        ConfigError: a file does not load (naming it).
    """
    from auv_launch import load_description
    from tuner.mission import axis_setup_from_files

    desc = load_description(graph_path(evaluation))
    fixed = dict(space.fixed)
    rows = []
    for f in files:
        laws = {}
        for node, axis in ((HEADING_NODE, "heading"), (DEPTH_NODE, "depth")):
            run = {k.partition(".")[2]: v for k, v in fixed.items() if k.startswith(node + ".")}
            setup = axis_setup_from_files(*desc.node(node).param_files, f, **run)
            laws[node] = setup.law(axis)
        rows.append(space.position_of(laws))
    return np.array(rows).reshape(len(rows), len(space))


def run_config(
    space: SearchSpace,
    options: HpsoOptions,
    seed: int,
    evaluation: EvaluationOptions,
    initial: np.ndarray | None = None,
) -> dict[str, Any]:
    """The config stored in (and checked against) the results header; ``timeout`` is left out;
    a warm start's positions only when there is one (older files resume)."""
    ev = dataclasses.asdict(evaluation)
    ev.pop("timeout")
    defaults = EvaluationOptions()
    for name in ROBUST_FIELDS:  # beyond the paper: stored only when used (old files resume)
        if ev[name] == getattr(defaults, name):
            ev.pop(name)
    if evaluation.scenarios:  # the file's content, not only its name
        ev["scenarios_digest"] = _scenario_digest(evaluation.scenarios)
    config = {
        "version": tuner_version(),
        "seed": seed,
        "space": space.to_dict(),
        "hpso": dataclasses.asdict(options),
        "evaluation": ev,
    }
    if initial is not None and len(initial):
        config["initial"] = [[None if math.isnan(x) else float(x) for x in row] for row in initial]
    return config


def _scenario_digest(ref: str) -> str:
    """Digest of the scenarios a reference names (a changed file is another run)."""
    text = json.dumps([s.to_dict() for s in training_scenarios(ref)], sort_keys=True, default=float)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def tune(
    controller_type: str,
    *,
    structure: str = "direct",
    seed: int,
    workers: int = 1,
    generations: int = 20,
    particles: int = 10,
    backend: str = "local",
    address: str | None = None,
    results_path: str | Path,
    resume: bool = False,
    prune_bags: bool = True,
    end_time: float = 300.0,
    progress: Callable[[Progress], None] | None = None,
    options: HpsoOptions | None = None,
    evaluation: EvaluationOptions | None = None,
    aids: bool = False,
    robust_ranges: bool = False,
    filters: bool = False,
    damping: bool = False,
    initial: Sequence[str | Path] = (),
    held_out: str | None = None,
    validate_graph: bool = True,
) -> TuneResult:
    """Tune ``controller_type`` with the HPSO (defaults: the paper's 10 particles, 20 generations).

    Args:
        controller_type: A registered type (:data:`auv_control_node.registry.REGISTRY`), both axes.
        structure: Depth loop structure, ``direct`` (paper) or ``cascade``.
        seed: Seed of the optimizer (the same seed gives the same run, bit for bit).
        workers: Parallel evaluations (``local``: processes; ``dask`` local cluster: workers).
        generations: HPSO updates after the initial swarm (ignored if ``options`` is given).
        particles: Swarm size (ignored if ``options`` is given).
        backend: ``local`` | ``dask`` | ``inline``.
        address: Dask scheduler address (``None``: a local cluster on 127.0.0.1).
        results_path: The JSON-lines results file (see :mod:`tuner.search.results`).
        resume: Continue an existing results file (its metric set and config must match).
        prune_bags: Delete the bags of every evaluation but the best so far.
        end_time: Mission length [s] (replaces ``evaluation.end_time``).
        progress: Called after each completed evaluation with a :class:`Progress`.
        options: HPSO coefficients (default: the paper's, with ``particles``/``generations``).
        evaluation: Evaluation settings (engine, mode, penalty, timeouts, scoring; training
            scenarios, objective and aggregate of a robust tuning).
        aids: Also search the structural aids (:func:`~tuner.search.space.build_space`).
        robust_ranges: Widen the box as ``tuner/data/robust_ranges.yaml`` says.
        filters: Also search the measurement filters (``tuner/data/filter_ranges.yaml``).
        damping: Also search the gyro rate damping (``tuner/data/damping_ranges.yaml``).
        initial: Parameter files whose values start the first particles (a warm start,
            :func:`initial_positions`; stored in the results header).
        held_out: Re-run the best on these scenarios (a :mod:`tuner.scenarios` reference) and
            nominally in the plain loop and the recorded graph (:mod:`tuner.search.validate`);
            ``None``: no re-run.
        validate_graph: With ``held_out``: include the recorded-graph run.

    Raises:
        ResultsError: the results file exists (without ``resume``), was scored with another
            metric set, belongs to another config, or does not replay.
        TuneInterrupted: a graph run was interrupted by a signal, or this process was
            (``KeyboardInterrupt``: the workers are terminated first, see
            :meth:`~tuner.search.backends.LocalBackend.terminate`).
        BackendError: the backend cannot start or its workers keep dying.

    The ``local`` backend starts its workers with ``spawn``: a script calling :func:`tune` needs
    the usual ``if __name__ == "__main__":`` guard.
    """
    space = build_space(controller_type, structure=structure, aids=aids,
                        robust_ranges=robust_ranges, filters=filters,
                        damping=damping)  # fmt: skip
    opts = options or HpsoOptions(particles=particles, generations=generations)
    ev = dataclasses.replace(evaluation or EvaluationOptions(), end_time=end_time)
    path = Path(results_path)
    stem = path.parent / path.stem
    start = initial_positions(space, initial, ev) if initial else None
    config = run_config(space, opts, seed, ev, start)
    metric_set = ev.scoring.metric_set()
    session: _Session | None = None
    opt = Hpso(space.lower, space.upper, opts, seed=seed, initial=start)
    try:  # the backend first: one that cannot start leaves no results file behind
        with make_backend(backend, workers=workers, address=address) as pool:
            log = None
            if resume:
                out, log = ResultsFile.open(path, config, metric_set=metric_set.version)
            else:
                out = ResultsFile.create(path, config, metric_set=metric_set.version)
            session = _Session(space, opts, ev, out, log, Path(f"{stem}_runs"), progress)
            with out:
                while not opt.done:
                    session.evaluate_generation(opt, pool)
                    session.close_generation(opt, prune_bags)
    except KeyboardInterrupt:
        n = len(session.done) if session is not None else 0
        msg = f"interrupted after {n} evaluations; resume {path} with resume=True"
        raise TuneInterrupted(msg, evaluations=n, results_path=path) from None
    result = TuneResult(
        best_params=space.values(opt.best_position),
        best_fitness=opt.best_fitness,
        best_position=tuple(float(v) for v in opt.best_position),
        best_record=_best_record(session.done, opt),
        history=tuple(opt.history),
        records=tuple(session.records),
        space=space,
        results_path=path,
        params_path=Path(f"{stem}_best.yaml"),
        plot_path=Path(f"{stem}_convergence.png"),
        summary_path=Path(f"{stem}_summary.txt"),
        replayed=session.replayed,
    )
    write_param_file(result.params_path, space, result.best_position, seed=seed,
                     fitness=result.best_fitness, results=path,
                     label=fitness_label(ev))  # fmt: skip
    title = f"{controller_type} ({structure}), seed {seed}"
    plot_convergence(result.plot_path, result, title=title)
    text = format_summary(result, seed=seed, metric_set=metric_set)
    if held_out is not None and math.isfinite(result.best_fitness):
        check = validate(space, result.best_position, ev, Path(f"{stem}_validation_runs"),
                         held_out=held_out, graph=validate_graph)  # fmt: skip
        table = format_validation(check)
        vpath = Path(f"{stem}_validation.txt")
        vpath.write_text(table + "\n", encoding="utf-8")
        vpath.with_suffix(".json").write_text(
            json.dumps(check.as_dict(), indent=1, default=float) + "\n", encoding="utf-8"
        )
        result = dataclasses.replace(result, validation=check, validation_path=vpath)
        text += "\n\n" + table
    result.summary_path.write_text(text + "\n", encoding="utf-8")
    return result


class _Session:
    """The bookkeeping of one :func:`tune` call: records, replay, progress, pruning."""

    def __init__(
        self,
        space: SearchSpace,
        opts: HpsoOptions,
        ev: EvaluationOptions,
        out: ResultsFile,
        log: ResultsLog | None,
        runs_dir: Path,
        progress: Callable[[Progress], None] | None,
    ) -> None:
        self.space, self.opts, self.ev, self.out = space, opts, ev, out
        self.runs_dir, self.progress = runs_dir, progress
        self.records = list(log.evaluations) if log else []
        self.done = {(r.generation, r.particle): r for r in self.records if r.final}
        self.written = {int(g["generation"]): g for g in (log.generations if log else [])}
        self.replayed, self.fresh, self.t0 = len(self.done), 0, time.monotonic()
        self.total = opts.particles * (opts.generations + 1)

    def _tasks(self, g: int, x: np.ndarray) -> list[EvaluationTask]:
        """Tasks of the particles not in the file; stored ones must sit at the replayed position."""
        tasks = []
        for p in range(self.opts.particles):
            stored = self.done.get((g, p))
            if stored is None:
                tasks.append(make_task(g, p, x[p], self.space, self.ev, self.runs_dir))
            elif not np.array_equal(np.array(stored.position), x[p]):
                raise ResultsError(
                    f"{self.out.path}: generation {g} particle {p} was evaluated at "
                    f"{stored.position}, the optimizer replays {tuple(x[p])}; the file does not "
                    "replay"
                )
        return tasks

    def evaluate_generation(self, opt: Hpso, pool: Backend) -> None:
        """Evaluate the missing particles of the current generation, appending as they finish."""
        g = opt.generation
        for _, attempts in pool.run(evaluate, self._tasks(g, opt.ask())):
            for attempt in attempts:
                rec = self.out.append(attempt)  # stamped: the run's records carry their times
                self.records.append(rec)
                if not rec.ok:
                    first = rec.message.splitlines()[0] if rec.message else ""
                    _logger.warning("generation %d particle %d attempt %d: %s: %s",
                                    g, rec.particle, rec.attempt, rec.status, first)  # fmt: skip
            final = self.records[-1]  # the last attempt, as written
            if not final.final:
                raise TuneInterrupted(
                    f"{final.message}; resume {self.out.path} with resume=True",
                    evaluations=len(self.done), results_path=self.out.path,
                )  # fmt: skip
            self.done[(g, final.particle)] = final
            self.fresh += 1
            if self.progress is not None:
                self.progress(self._progress(g, final, opt))

    def close_generation(self, opt: Hpso, prune_bags: bool) -> None:
        """Tell the optimizer, check the replay against the file, write the generation line."""
        g = opt.generation
        finals = [self.done[(g, p)] for p in range(self.opts.particles)]
        gen = opt.tell([r.fitness for r in finals])
        scored = [r.fitness for r in finals if r.ok]
        stored = self.written.get(g)
        if stored is not None and stored["best_fitness"] != gen.best_fitness:
            raise ResultsError(
                f"{self.out.path}: generation {g} replays to best {gen.best_fitness!r}, the file "
                f"says {stored['best_fitness']!r}"
            )
        if stored is None:
            mean = float(np.mean(scored)) if scored else None
            self.out.append_generation(g, gen.best_fitness, gen.best_position, mean,
                                       len(finals) - len(scored))  # fmt: skip
        if prune_bags:
            keep = _best_record(self.done, opt)
            for rec in self.records:
                if rec.bag and (keep is None or rec.bag != keep.bag):
                    Path(rec.bag).unlink(missing_ok=True)

    def _progress(self, g: int, rec: EvaluationRecord, opt: Hpso) -> Progress:
        elapsed = time.monotonic() - self.t0
        rate = 60.0 * self.fresh / elapsed if elapsed > 0 else float("nan")
        best = min([opt.best_fitness, *(r.fitness for r in self.done.values())])
        left = (self.total - len(self.done)) * 60.0 / rate if rate > 0 else float("nan")
        return Progress(g, self.opts.generations + 1, len(self.done), self.total, best, rate,
                        left, rec)  # fmt: skip


def _best_record(
    done: dict[tuple[int, int], EvaluationRecord], opt: Hpso
) -> EvaluationRecord | None:
    """The final record at the swarm best S (earliest on ties, as the optimizer keeps it)."""
    target = opt.best_position
    for key in sorted(done):
        rec = done[key]
        if rec.fitness == opt.best_fitness and np.array_equal(np.array(rec.position), target):
            return rec
    return None


def fitness_label(evaluation: EvaluationOptions) -> str:
    """What a tuning's fitness is: ``Eq. 12 fitness``, or the robust objective and aggregate."""
    if evaluation.paper:
        return "Eq. 12 fitness"
    where = evaluation.scenarios or "the nominal run"
    return f"fitness ({evaluation.objective}, the {evaluation.aggregate} over {where})"


def write_param_file(
    path: Path,
    space: SearchSpace,
    position: tuple[float, ...],
    *,
    seed: int,
    fitness: float,
    results: Path,
    label: str = "Eq. 12 fitness",
) -> None:
    """Write the controller parameter file of ``position`` (``/**: ros__parameters:`` layout);
    ``label`` says what ``fitness`` is (:func:`fitness_label`)."""
    cascade = " + tuner/data/cascade_ranges.yaml" if space.structure == "cascade" else ""
    head = (
        f"# HPSO-tuned {space.controller_type} parameters ({space.structure} structure): paper\n"
        f"# Sect. 4.1 HPSO, Table A1 ranges{cascade}.\n"
        f"# Best {label} {fitness:.6g}, seed {seed}, results {results.name}.\n"
        "# Holds the tuned fields only; the tuning took the others from the graph's controller\n"
        "# files. Load it with --params-file on both controllers, after those files.\n"
    )
    body = yaml.safe_dump(
        {"/**": {"ros__parameters": space.ros_parameters(position)}},
        sort_keys=False,
        default_flow_style=False,
    )
    path.write_text(head + body, encoding="utf-8")


def _curves(result: TuneResult) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    finals = {(r.generation, r.particle): r for r in result.records if r.final}
    gens = np.array([h.generation for h in result.history])
    best = np.array([h.best_fitness for h in result.history])
    mean = []
    for g in gens:
        vals = [r.fitness for (gg, _), r in finals.items() if gg == g and r.ok]
        mean.append(np.mean(vals) if vals else np.nan)
    return gens, best, np.array(mean)


def plot_convergence(path: Path, result: TuneResult, *, title: str = "") -> None:
    """Best-so-far and generation-mean fitness vs generation as a PNG (Agg, no pyplot)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.ticker import MaxNLocator

    gens, best, mean = _curves(result)
    fig = Figure(figsize=(6.4, 4.0), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.plot(gens, best, "o-", label="best so far")
    ax.plot(gens, mean, "s--", alpha=0.7, label="generation mean (scored runs)")
    ax.set(
        xlabel="generation (0 = initial swarm)",
        ylabel="fitness F (Eq. 12)",
        title=f"HPSO convergence: {title}",
    )
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path)


def format_summary(result: TuneResult, *, seed: int, metric_set: MetricSet | None = None) -> str:
    """The text summary: best parameters, metrics of the best, per-generation table.

    ``metric_set``: the set the results were scored with (default: the packaged set).
    """
    r, sp = result, result.space
    finals = [x for x in r.records if x.final]
    bad = [x.status for x in finals if not x.ok]
    first = r.history[0].best_fitness if r.history else float("nan")
    lines = [
        f"HPSO tuning of {sp.controller_type}, {sp.structure} structure, seed {seed}",
        f"evaluations: {len(finals)} ({len(bad)} penalised"
        + (f": {', '.join(f'{bad.count(s)} {s}' for s in sorted(set(bad)))}" if bad else "")
        + f"), {len(r.records) - len(finals)} retried attempts, {r.replayed} replayed",
        f"results: {r.results_path}",
        f"best fitness: {r.best_fitness:.6g}"
        + (
            f" (generation {r.best_record.generation}, particle {r.best_record.particle})"
            if r.best_record
            else ""
        )
        + f"; best of the initial swarm {first:.6g} "
        f"({100.0 * (first - r.best_fitness) / first if first else 0.0:.1f} % lower)",
        f"parameters: {r.params_path}",
        "",
        f"{'parameter':48s} {'value':>12s}  range",
    ]
    for d, v in zip(sp.dimensions, r.best_position, strict=True):
        lines.append(f"{d.name:48s} {v:12.6g}  [{d.lo:g}, {d.hi:g}] {d.unit}".rstrip())
    if r.best_record is not None and r.best_record.summary.get("scenarios"):
        summ = r.best_record.summary
        title = (f"the best on its training scenarios: objective {summ.get('objective')}, "
                 f"fitness = the {summ.get('aggregate')} of the scores")  # fmt: skip
        lines += ["", *format_scenarios(summ, title)]
    if r.best_record is not None and r.best_record.metrics:
        m = Metrics(r.best_record.metrics, metric_set)
        x0 = m.metric_set.targets()
        terms = fitness_terms(m, x0)
        lines += ["", f"{'metric':14s} {'value':>12s} {'target':>8s} {'ln(1+x/x0)':>11s}"]
        for name, value in m.items():
            lines.append(f"{name:14s} {value:12.6g} {x0[name]:8g} {terms[name]:11.4f}")
    gens, best, mean = _curves(r)
    lines += ["", f"{'generation':>10s} {'best so far':>12s} {'mean (scored)':>14s} {'failed':>7s}"]
    for g, b, m_ in zip(gens, best, mean, strict=True):
        nfail = sum(1 for x in finals if x.generation == g and not x.ok)
        lines.append(f"{g:10d} {b:12.6g} {m_:14.6g} {nfail:7d}")
    return "\n".join(lines)
