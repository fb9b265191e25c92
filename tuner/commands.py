"""The ``auv-tuner`` subcommands: one keyword-argument function each, returning an exit code.

Project errors print ``error: ...`` (no traceback); ``--json`` prints the same result object as
the human-readable output. ``score`` is scoring's own command (:func:`auv_score.command.score`).
"""

from __future__ import annotations

import contextlib
import importlib.resources
import math
import signal
import sys
import threading
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from auv_contract.errors import AuvError, ConfigError
from auv_control_node.axis import STAGES
from auv_control_node.paramfile import flatten, load_param_file
from auv_control_node.registry import CONTROLLER_TYPES
from auv_control_node.swap import missing_fields, refusal
from auv_launch import GraphStatus
from auv_launch.domains import allocate_domain
from auv_launch.launch import launch
from auv_score.bagdata import load_run
from auv_score.command import strict_json
from auv_score.errors import MetricsError, SignalError
from auv_score.summary import format_summary, summarize
from tuner.errors import TunerError
from tuner.scenarios import resolve, resolve_one, scenario_run_overrides
from tuner.spiral_graph import spiral_dive_graph, with_live_view

PARAMS = importlib.resources.files("auv_control_node") / "params"
BAG_NAME = "spiral_dive.mcap"


def output_folder(path: str | Path, option: str) -> Path:
    """``path`` as a folder the command may write into (created if missing).

    Raises:
        TunerError: ``path`` exists and is not a folder, or cannot be created.
    """
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise TunerError(f"{option} {folder}: exists and is not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise TunerError(f"{option} {folder}: cannot create it ({err.strerror or err})") from err
    return folder


def check_controller_file(path: Path, controller: str) -> None:
    """Read a controller parameter file with the strict reader and check that ``controller`` is
    complete in it (every gain of every stage of its structure), as both controller nodes will.

    Raises:
        ConfigError: unreadable, not text, malformed YAML, a key given twice, an invalid value,
            or ``controller``'s gains not all given (naming the fields).
    """
    params = load_param_file(path)
    structure = params.get("structure", "direct")
    if structure not in ("direct", "cascade"):
        raise ConfigError(f"{path}: structure = {structure!r}; expected direct or cascade")
    given = set(flatten(params))
    for axis in ("heading", "depth"):
        missing = missing_fields(STAGES[(axis, structure if axis == "depth" else "direct")],
                                 controller, given)  # fmt: skip
        if missing:
            what = f"{path}: --controller {controller}"
            raise ConfigError(refusal(controller, missing, structure=structure, what=what))


def robust_param_file(controller: str) -> Path | None:
    """The shipped robust set of ``controller`` (``<type>_robust.yaml``: the robust tuning's best,
    complete when loaded after the graph's own controller files), if there is one."""
    robust = Path(str(PARAMS / f"{controller}_robust.yaml"))
    return robust if robust.is_file() else None


def run_params(
    controller: str, params: str | None, *, paper: bool, working: bool
) -> tuple[Path, bool]:
    """The parameter file the main job flies and whether it loads over the graph's own controller
    files: a given file (alone), the paper's Table 3 set, the working cascade set, or by default
    the shipped robust set (over the graph's files; the working set when there is none)."""
    if params:
        return Path(params), False
    robust = None if paper or working else robust_param_file(controller)
    if robust is not None:
        return robust, True
    return default_param_file(controller, paper=paper), False


def default_param_file(controller: str, *, paper: bool) -> Path:
    """The working parameter set of ``controller`` (``<type>_cascade.yaml``), or with ``paper``
    the paper's Table 3 set (``<type>.yaml``, direct structure)."""
    working = PARAMS / f"{controller}_cascade.yaml"
    chosen = PARAMS / f"{controller}.yaml" if paper or not working.is_file() else working
    return Path(str(chosen))


def _progress(end_time: float, stream: Any) -> Any:
    state = {"last": -1.0, "t0": time.monotonic()}
    tty = stream.isatty()

    def show(t: float, run_state: str) -> None:
        if not math.isfinite(t) or end_time <= 0:
            return
        pct = min(100.0, 100.0 * t / end_time)
        if not tty and pct - state["last"] < 10.0 and run_state == "running":
            return
        state["last"] = pct
        wall = time.monotonic() - state["t0"]
        line = (
            f"  sim t = {t:7.1f} / {end_time:.0f} s  ({pct:5.1f} %, {wall:6.1f} s wall) {run_state}"
        )
        stream.write(("\r" + line) if tty else line + "\n")
        stream.flush()

    return show


def run(
    *,
    controller: str = "sifoflc",
    params: str | None = None,
    paper: bool = False,
    working: bool = False,
    out: str = "bags",
    mode: str = "process",
    end_time: float = 300.0,
    name: str | None = None,
    plots: bool = True,
    as_json: bool = False,
    progress: bool = True,
    live: int | None = None,
    scenario: str | None = None,
) -> int:
    """Run the spiral dive as a ROS graph, record it, summarize it, plot it; with ``live`` (a TCP
    port) the live view for Foxglove runs in the graph, on 127.0.0.1:<live>; with ``scenario``
    (:func:`tuner.scenarios.resolve_one`) the simulator flies that off-nominal condition and the
    bag's ``auv_bag/run`` metadata record says which."""
    if controller not in CONTROLLER_TYPES:
        print(
            f"error: unknown controller {controller!r}; known: {', '.join(CONTROLLER_TYPES)}",
            file=sys.stderr,
        )
        return 2
    try:
        param_file, over_graph = run_params(controller, params, paper=paper, working=working)
        check_controller_file(param_file, controller)  # before any node starts
        desc, overrides = spiral_dive_graph(controller, param_file, end_time,
                                            over_graph_files=over_graph)  # fmt: skip
        live_note = ""
        if live is not None:
            from auv_view import ViewConfig, app_url, check_port, websocket_url  # foxglove-sdk

            host = ViewConfig().host
            check_port(host, live)  # ServerError (a ConfigError) before the graph starts
            desc, overrides = with_live_view(desc, overrides, port=live)
            live_note = (
                f"live view: open {websocket_url(host, live)} in Foxglove (Open connection), "
                f"or {app_url(host, live)}"
            )
        flown = resolve_one(scenario) if scenario else None
        stamp = time.strftime("%Y%m%d-%H%M%S")
        run_dir = output_folder(out, "--out") / (name or f"{controller}_{param_file.stem}_{stamp}")
        output_folder(run_dir, "--name")
        if flown is not None:
            overrides = {**overrides, **scenario_run_overrides(flown, run_dir)}
        log = sys.stderr
        if not as_json:
            print(
                f"spiral dive: {controller}, parameters {param_file}, {mode} mode, "
                f"{end_time:.0f} s of sim time"
                + (f", scenario {flown.name} ({flown.source})" if flown else "")
                + f" -> {run_dir}",
                file=log,
            )
        if live_note:
            from auv_view.layout import live_layout

            layout = run_dir / "foxglove_layout.json"
            layout.write_text(live_layout().to_json(), encoding="utf-8")
            print(f"{live_note}\n  Foxglove layout (import once): {layout}", file=log)
        from auv_launch.ros.monitor import StatusMonitor  # imports rclpy

        with allocate_domain() as lease:
            show = _progress(end_time, log) if progress else (lambda t, s: None)
            with StatusMonitor(lease.domain_id, show):
                result = launch(
                    desc, mode=mode, overrides=overrides, run_dir=run_dir, domain_id=lease.domain_id
                )
        if progress and log.isatty():
            log.write("\n")
        bag = run_dir / BAG_NAME
        if result.status in (GraphStatus.NODE_DIED, GraphStatus.TIMEOUT) or not bag.is_file():
            print(f"error: {result.summary}", file=sys.stderr)
            for line in result.cause():  # the failing node's own words, not a symptom
                print(f"  {line}", file=sys.stderr)
            return result.exit_code or 1
        data = load_run(bag)
        for gap in data.gaps:  # a run on part of the mission is no result
            print(f"error: {bag}: gap: {gap}", file=sys.stderr)
        unfinished = data.verdict is None or not data.verdict.finished
        if unfinished:  # nor is a run that faulted or whose end nobody saw
            why = data.verdict or "the bag carries no verdict: how the run ended is unknown"
            print(f"error: {bag}: the run did not finish: {why}", file=sys.stderr)
        try:
            summary = summarize(data)
        except (SignalError, MetricsError) as err:  # e.g. a run that faulted within T_w
            print(
                f"error: {bag}: cannot summarize the run ({result.summary}): {err}", file=sys.stderr
            )
            return result.exit_code or 2
        pngs = []
        if plots:
            from auv_score.plots import write_plots

            title = f"{controller} ({param_file.stem})"
            pngs = write_plots(data, run_dir, stem="spiral_dive", title=title)
    except (AuvError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    record = {
        "controller": controller,
        "param_file": str(param_file),
        "mode": mode,
        "graph_status": result.status.value,
        "graph_message": result.summary,
        "wall_time_s": result.wall_time,
        "bag": str(bag),
        "scenario": flown.to_dict() if flown is not None else None,
        "plots": [str(p) for p in pngs],
        "summary": summary.as_dict(),
        "gaps": [g.as_dict() for g in data.gaps],
        "verdict": data.verdict.as_dict() if data.verdict else None,
    }
    (run_dir / "summary.json").write_text(strict_json(record, indent=2))
    if as_json:
        print(strict_json(record, indent=2))
    else:
        print(
            format_summary(
                summary, title=f"{controller} spiral dive ({param_file.name}): {result.summary}"
            )
        )
        print(f"  bag                 {bag}")
        for png in pngs:
            print(f"  plot                {png}")
    if data.gaps or unfinished:
        return result.exit_code or 1
    return 0 if result.ok else result.exit_code or 1


def bag_repair(*, source: str, output: str, as_json: bool = False) -> int:
    """Repair a killed recorder's bag into a new finished file (:func:`auv_bag.repair`)."""
    from auv_bag import repair

    try:
        report = repair(source, output)
    except (AuvError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if as_json:
        print(strict_json(report.as_dict(), indent=2))
        return 0
    last = report.last_log_time_ns
    until = f"up to log time {last / 1e9:.3f} s" if last is not None else "no message"
    print(f"wrote {report.output}: {report.messages} messages ({until})")
    for topic, n in report.topics.items():
        print(f"  {topic:30} {n}")
    for line in report.lost or ("nothing lost",):
        print(f"lost: {line}" if report.lost else line)
    return 0


@contextlib.contextmanager
def _interrupt_on_sigterm() -> Iterator[None]:
    """SIGTERM and SIGINT raise ``KeyboardInterrupt`` once (the search then terminates its
    workers and says how far it got); further ones are ignored while it stops (main thread)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(_signum: int, _frame: object) -> None:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)
        raise KeyboardInterrupt

    old = {sig: signal.signal(sig, interrupt) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)


def tune(
    *,
    controller: str,
    structure: str = "direct",
    seed: int = 1,
    workers: int = 2,
    generations: int = 20,
    particles: int = 10,
    backend: str = "local",
    address: str | None = None,
    out: str = "bags/tuning",
    name: str | None = None,
    resume: bool = False,
    keep_bags: bool = False,
    end_time: float = 300.0,
    mode: str = "composed",
    progress: bool = True,
    engine: str = "graph",
    scenario: str | None = None,
    held_out: str | None = None,
    objective: str = "eq12",
    aggregate: str = "mean",
    cvar_fraction: float = 0.25,
    aids: bool = False,
    robust_ranges: bool = False,
    filters: bool = False,
    damping: bool = False,
    gain_check: bool = False,
    initial: Sequence[str] = (),
) -> int:
    """Tune one controller type with the paper's HPSO over real graph runs (see tuner.search);
    with ``scenario`` a robust tuning over that set, with ``held_out`` the best re-run there and
    in the recorded graph."""
    from auv_score.objectives import load_objectives
    from tuner.search.evaluate import EvaluationOptions
    from tuner.search.tune import TuneInterrupted
    from tuner.search.tune import tune as run_tune

    robust = f"_{objective}_{scenario}" if scenario or objective != "eq12" else ""
    extras = "".join(
        x for x, on in (("_aids", aids), ("_filters", filters), ("_damping", damping)) if on
    )
    stem = name or f"{controller}_{structure}{extras}{robust}_seed{seed}"
    try:
        results = output_folder(out, "--out") / f"{stem}.jsonl"
    except TunerError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    log = sys.stderr

    def show(p: Any) -> None:
        if not progress:
            return
        eta = f"{p.eta / 60:5.1f} min left" if math.isfinite(p.eta) else "   - min left"
        log.write(
            f"  gen {p.generation:2d}/{p.generations - 1}  eval {p.evaluations:3d}/"
            f"{p.total}  best {p.best_fitness:9.4f}  {p.per_minute:5.1f} eval/min  {eta}\n"
        )
        log.flush()

    training = f", scenarios {scenario} ({aggregate})" if scenario else ""
    print(
        f"HPSO: {controller} ({structure}{', aids searched' if aids else ''}), seed {seed}, "
        f"{particles} particles x {generations} generations, objective {objective}{training}, "
        f"{engine} engine, {workers} worker(s) [{backend}] -> {results}",
        file=log,
    )
    try:
        load_objectives().get(objective)  # an unknown objective: one error line, before any run
        if scenario:
            resolve(scenario)
        evaluation = EvaluationOptions(
            end_time=end_time,
            mode=mode,
            engine=engine,
            scenarios=scenario or "",
            objective=objective,
            aggregate=aggregate,
            cvar_fraction=cvar_fraction,
            gain_check=gain_check,
        )
        with _interrupt_on_sigterm():
            result = run_tune(
                controller, structure=structure, seed=seed, workers=workers,
                generations=generations, particles=particles, backend=backend, address=address,
                results_path=results, resume=resume, prune_bags=not keep_bags, end_time=end_time,
                progress=show, evaluation=evaluation, aids=aids, held_out=held_out,
                robust_ranges=robust_ranges, filters=filters, damping=damping, initial=initial,
            )  # fmt: skip
    except TuneInterrupted as err:
        print(f"interrupted after {err.evaluations} evaluations; resume with --resume", file=log)
        return 130
    except (AuvError, OSError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(result.summary_path.read_text())
    print(f"best parameters: {result.params_path}\nconvergence:     {result.plot_path}")
    return 0
