"""The score command: recorded bags in, the metric table (or ``--json``) out, an exit code.

:func:`score` is ``auv-score BAG...`` (and ``auv-tuner score``); :mod:`auv_score.cli` only parses
the command line. Project errors print ``error: ...`` (no traceback); ``--json`` prints the same
result rows as the table, as strict JSON (:func:`strict_json`).
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
import warnings
from pathlib import Path
from typing import Any

from auv_bag import TruncatedBagWarning
from auv_contract.errors import AuvError, ConfigError
from auv_contract.paramspec import config_from_mapping
from auv_contract.verdict import Verdict
from auv_contract.yamlfile import parse_yaml, read_text_file
from auv_score.bagdata import Gap, load_run, window_options
from auv_score.fitness import ScoringOptions
from auv_score.replay import DEFAULT_THRESHOLD_DEG, ReplayComparison, compare_replay
from auv_score.replay import format_comparison as format_replay
from auv_score.run_status import RunStatus, run_status
from auv_score.summary import RunSummary, summarize
from guidance_node.profiles import GuidanceConfig

__all__ = ["load_profile", "score", "strict_json"]


def load_profile(path: str) -> GuidanceConfig:
    """The reference profile of a guidance parameter file (``guidance_node/params/guidance.yaml``
    shape: one node entry with ``ros__parameters``; run settings such as ``time_mode`` ignored)."""
    text = read_text_file(path, what="profile file")  # YamlFileError: a ConfigError
    doc = parse_yaml(text, where=str(path))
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
    frame_note: str = ""
    verdict: Verdict | None = None
    out_of_line: tuple[int, int] = (0, -1)
    repaired: str = ""
    integrity: str = ""
    replay: ReplayComparison | None = None

    @property
    def unfinished(self) -> bool:
        """The bag says its run did not finish (fault, stopped, a dead node, a timeout)."""
        return self.verdict is not None and not self.verdict.finished

    def as_dict(self) -> dict[str, Any]:
        if self.summary is None:
            return {"bag": self.bag, "summary": None, "error": self.error}
        return {
            "bag": self.bag,
            "summary": self.summary.as_dict(),
            "references": self.references,
            "reference_note": self.reference_note,
            "frame": self.frame_note,
            "t_origin_ns": self.t_origin_ns,
            "run_status": dataclasses.asdict(self.status) if self.status else None,
            "verdict": self.verdict.as_dict() if self.verdict else None,
            "gaps": [g.as_dict() for g in self.gaps],
            "out_of_line": {"messages": self.out_of_line[0], "first_stamp_ns": self.out_of_line[1]},
            "repaired": self.repaired or None,
            "integrity": self.integrity,
            "replay": self.replay.as_dict() if self.replay is not None else None,
        }


def score(
    *,
    bags: list[str],
    odom_topic: str = "/odom_ned",
    frame: str | None = None,
    reference_topic: str | None = "/guidance/reference",
    fins_topic: str | None = "/fins/state",
    profile: str | None = None,
    options: ScoringOptions | None = None,
    absolute_time: bool = False,
    as_json: bool = False,
    plot: str | None = None,
    allow_gaps: bool = False,
    allow_unfinished: bool = False,
    replay_threshold: float = DEFAULT_THRESHOLD_DEG,
) -> int:
    """Score recorded bags with the paper's Eq. 12 (several bags side by side); with ``plot``,
    write each bag's run figures (trajectory, states, rates, fins, tracking errors vs time) as
    ``<plot>/<bag stem>_<figure>.png``.

    A bag whose odometry has gaps (ticks the recorder lost) is scored and listed with a
    ``gap: <topic> missing a .. b s (n ticks)`` line, and the exit code is 2 unless
    ``allow_gaps``. A bag whose verdict says the run did not finish (a fault, a stopped
    recording, a dead node, a timeout: :mod:`auv_contract.verdict`) is scored and listed with an
    ``unfinished:`` line naming why and when, and the exit code is 2 unless ``allow_unfinished``;
    a bag without a verdict gets a ``note:`` line (how its run ended is unknown). Each bag's
    integrity line says how far its bytes were verified (MCAP: chunk CRCs; sqlite3: cannot be).
    An open-loop replay bag (``auv-tuner replay``) also gets its replayed
    against recorded commands per fin (:mod:`auv_score.replay`; ``replay_threshold`` [deg]).

    Times (``options.t0``/``t_end``, the profile) are relative to each bag's first odometry stamp
    unless ``absolute_time`` (then in the bag's clock, ``t0 = 0`` meaning the first stamp).
    """
    opts = options if options is not None else ScoringOptions()
    try:
        guidance = load_profile(profile) if profile else None
        opts.metric_set()  # a bad metric file is one error, not one per bag
        if plot is not None and Path(plot).exists() and not Path(plot).is_dir():
            raise ConfigError(f"--plot {plot}: exists and is not a folder")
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
                window = window_options(data, opts, absolute=absolute_time)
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
                        verdict=data.verdict,
                        out_of_line=data.out_of_line,
                        repaired=data.repaired,
                        integrity=data.integrity,
                        frame_note=data.frame.note if data.frame else "",
                        replay=compare_replay(path, threshold_deg=replay_threshold),
                    )
                )
                if plot is not None:
                    from auv_score.plots import write_plots  # matplotlib only when asked

                    stem = str(Path(_label(path)).with_suffix("")).replace("/", "_")
                    for figure in write_plots(data, Path(plot), stem=stem, title=_label(path)):
                        print(f"wrote {figure}", file=sys.stderr)
            except (AuvError, OSError) as err:
                rows.append(_Scored(path, error=str(err)))
    if as_json:
        print(strict_json([r.as_dict() for r in rows], indent=2))
    else:
        print(_score_table(rows))
    gaps = any(r.gaps for r in rows)
    unfinished = any(r.unfinished for r in rows)
    if gaps and not allow_gaps and not as_json:
        print(
            "error: bags with gaps are not complete runs (--allow-gaps to accept)", file=sys.stderr
        )
    if unfinished and not allow_unfinished and not as_json:
        print(
            "error: bags of runs that did not finish are not complete runs (--allow-unfinished "
            "to accept)",
            file=sys.stderr,
        )
    refused = (gaps and not allow_gaps) or (unfinished and not allow_unfinished)
    return 0 if all(r.summary is not None for r in rows) and not refused else 2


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
        for (label, _), r in zip(ok, scored, strict=True):
            if r.repaired:
                lines.append(f"repaired: {label}: rewritten by auv_bag.repair; lost: {r.repaired}")
            if r.verdict is None:
                lines.append(
                    f"note: {label} carries no verdict (a killed recorder, another stack's bag): "
                    "how its run ended is unknown"
                )
            elif r.unfinished:
                lines.append(
                    f"unfinished: {label}: {r.verdict}; scored on the record it holds, not a "
                    "complete run"
                )
            if r.out_of_line[0]:
                lines.append(
                    f"note: {label}: {r.out_of_line[0]} odometry message(s) out of line with the "
                    f"simulator's ticks (first stamped {r.out_of_line[1] / 1e9:.3f} s) left out"
                )
            if r.integrity.startswith("sqlite3") or "cannot be verified" in r.integrity:
                lines.append(f"integrity: {label}: {r.integrity}")
        lines += _input_notes(ok, scored)
        lines += [f"gap: {g} in {p}" for (p, _), r in zip(ok, scored, strict=True) for g in r.gaps]
        for (p, _), r in zip(ok, scored, strict=True):
            lines += format_replay(r.replay, p) if r.replay is not None else []
    lines += [
        f"error: {r.error if r.bag in r.error else f'{r.bag}: {r.error}'}"
        for r in rows
        if r.summary is None
    ]
    return "\n".join(lines)


def _input_notes(ok: list[tuple[str, RunSummary]], scored: list[_Scored]) -> list[str]:
    """How each bag was read: its odometry's frame convention and its references (a warning
    when they are the built-in profile, not the bag's)."""
    lines = []
    for (label, _), r in zip(ok, scored, strict=True):
        if r.frame_note:
            lines.append(f"frames of {label}: {r.frame_note}")
        lines.append(f"references of {label}: {r.reference_note}")
        if r.references == "profile":
            lines.append(
                f"warning: {label}: scored against the built-in reference profile, not "
                "references from the bag (--reference-topic TOPIC for the bag's, --profile FILE "
                "for another mission)"
            )
    return lines


def _label(path: str) -> str:
    """A short column label: the bag's folder and name (run folders hold spiral_dive.mcap)."""
    p = Path(path)
    return f"{p.parent.name}/{p.name}" if p.parent.name else p.name
