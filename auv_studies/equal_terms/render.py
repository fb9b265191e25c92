"""The tuning study's tables and its report (markdown), from a finished :class:`StudyResult`.

Headline, statistics of each seed's best, the raw fitness of every tuning, rank tests between
the types, the tuned bests with their parameters on the search box's bounds, the re-runs beside
the tunings' own figures, and the paper's Sect. 5 claims answered yes / no (:func:`render`).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence

from auv_control_node.registry import display_name
from auv_studies.equal_terms.plan import (
    AIDS_LABELS,
    FIGURES,
    Outcome,
    Rerun,
    StudyResult,
    best_of,
)
from auv_studies.equal_terms.stats import RankTests, Stats, describe, min_mwu_p, rank_tests
from tuner.report.results_page import table

AIDS_CHOICE = (
    "aids: feed-forward on and integral paths on the heading and cascade_depth stages, "
    "gains fixed from auv_control_node/params/aids.yaml for all three types (not searched): "
    "the searched dimensions stay each law's own (the same in both aids settings); FOPID keeps "
    "its own searched ki"
)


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
