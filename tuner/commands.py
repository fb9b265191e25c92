"""The ``auv-tuner`` subcommands: one keyword-argument function each, returning an exit code.

Project errors print ``error: ...`` (no traceback); ``--json`` prints the same result object as
the human-readable output.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib.resources
import json
import math
import signal
import sys
import threading
import time
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from auv_bag import BagError, TruncatedBagWarning
from auv_contract.errors import ConfigError
from auv_contract.paramspec import config_from_mapping
from auv_contract.yamlfile import parse_yaml
from auv_control_node.registry import CONTROLLER_TYPES
from auv_launch import GraphError, GraphStatus
from auv_launch.domains import allocate_domain
from auv_launch.launch import launch
from auv_score import ScoringOptions
from auv_score.bagdata import Gap, load_run, window_options
from auv_score.fitness import MetricsError
from auv_score.metrics import SignalError
from auv_score.run_status import RunStatus, run_status
from auv_score.summary import RunSummary, format_summary, summarize
from guidance_node.profiles import GuidanceConfig
from tuner.spiral_graph import spiral_dive_graph, with_live_view

PARAMS = importlib.resources.files("auv_control_node") / "params"
BAG_NAME = "spiral_dive.mcap"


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
    out: str = "bags",
    mode: str = "process",
    end_time: float = 300.0,
    name: str | None = None,
    plots: bool = True,
    as_json: bool = False,
    progress: bool = True,
    live: int | None = None,
) -> int:
    """Run the spiral dive as a ROS graph, record it, summarize it, plot it; with ``live`` (a TCP
    port) the live view for Foxglove runs in the graph, on 127.0.0.1:<live>."""
    if controller not in CONTROLLER_TYPES:
        print(
            f"error: unknown controller {controller!r}; known: {', '.join(CONTROLLER_TYPES)}",
            file=sys.stderr,
        )
        return 2
    try:
        param_file = Path(params) if params else default_param_file(controller, paper=paper)
        desc, overrides = spiral_dive_graph(controller, param_file, end_time)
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
        stamp = time.strftime("%Y%m%d-%H%M%S")
        run_dir = Path(out) / (name or f"{controller}_{param_file.stem}_{stamp}")
        run_dir.mkdir(parents=True, exist_ok=True)
        log = sys.stderr
        if not as_json:
            print(
                f"spiral dive: {controller}, parameters {param_file}, {mode} mode, "
                f"{end_time:.0f} s of sim time -> {run_dir}",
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
    except (ConfigError, GraphError, BagError, OSError) as err:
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
        "plots": [str(p) for p in pngs],
        "summary": summary.as_dict(),
        "gaps": [g.as_dict() for g in data.gaps],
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
    if data.gaps:
        return 1
    return 0 if result.ok else result.exit_code or 1


def load_profile(path: str) -> GuidanceConfig:
    """The reference profile of a guidance parameter file (``guidance_node/params/guidance.yaml``
    shape: one node entry with ``ros__parameters``; run settings such as ``time_mode`` ignored)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as err:
        raise ConfigError(f"{path}: cannot read profile file ({err.strerror or err})") from err
    doc = parse_yaml(text, where=str(path))  # YamlFileError is a ConfigError
    if not isinstance(doc, dict) or len(doc) != 1:
        raise ConfigError(f"{path}: expected exactly one node entry such as '/**:'")
    body = next(iter(doc.values()))
    params = body.get("ros__parameters") if isinstance(body, dict) else None
    if not isinstance(params, dict):
        raise ConfigError(f"{path}: no 'ros__parameters:' mapping")
    fields = {f.name for f in dataclasses.fields(GuidanceConfig)}
    return config_from_mapping(
        GuidanceConfig, {k: v for k, v in params.items() if k in fields}, source=path
    )


def strict_json(value: Any, **kwargs: Any) -> str:
    """JSON text without ``NaN``/``Infinity`` (not JSON; many parsers refuse them): non-finite
    floats become ``null``."""

    def clean(v: Any) -> Any:
        if isinstance(v, float):
            return v if math.isfinite(v) else None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, list | tuple):
            return [clean(x) for x in v]
        return v

    return json.dumps(clean(value), allow_nan=False, **kwargs)


@dataclasses.dataclass(frozen=True)
class _Scored:
    """One bag of ``score``: its summary and where its references came from, or the error."""

    bag: str
    summary: RunSummary | None = None
    references: str = ""
    reference_note: str = ""
    t_origin_ns: int = 0
    error: str = ""
    status: RunStatus | None = None
    gaps: tuple[Gap, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        if self.summary is None:
            return {"bag": self.bag, "summary": None, "error": self.error}
        return {
            "bag": self.bag,
            "summary": self.summary.as_dict(),
            "references": self.references,
            "reference_note": self.reference_note,
            "t_origin_ns": self.t_origin_ns,
            "run_status": dataclasses.asdict(self.status) if self.status else None,
            "gaps": [g.as_dict() for g in self.gaps],
        }


def score(
    *,
    bags: list[str],
    odom_topic: str = "/odom_ned",
    frame: str = "ned",
    reference_topic: str | None = "/guidance/reference",
    fins_topic: str | None = "/fins/state",
    profile: str | None = None,
    options: ScoringOptions | None = None,
    absolute_time: bool = False,
    as_json: bool = False,
    plot: str | None = None,
    allow_gaps: bool = False,
) -> int:
    """Score recorded bags with the paper's Eq. 12 (several bags side by side); with ``plot``,
    write each bag's run figures (trajectory, states, rates, fins, tracking errors vs time) as
    ``<plot>/<bag stem>_<figure>.png``.

    A bag whose odometry has gaps (ticks the recorder lost) is scored and listed with a
    ``gap: <topic> missing a .. b s (n ticks)`` line, and the exit code is 2 unless
    ``allow_gaps``.

    Times (``options.t0``/``t_end``, the profile) are relative to each bag's first odometry stamp
    unless ``absolute_time`` (then in the bag's clock, ``t0 = 0`` meaning the first stamp).
    """
    try:
        guidance = load_profile(profile) if profile else None
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    rows: list[_Scored] = []
    with warnings.catch_warnings():  # the table says which bags are truncated
        warnings.simplefilter("ignore", TruncatedBagWarning)
        for path in bags:
            try:
                data = load_run(
                    path, odom_topic=odom_topic, frame=frame, reference_topic=reference_topic,
                    fins_topic=fins_topic, profile=guidance, absolute_time=absolute_time,
                )  # fmt: skip
                window = window_options(data, options or ScoringOptions(), absolute=absolute_time)
                summary = summarize(data, options=window)
                rows.append(
                    _Scored(
                        path,
                        summary,
                        data.reference_source,
                        data.reference_note,
                        data.t_origin_ns,
                        status=run_status(path),
                        gaps=data.gaps,
                    )
                )
                if plot is not None:
                    from auv_score.plots import write_plots  # matplotlib only when asked

                    stem = str(Path(_label(path)).with_suffix("")).replace("/", "_")
                    for figure in write_plots(data, Path(plot), stem=stem, title=_label(path)):
                        print(f"wrote {figure}", file=sys.stderr)
            except (BagError, ValueError) as err:
                rows.append(_Scored(path, error=str(err)))
    if as_json:
        print(strict_json([r.as_dict() for r in rows], indent=2))
    else:
        print(_score_table(rows))
    gaps = any(r.gaps for r in rows)
    if gaps and not allow_gaps and not as_json:
        print(
            "error: bags with gaps are not complete runs (--allow-gaps to accept)", file=sys.stderr
        )
    return 0 if all(r.summary is not None for r in rows) and (allow_gaps or not gaps) else 2


def _reference_kind(source: str) -> str:
    return "profile" if source == "profile" else "resampled" if "resampled" in source else "topic"


def _score_table(rows: list[_Scored]) -> str:
    scored = [r for r in rows if r.summary is not None]
    ok = [(_label(r.bag), r.summary) for r in scored]
    lines = []
    if ok:
        keys = list(ok[0][1].metrics)
        width = max(12, *(len(p) for p, _ in ok))
        lines.append(" " * 22 + "".join(f"{p:>{width + 2}}" for p, _ in ok))
        for key in keys:
            lines.append(f"{key:22}" + "".join(f"{s.metrics[key]:>{width + 2}.4g}" for _, s in ok))
        for label, attr in (
            ("fitness (Eq. 12)", "fitness"),
            ("final depth err [m]", "final_depth_error_m"),
            ("final yaw err [deg]", "final_yaw_error_deg"),
            ("cruise speed [m/s]", "cruise_speed_mps"),
            ("peak |pitch| [deg]", "peak_abs_pitch_deg"),
            ("stern saturated [%]", "stern_saturated_pct"),
        ):
            lines.append(
                f"{label:22}" + "".join(f"{getattr(s, attr):>{width + 2}.4g}" for _, s in ok)
            )
        lines.append(
            f"{'references':22}"
            + "".join(f"{_reference_kind(r.references):>{width + 2}}" for r in scored)
        )
        trunc = [p for p, s in ok if s.truncated]
        if trunc:
            lines.append(f"truncated (scored on what they hold): {', '.join(trunc)}")
        lines += [
            f"warning: {_label(r.bag)}: the run faulted at t = {r.status.t:.2f} s "
            f"({r.status.message}); scored on the record up to the fault"
            for r in scored
            if r.status is not None and r.status.faulted
        ]
        lines += [
            f"references of {p}: {r.reference_note}" for (p, _), r in zip(ok, scored, strict=True)
        ]
        lines += [f"gap: {g} in {p}" for (p, _), r in zip(ok, scored, strict=True) for g in r.gaps]
    lines += [
        f"error: {r.error if r.bag in r.error else f'{r.bag}: {r.error}'}"
        for r in rows
        if r.summary is None
    ]
    return "\n".join(lines)


def _label(path: str) -> str:
    """A short column label: the bag's folder and name (run folders hold spiral_dive.mcap)."""
    p = Path(path)
    return f"{p.parent.name}/{p.name}" if p.parent.name else p.name


def bag_repair(*, source: str, output: str, as_json: bool = False) -> int:
    """Repair a killed recorder's bag into a new finished file (:func:`auv_bag.repair`)."""
    from auv_bag import repair

    try:
        report = repair(source, output)
    except (BagError, OSError) as err:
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


def scoring_options(**values: Any) -> ScoringOptions:
    """A :class:`ScoringOptions` from CLI values (``None`` = default)."""
    fields = {f.name for f in dataclasses.fields(ScoringOptions)}
    return ScoringOptions(**{k: v for k, v in values.items() if v is not None and k in fields})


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
) -> int:
    """Tune one controller type with the paper's HPSO over real graph runs (see tuner.search)."""
    from tuner.search.backends import BackendError
    from tuner.search.evaluate import EvaluationOptions
    from tuner.search.tune import TuneInterrupted
    from tuner.search.tune import tune as run_tune

    stem = name or f"{controller}_{structure}_seed{seed}"
    results = Path(out) / f"{stem}.jsonl"
    results.parent.mkdir(parents=True, exist_ok=True)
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

    print(
        f"HPSO: {controller} ({structure}), seed {seed}, {particles} particles x "
        f"{generations} generations, {workers} worker(s) [{backend}] -> {results}",
        file=log,
    )
    try:
        with _interrupt_on_sigterm():
            result = run_tune(
                controller, structure=structure, seed=seed, workers=workers,
                generations=generations, particles=particles, backend=backend, address=address,
                results_path=results, resume=resume, prune_bags=not keep_bags, end_time=end_time,
                progress=show, evaluation=EvaluationOptions(end_time=end_time, mode=mode),
            )  # fmt: skip
    except TuneInterrupted as err:
        print(f"interrupted after {err.evaluations} evaluations; resume with --resume", file=log)
        return 130
    except (ConfigError, ValueError, OSError, BackendError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(result.summary_path.read_text())
    print(f"best parameters: {result.params_path}\nconvergence:     {result.plot_path}")
    return 0
