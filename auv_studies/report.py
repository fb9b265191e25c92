"""The studies page (``docs/studies.md``): which studies, how each is rerun, and its section.

Each study is a module of this package run as ``python -m auv_studies.<name>`` from the
repository root; it prints its tables (and writes them to its output file under
``docs/stability_output/``, or its stdout is saved there). :func:`studies_markdown` turns the
output files into the page's sections, verbatim, each with the command that reruns it;
:func:`run_studies` reruns chosen studies first. Paths are relative to ``root``, the current
directory unless given: nothing here looks for the checkout from where this file lies.
``python -m auv_studies`` (:func:`main`) is the command line.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

PAGE = "docs/studies.md"
"""Where the page is written, relative to the root [path]."""


@dataclass(frozen=True)
class Study:
    """One study: its name, title, module and arguments, its output file, its cost."""

    name: str
    """Short name on the command line (``python -m auv_studies --run NAME``)."""
    title: str
    module: str
    """The module run with ``python -m``, e.g. ``auv_studies.aids``."""
    args: tuple[str, ...]
    output: str
    """Its output file, relative to the root [path]."""
    minutes: float
    """Wall time on this project's 2-core machine [min], as measured when it was last run."""
    fenced: bool = False
    """Fixed-width text (shown in a code block) rather than markdown tables."""
    writes_output: bool = True
    """The module writes ``output`` itself; else its stdout is saved there."""

    @property
    def command(self) -> str:
        """The shell command that reruns it."""
        return " ".join(("python -m", self.module, *self.args))


STUDIES = (
    Study(
        "aids", "Structural aids on every type (feed-forward, integral path)",
        "auv_studies.aids", (), "docs/stability_output/study_aids.txt", 1.0,
        writes_output=False,
    ),
    Study(
        "tuning", "Tuning on equal terms: every type, cascade with and without the aids, seeds 1-5",
        "auv_studies.tuning", (), "docs/stability_output/study_tuning.txt", 110.0,
    ),
    Study(
        "control_rate", "The control rate: 20 to 1000 Hz, exact plant and Z_uuds = 0",
        "auv_studies.control_rate",
        ("--rates", "20", "50", "100", "200", "1000", "--plants", "exact", "zuuds0",
         "--sets", "paper", "working", "aided", "--skip-linear"),
        "docs/stability_output/study_control_rate_sets.txt", 6.0, fenced=True,
        writes_output=False,
    ),
    Study(
        "control_rate_tuned",
        "The control rate of the tuned bests (the equal-terms study's, without / with the aids)",
        "auv_studies.control_rate",
        ("--rates", "20", "50", "100", "200", "1000", "--plants", "exact", "zuuds0",
         "--sets", "tuned", "tuned_aided", "--skip-linear"),
        "docs/stability_output/study_control_rate_tuned.txt", 8.0, fenced=True,
        writes_output=False,
    ),
    Study(
        "sensors", "Sensors that lie: noise, bias, latency; tuning under noise",
        "auv_studies.sensors",
        ("--tune", "sifoflc", "fopid", "ts_flc", "--output",
         "docs/stability_output/study_sensors.txt"),
        "docs/stability_output/study_sensors.txt", 27.0,
    ),
    Study(
        "sensors_tuned", "Sensors that lie, on the tuned bests",
        "auv_studies.sensors",
        ("--part1-sets", "tuned", "--tune", "--output",
         "docs/stability_output/study_sensors_tuned.txt"),
        "docs/stability_output/study_sensors_tuned.txt", 10.0,
    ),
    Study(
        "quiet_starts",
        "Quiet warm starts of the robust tunings (accepted by the gain check, quiet in noise)",
        "auv_studies.quiet_starts", (), "docs/stability_output/study_quiet_starts.txt", 4.0,
        fenced=True, writes_output=False,
    ),
    Study(
        "verdict",
        "The verdict when the vehicle is not the model: paper-objective and robust tuning, "
        "judged on held-out scenarios (reduced: seeds 1-3, 10 x 20)",
        "auv_studies.verdict", ("--seeds", "1", "2", "3", "--ship"),
        "docs/stability_output/study_verdict.txt", 90.0,
    ),
)  # fmt: skip
"""The studies of the page, in its order."""


def studies_minutes(studies: Sequence[Study] = STUDIES) -> float:
    """Their total wall time [min] (for the announcement before a rerun)."""
    return sum(s.minutes for s in studies)


def choose(names: Sequence[str], studies: Sequence[Study] = STUDIES) -> tuple[Study, ...]:
    """The studies called ``names``, in the page's order.

    Raises:
        ValueError: an unknown name (the known ones in the message).
    """
    known = {s.name for s in studies}
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ValueError(f"unknown studies {unknown}; known: {', '.join(s.name for s in studies)}")
    return tuple(s for s in studies if s.name in names)


def run_studies(
    studies: Sequence[Study] = STUDIES,
    *,
    root: Path = Path(),
    log: Callable[[str], None] = lambda line: print(line, file=sys.stderr),
) -> None:
    """Rerun each study's module with this interpreter in ``root``; its output file is
    rewritten (from the module's stdout when the module does not write it).

    Raises:
        RuntimeError: a study failed (its command and exit code).
    """
    for study in studies:
        log(f"study: {study.command} (about {study.minutes:.0f} min)")
        cmd = [sys.executable, "-m", study.module, *study.args]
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


def studies_markdown(studies: Sequence[Study] = STUDIES, *, root: Path = Path()) -> str:
    """The page's sections: per study its title, command and output file, verbatim."""
    parts = []
    for study in studies:
        path = root / study.output
        head = f"## {study.title}\n\n`{study.command}` (about {study.minutes:.0f} min), "
        if not path.is_file():
            parts.append(head + f"not run yet: `{study.output}` is missing.\n")
            continue
        text = path.read_text(encoding="utf-8").rstrip()
        body = f"```text\n{text}\n```" if study.fenced else _tables_apart(text)
        parts.append(head + f"output `{study.output}`:\n\n{body}\n")
    return "\n".join(parts)


INTRO = (
    "Generated by `python -m auv_studies` from the studies' output files, run from the repository "
    "root. Each study is one module of the studies package `auv_studies/`; its output file is "
    "shown verbatim, with the command that wrote it. `python -m auv_studies` writes this page "
    "from the output files as they are; `--run NAME ...` or `--all` reruns studies first (their "
    "minutes are as measured when they were last run). The reproduction of the paper is on "
    "[the results page](results.md); the stability analysis behind the working sets is in "
    "[stability.md](stability.md).\n"
)


def page(studies: Sequence[Study] = STUDIES, *, root: Path = Path()) -> str:
    """The whole studies page (markdown)."""
    return f"# Beyond the paper: the studies\n\n{INTRO}\n{studies_markdown(studies, root=root)}"


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m auv_studies",
        description="Write the studies page (docs/studies.md) from the studies' output files; "
        "rerun chosen studies first. Paths are relative to --root (default: the current "
        "directory, i.e. run it from the repository root).",
    )
    which = p.add_mutually_exclusive_group()
    which.add_argument(
        "--run",
        nargs="+",
        metavar="NAME",
        default=[],
        help=f"rerun these studies first ({', '.join(s.name for s in STUDIES)})",
    )
    which.add_argument(
        "--all",
        action="store_true",
        help=f"rerun every study first (about {studies_minutes() / 60:.1f} h)",
    )
    p.add_argument("--list", action="store_true", help="list the studies and stop")
    p.add_argument("--root", type=Path, default=Path(), help="the repository root (default: .)")
    p.add_argument("--page", default=PAGE, help=f"the page, relative to the root (default {PAGE})")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m auv_studies``; returns the exit code."""
    args = _parser().parse_args(argv)
    if args.list:
        for s in STUDIES:
            print(f"{s.name:19} about {s.minutes:5.0f} min  {s.command}\n{'':19} -> {s.output}")
        return 0
    try:
        rerun = STUDIES if args.all else choose(args.run)
    except ValueError as exc:
        print(f"python -m auv_studies: {exc}", file=sys.stderr)
        return 2
    root = args.root
    if not any((root / s.output).is_file() for s in STUDIES) and not rerun:
        print(
            f"python -m auv_studies: no study output under {(root / 'docs').resolve()}: run it "
            "from the repository root or give --root",
            file=sys.stderr,
        )
        return 2
    if rerun:
        print(f"rerunning {len(rerun)} studies, about {studies_minutes(rerun):.0f} min",
              file=sys.stderr)  # fmt: skip
        run_studies(rerun, root=root)
    target = root / args.page
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(page(root=root), encoding="utf-8")
    print(f"wrote {target}", file=sys.stderr)
    return 0
