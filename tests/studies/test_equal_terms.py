"""The equal-terms tuning study (auv_studies.equal_terms): statistics, rank tests, the tables, and
a tiny study end to end (HPSO 2 particles x 1 generation, 2 seeds, 20 s missions, plain loop)."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import pytest

from auv_control_node.paramfile import load_param_file
from auv_studies.equal_terms.plan import AIDS, Outcome, StudyPlan, best_of, group, run_study
from auv_studies.equal_terms.render import (
    best_on_fitness,
    claim_verdicts,
    headline_table,
    params_table,
    rank_tables,
    render,
    stats_tables,
)
from auv_studies.equal_terms.stats import describe, min_mwu_p, rank_tests
from tuner.search.results import read_results
from tuner.search.space import build_space


def test_describe_gives_median_extremes_and_linear_quartiles():
    s = describe([5.0, 1.0, 4.0, math.nan, 2.0, 3.0])  # NaN dropped
    assert (s.n, s.median, s.min, s.max, s.q1, s.q3, s.iqr) == (5, 3.0, 1.0, 5.0, 2.0, 4.0, 2.0)
    s = describe([4.0, 1.0, 2.0, 3.0])
    assert (s.median, s.q1, s.q3) == (2.5, 1.75, 3.25)
    empty = describe([math.nan])
    assert empty.n == 0 and math.isnan(empty.median) and math.isnan(empty.iqr)


def test_smallest_two_sided_mann_whitney_p():
    assert min_mwu_p(5, 5) == pytest.approx(2.0 / 252.0)
    assert round(min_mwu_p(5, 5), 4) == 0.0079
    assert min_mwu_p(2, 2) == pytest.approx(1.0 / 3.0)
    assert min_mwu_p(1, 1) == 1.0


def test_rank_tests_on_separated_and_identical_groups():
    groups = {"a": [1.0, 2, 3, 4, 5], "b": [6.0, 7, 8, 9, 10], "c": [11.0, 12, 13, 14, 15]}
    rt = rank_tests(groups)
    assert rt.h == pytest.approx(12.5)  # 12 / (15 * 16) * (15^2 + 40^2 + 65^2) / 5 - 3 * 16
    assert rt.p == pytest.approx(math.exp(-12.5 / 2.0))  # chi-square with 2 degrees of freedom
    assert [(p.a, p.b) for p in rt.pairs] == [("a", "b"), ("a", "c"), ("b", "c")]
    for pair in rt.pairs:  # complete separation: the exact test's floor, U of the lower group 0
        assert pair.p == pytest.approx(min_mwu_p(5, 5)) and pair.u == 0.0
    assert rank_tests({"a": [3.0, 1, 2], "b": [2.0, 3, 1]}).pairs[0].p == pytest.approx(1.0)
    same = rank_tests({"a": [1.0, 1.0], "b": [1.0, 1.0]})
    assert math.isnan(same.h) and math.isnan(same.p)


def _fake(aids: str, type_name: str, seed: int, fitness: float) -> Outcome:
    figures = {"fitness": fitness, "rms_depth_error_last200_m": fitness / 100.0,
               "rms_yaw_error_last200_deg": fitness / 10.0, "peak_abs_pitch_deg": 5.0,
               "stern_saturated_pct": 0.0}  # fmt: skip
    return Outcome(aids, type_name, seed, fitness, figures, result=None)  # type: ignore[arg-type]


def _fakes() -> list[Outcome]:
    base = {"sifoflc": 1.0, "fopid": 6.0, "ts_flc": 11.0}
    out = [_fake(a, t, s, base[t] + s - 1) for a in AIDS for t in base for s in range(1, 6)]
    # with aids, FOPID lowest: 0.5 .. 4.5
    return [_fake(o.aids, o.type_name, o.seed, o.fitness - 5.5)
            if (o.aids, o.type_name) == ("aids", "fopid") else o for o in out]  # fmt: skip


def test_rank_tables_and_the_best_on_fitness_answer_are_wired_to_the_groups():
    groups = group(list(reversed(_fakes())))
    assert list(groups)[:3] == [("none", "sifoflc"), ("none", "fopid"), ("none", "ts_flc")]
    assert [o.seed for o in groups[("none", "fopid")]] == [1, 2, 3, 4, 5]
    text, tests = rank_tables(groups, AIDS)
    rt = tests[("none", "fitness")]
    assert rt.h == pytest.approx(12.5) and rt.sizes == {"SIFOFLC": 5, "FOPID": 5, "T-S FLC": 5}
    assert "| none | fitness | 12.5 | 0.0019 | SIFOFLC vs FOPID: U 0, p 0.0079;" in text
    assert tests[("aids", "fitness")].h < 12.5  # FOPID overlaps SIFOFLC with aids
    lines = best_on_fitness(groups, tests, AIDS)
    assert lines[0].startswith("* without aids: SIFOFLC best on fitness? on the best of seeds: yes")
    assert "on the best of seeds: no (FOPID 0.500 < SIFOFLC 1.000" in lines[1]
    assert best_of(groups[("aids", "fopid")]).seed == 1


def test_headline_and_statistics_tables_show_median_best_and_iqr():
    groups = group(_fakes())
    head = headline_table(groups)
    # SIFOFLC without aids: fitness 1..5 -> median 3, best 1 (seed 1), depth RMS median 0.03
    assert "| SIFOFLC | none | 5 | 3 | 1 | 1 | 0.03 | 0.01 | 0.3 | 0.1 | 0 of 5 |" in head
    stuck = [_fake("none", "fopid", 1, 9.0)]
    stuck[0].figures["stern_saturated_pct"] = 97.0
    assert "| 1 of 1 |" in headline_table(group(stuck))
    stats = stats_tables(groups)
    assert "| T-S FLC | none | 5 | 13 | 11 | 15 | 2 | 12 - 14 |" in stats
    assert stats.count("**") == 2 * 5  # one table per figure


def test_params_table_names_the_values_on_a_bound_of_the_box():
    space = build_space("ts_flc", structure="cascade")  # heading [0, 150], depth [-2, 0], pitch
    result = SimpleNamespace(space=space, best_position=(149.0, -1.0, -150.0))
    best = Outcome("aids", "ts_flc", 3, 7.5, {}, result)  # type: ignore[arg-type]
    text = params_table({("aids", "ts_flc"): best})
    assert "heading.r 149, cascade_depth.r -1, cascade_pitch.r -150 |" in text
    assert text.endswith("| heading.r (hi), cascade_pitch.r (lo) |")


def test_claim_verdicts_answer_with_the_number():
    c = {"depth error within 0.01 m from [s]": 5.5, "abs(depth error) at 7 s [m]": 0.003,
         "max abs(yaw error) [deg]": 0.4, "yaw error within 0.01 deg from [s]": math.nan,
         "cruise speed [m/s]": 1.53, "peak abs(pitch) [deg]": 11.0}  # fmt: skip
    v = claim_verdicts(c)
    assert v["depth error within 0.01 m by 6.5 s?"] == "yes (5.5 s)"
    assert v["depth error within 0.002 m at 7 s?"] == "no (0.003 m)"
    assert v["yaw error at most 2.5 deg?"] == "yes (0.4 deg)"
    assert v["yaw error within 0.01 deg by 13 s?"] == "no (never within)"
    assert v["pitch overshoot about 10 deg (peak abs(pitch) within +-25 %)?"] == "yes (11 deg)"
    c["peak abs(pitch) [deg]"] = 5.8
    assert claim_verdicts(c)["pitch overshoot about 10 deg (peak abs(pitch) within +-25 %)?"] == (
        "no (5.8 deg)"
    )


def test_tiny_study_end_to_end(tmp_path: Path):
    plan = StudyPlan(out=tmp_path / "study", seeds=(1, 2), particles=2, generations=1,
                     end_time=20.0)  # fmt: skip
    study = run_study(plan, rerun_engine="mission", log=lambda _: None)
    types = len(plan.types)  # every registered type: aids x types x seeds
    assert len(study.outcomes) == 2 * types * 2 and len(study.bests) == 2 * types
    for o in study.outcomes:  # each tuning: the plan's budget, the mission engine, its aids
        log = read_results(plan.results_path(o.aids, o.type_name, o.seed))
        assert sum(r.final for r in log.evaluations) == plan.evaluations == 4
        ev = log.config["evaluation"]
        assert ev["engine"] == "mission" and ev["end_time"] == 20.0
        assert ev["graph"].endswith("graph_aids.yaml") == (o.aids == "aids")
        assert o.fitness == min(r.fitness for r in log.evaluations if r.final)
    # the aids change the evaluation: same seed and box, other fitness
    fits = {(o.aids, o.type_name, o.seed): o.fitness for o in study.outcomes}
    assert fits[("none", "sifoflc", 1)] != fits[("aids", "sifoflc", 1)]
    for key, path in study.saved.items():  # the saved stack reproduces the tuning's best exactly
        params = load_param_file(path)
        assert params["controller_type"] == key[1] and params["structure"] == "cascade"
        assert study.reruns[key].summary.fitness == study.bests[key].fitness
    text = render(study, command="test", started="now", load="0", wall=1.0)
    for heading in ("## Headline", "## Statistics", "## Rank tests", "## Tuned bests",
                    "## Re-runs of the bests", "## The paper's Sect. 5 claims"):  # fmt: skip
        assert heading in text
    best, outs = study.bests[("aids", "ts_flc")], study.groups[("aids", "ts_flc")]
    median = describe([o.fitness for o in outs]).median
    assert f"| T-S FLC | aids | 2 | {median:.4g} | {best.fitness:.4g} | {best.seed} |" in text
    again = run_study(plan, rerun_engine=None, log=lambda _: None)  # resumed: nothing re-run
    assert all(o.result.replayed == 4 for o in again.outcomes)
    assert [o.fitness for o in again.outcomes] == [o.fitness for o in study.outcomes]
