"""The studies beyond the paper on the results page: which, how each is rerun, and its section.

Each study is a script under ``bench/`` that prints its tables (and writes them to its output
file under ``docs/stability_output/``). ``auv-tuner reproduce --studies`` reruns them
(:func:`run_studies`) before it writes the page; without ``--studies`` the page shows the output
files as they are, each with the command and the date it states. :func:`studies_markdown` turns
the output files into the page's sections, verbatim.
"""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Study:
    """One study: its title, its script and arguments, its output file, its cost."""

    title: str
    script: str
    args: tuple[str, ...]
    output: str
    minutes: float
    """Wall time on this project's 2-core machine [min], as measured when it was last run."""
    fenced: bool = False
    """Fixed-width text (shown in a code block) rather than markdown tables."""
    writes_output: bool = True
    """The script writes ``output`` itself (``--output``); else its stdout is saved there."""

    @property
    def command(self) -> str:
        """The shell command that reruns it."""
        return " ".join(("python", self.script, *self.args))


STUDIES = (
    Study(
        "Structural aids on every type (feed-forward, integral path)",
        "bench/study_aids.py", (), "docs/stability_output/study_aids.txt", 1.0,
        writes_output=False,
    ),
    Study(
        "Tuning on equal terms: every type, cascade with and without the aids, seeds 1-5",
        "bench/study_tuning.py", (), "docs/stability_output/study_tuning.txt", 110.0,
    ),
    Study(
        "The control rate: 20 to 1000 Hz, exact plant and Z_uuds = 0",
        "bench/study_control_rate.py",
        ("--rates", "20", "50", "100", "200", "1000", "--plants", "exact", "zuuds0",
         "--sets", "paper", "working", "aided", "--skip-linear"),
        "docs/stability_output/study_control_rate_issue12.txt", 6.0, fenced=True,
        writes_output=False,
    ),
    Study(
        "The control rate of the tuned bests (the equal-terms study's, without / with the aids)",
        "bench/study_control_rate.py",
        ("--rates", "20", "50", "100", "200", "1000", "--plants", "exact", "zuuds0",
         "--sets", "tuned", "tuned_aided", "--skip-linear"),
        "docs/stability_output/study_control_rate_tuned.txt", 8.0, fenced=True,
        writes_output=False,
    ),
    Study(
        "Sensors that lie: noise, bias, latency; tuning under noise",
        "bench/study_sensors.py",
        ("--tune", "sifoflc", "fopid", "ts_flc", "--output",
         "docs/stability_output/study_sensors.txt"),
        "docs/stability_output/study_sensors.txt", 27.0,
    ),
    Study(
        "Sensors that lie, on the tuned bests",
        "bench/study_sensors.py",
        ("--part1-sets", "tuned", "--tune", "--output",
         "docs/stability_output/study_sensors_tuned.txt"),
        "docs/stability_output/study_sensors_tuned.txt", 10.0,
    ),
)  # fmt: skip
"""The studies of the page, in its order (issue 12 of the project)."""


def studies_minutes(studies: tuple[Study, ...] = STUDIES) -> float:
    """Their total wall time [min] (for the announcement before a rerun)."""
    return sum(s.minutes for s in studies)


def run_studies(
    studies: tuple[Study, ...] = STUDIES,
    *,
    root: Path = ROOT,
    log: Callable[[str], None] = lambda line: print(line, file=sys.stderr),
) -> None:
    """Rerun each study's script with this interpreter from ``root``; its output file is
    rewritten (from the script's stdout when the script does not write it).

    Raises:
        RuntimeError: a study failed (its command and exit code).
    """
    for study in studies:
        log(f"study: {study.command} (about {study.minutes:.0f} min)")
        cmd = [sys.executable, study.script, *study.args]
        out = subprocess.run(cmd, cwd=root, capture_output=True, text=True, check=False)
        if out.returncode != 0:
            tail = "\n".join(out.stderr.splitlines()[-5:])
            raise RuntimeError(f"{study.command} failed (exit {out.returncode}):\n{tail}")
        if not study.writes_output:
            (root / study.output).write_text(
                f"command: {study.command}\n{out.stdout}", encoding="utf-8"
            )


def _tables_apart(text: str) -> str:
    """``text`` with a blank line before each markdown table that follows a line of prose."""
    out: list[str] = []
    for line in text.splitlines():
        if line.startswith("|") and out and out[-1].strip() and not out[-1].startswith("|"):
            out.append("")
        out.append(line)
    return "\n".join(out)


def studies_markdown(studies: tuple[Study, ...] = STUDIES, *, root: Path = ROOT) -> str:
    """The page's sections: per study its title, command and output file, verbatim."""
    parts = []
    for study in studies:
        path = root / study.output
        head = f"### {study.title}\n\n`{study.command}` (about {study.minutes:.0f} min), "
        if not path.is_file():
            parts.append(head + f"not run yet: `{study.output}` is missing.\n")
            continue
        text = path.read_text(encoding="utf-8").rstrip()
        body = f"```text\n{text}\n```" if study.fenced else _tables_apart(text)
        parts.append(head + f"output `{study.output}`:\n\n{body}\n")
    return "\n".join(parts)
