"""The tuner's append-only results file: one JSON object per line, flushed as it is written.

Line kinds (``"kind"``):

* ``header`` - the first line: format, tuner version, the ``metric_set`` version the fitnesses
  were scored with (:attr:`auv_score.MetricSet.version`), the run ``config`` (tuner version,
  seed, search space with the controller type and structure, HPSO options, evaluation options but
  the wall-clock timeout) and its SHA-256. A resume (or a replay) refuses a file of another
  metric set, naming both versions, and a file whose config differs from the new run's (another
  version included), naming the differing keys.
* ``evaluation`` - one evaluation attempt: generation, particle, attempt (1, 2 after a retry),
  ``final`` (the attempt whose fitness the optimizer got), parameters (override key -> value),
  the exact position, every metric of the metric set (``null`` if the run failed), fitness,
  status, message, bag path, wall time [s], headline summary figures and a UTC time stamp.
* ``generation`` - written after the optimizer has been told a whole generation: best fitness so
  far and its position, generation mean; a resume checks its replay against these.

Floats are written with ``repr`` precision (JSON round-trips them exactly), so replaying the stored
fitnesses reproduces the optimizer bit for bit. A line cut short by a crash is ignored by
:func:`read_results` and cut off by :meth:`ResultsFile.open`, never silently merged.
"""

from __future__ import annotations

import datetime as dt
import hashlib
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, TextIO

from tuner.errors import TunerError

FORMAT = "remus-tuner-results/1"
NO_METRIC_SET = "none (a header without a metric-set version)"
"""What :attr:`ResultsLog.metric_set` says for a file written before metric-set versions."""


class ResultsError(TunerError, ValueError):
    """A results file that cannot be read, belongs to another config, or does not replay."""


def tuner_version() -> str:
    """The installed project version (``remus-spiral-autopilot``), or ``"unknown"``."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("remus-spiral-autopilot")
    except PackageNotFoundError:
        return "unknown"


def _now() -> str:
    return dt.datetime.now(dt.UTC).isoformat(timespec="milliseconds")


def _plain(value: Any) -> Any:
    """JSON-ready data: tuples -> lists, numpy scalars -> floats (via a JSON round trip)."""
    return json.loads(json.dumps(value, default=float))


def config_hash(config: Mapping[str, Any]) -> str:
    """SHA-256 of the canonical JSON of ``config``."""
    text = json.dumps(_plain(config), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


@dataclass(frozen=True)
class EvaluationRecord:
    """One evaluation attempt of one particle (an ``evaluation`` line)."""

    generation: int
    particle: int
    attempt: int
    final: bool
    status: str
    """``ok`` | ``diverged`` | ``failed`` | ``timeout`` | ``interrupted`` | ``refused``."""
    fitness: float
    """Eq. 12 fitness, or the penalty when the run did not give one."""
    params: dict[str, float]
    position: tuple[float, ...]
    metrics: dict[str, float] | None = None
    message: str = ""
    bag: str | None = None
    wall_time: float = 0.0
    """Wall-clock time of the attempt [s]."""
    summary: dict[str, Any] = field(default_factory=dict)
    time: str = ""

    @property
    def ok(self) -> bool:
        """The run finished and was scored (no penalty)."""
        return self.status == "ok"

    def to_line(self) -> str:
        """The JSON line (no newline)."""
        data = {"kind": "evaluation", **asdict(self)}
        data["time"] = self.time or _now()
        return json.dumps(_plain(data), allow_nan=False)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> EvaluationRecord:
        """Parse an ``evaluation`` line's object."""
        try:
            return cls(
                generation=int(data["generation"]),
                particle=int(data["particle"]),
                attempt=int(data["attempt"]),
                final=bool(data["final"]),
                status=str(data["status"]),
                fitness=float(data["fitness"]),
                params=dict(data["params"]),
                position=tuple(float(x) for x in data["position"]),
                metrics=data.get("metrics"),
                message=str(data.get("message", "")),
                bag=data.get("bag"),
                wall_time=float(data.get("wall_time", 0.0)),
                summary=dict(data.get("summary") or {}),
                time=str(data.get("time", "")),
            )
        except (KeyError, TypeError, ValueError) as err:
            raise ResultsError(f"malformed evaluation record ({err!r}): {dict(data)}") from err


@dataclass
class ResultsLog:
    """Everything a results file holds."""

    path: Path
    header: dict[str, Any]
    evaluations: list[EvaluationRecord]
    generations: list[dict[str, Any]]
    truncated: bool = False
    """The last line was cut short (ignored)."""

    @property
    def config(self) -> dict[str, Any]:
        """The run config of the header."""
        return self.header.get("config", {})

    @property
    def metric_set(self) -> str:
        """The metric-set version the file's fitnesses were scored with."""
        return str(self.header.get("metric_set") or NO_METRIC_SET)

    def finals(self) -> dict[tuple[int, int], EvaluationRecord]:
        """``{(generation, particle): final record}`` (a later final record wins)."""
        return {(r.generation, r.particle): r for r in self.evaluations if r.final}


def read_results(path: str | Path) -> ResultsLog:
    """Read a results file.

    Raises:
        ResultsError: missing file, no header, or a malformed line other than a cut-off last one.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        why = err.strerror or err if isinstance(err, OSError) else f"not UTF-8 text: {err.reason}"
        raise ResultsError(f"{path}: cannot read results file ({why})") from err
    lines = text.split("\n")
    truncated = bool(lines[-1])  # a complete file ends with "\n"
    complete = lines[:-1]
    objects = []
    for number, line in enumerate(complete, start=1):
        try:
            objects.append(json.loads(line))
        except json.JSONDecodeError as err:
            raise ResultsError(f"{path}:{number}: not a JSON line ({err})") from err
    if not objects or objects[0].get("kind") != "header":
        raise ResultsError(f"{path}: the first line is not a results header")
    header = objects[0]
    if header.get("format") != FORMAT:
        raise ResultsError(f"{path}: format {header.get('format')!r}, expected {FORMAT!r}")
    evaluations = [
        EvaluationRecord.from_dict(o) for o in objects[1:] if o.get("kind") == "evaluation"
    ]
    generations = [o for o in objects[1:] if o.get("kind") == "generation"]
    return ResultsLog(path, header, evaluations, generations, truncated)


def check_metric_set(log: ResultsLog, metric_set: str) -> None:
    """Refuse a results file scored with another metric set than ``metric_set`` (a version).

    Raises:
        ResultsError: one line naming the file and both versions.
    """
    if log.metric_set != metric_set:
        raise ResultsError(
            f"{log.path}: scored with metric set {log.metric_set}, this run scores with "
            f"{metric_set}; refusing to resume or replay it (use another results file)"
        )


def config_differences(a: Mapping[str, Any], b: Mapping[str, Any], prefix: str = "") -> list[str]:
    """Dotted keys whose values differ between two configs (plain data)."""
    out = []
    for key in sorted(set(a) | set(b)):
        name = f"{prefix}{key}"
        va, vb = a.get(key), b.get(key)
        if isinstance(va, Mapping) and isinstance(vb, Mapping):
            out += config_differences(va, vb, f"{name}.")
        elif va != vb:
            out.append(f"{name} ({va!r} != {vb!r})")
    return out


class ResultsFile:
    """An open results file for appending (use :meth:`create` or :meth:`open`)."""

    def __init__(self, path: Path, stream: TextIO) -> None:
        self.path, self._stream = path, stream

    @classmethod
    def create(cls, path: str | Path, config: Mapping[str, Any], *, metric_set: str) -> ResultsFile:
        """Start a new file with the header line (``metric_set``: the metric-set version).

        Raises:
            ResultsError: the file exists and is not empty (resume it or pick another path).
        """
        path = Path(path)
        if path.exists() and path.stat().st_size > 0:
            raise ResultsError(f"{path}: results file exists; resume it or choose another path")
        path.parent.mkdir(parents=True, exist_ok=True)
        out = cls(path, path.open("w", encoding="utf-8"))
        plain = _plain(config)
        header = {
            "kind": "header",
            "format": FORMAT,
            "version": tuner_version(),
            "metric_set": metric_set,
            "config": plain,
            "config_hash": config_hash(plain),
            "created": _now(),
        }
        out._write(json.dumps(header, allow_nan=False))
        return out

    @classmethod
    def open(
        cls, path: str | Path, config: Mapping[str, Any], *, metric_set: str
    ) -> tuple[ResultsFile, ResultsLog]:
        """Reopen a file to resume: check its metric set and config, cut a torn last line, append.

        Raises:
            ResultsError: unreadable file, another metric-set version than ``metric_set``, or a
                config different from ``config``.
        """
        log = read_results(path)
        check_metric_set(log, metric_set)
        plain = _plain(config)
        if log.config != plain:
            diff = config_differences(log.config, plain)
            raise ResultsError(
                f"{log.path}: written by a different configuration; refusing to resume. "
                f"Differences (file != now): {'; '.join(diff)}"
            )
        if log.truncated:
            data = log.path.read_bytes()
            with log.path.open("r+b") as f:
                f.truncate(data.rfind(b"\n") + 1)
        return cls(log.path, log.path.open("a", encoding="utf-8")), log

    def _write(self, line: str) -> None:
        self._stream.write(line + "\n")
        self._stream.flush()
        os.fsync(self._stream.fileno())

    def append(self, record: EvaluationRecord) -> EvaluationRecord:
        """Append one evaluation attempt (flushed and synced).

        Returns:
            The record as written: stamped with the time of writing if it had none.
        """
        stamped = record if record.time else replace(record, time=_now())
        self._write(stamped.to_line())
        return stamped

    def append_generation(
        self,
        generation: int,
        best_fitness: float,
        best_position: Sequence[float],
        mean_fitness: float | None,
        failed: int,
    ) -> None:
        """Append a generation summary line (``mean_fitness``: of the scored runs, or None)."""
        data = {
            "kind": "generation",
            "generation": generation,
            "best_fitness": best_fitness,
            "best_position": [float(x) for x in best_position],
            "mean_fitness": mean_fitness,
            "failed": failed,
            "time": _now(),
        }
        self._write(json.dumps(_plain(data), allow_nan=False))

    def close(self) -> None:
        """Close the file."""
        self._stream.close()

    def __enter__(self) -> ResultsFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
