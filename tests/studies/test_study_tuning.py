"""The equal-terms tuning study's graph re-runs: each best, flown as a recorded composed graph from
its saved parameter files, scores (from the bag) what the tuning's plain-loop evaluation scored."""

from __future__ import annotations

from pathlib import Path

import pytest

from auv_studies.equal_terms.plan import StudyPlan, run_study
from auv_studies.equal_terms.render import render

pytestmark = pytest.mark.graph


def test_graph_reruns_of_the_bests_equal_the_mission_fitness(tmp_path: Path):
    plan = StudyPlan(out=tmp_path / "study", types=("sifoflc",), seeds=(1,), particles=2,
                     generations=1, end_time=20.0)  # fmt: skip
    study = run_study(plan, rerun_engine="graph", log=lambda _: None)
    assert set(study.reruns) == {("none", "sifoflc"), ("aids", "sifoflc")}
    for key, run in study.reruns.items():
        best = study.bests[key]
        assert run.engine == "graph" and run.summary.duration_s == pytest.approx(20.0)
        assert run.summary.fitness == pytest.approx(best.fitness, rel=0, abs=1e-9)
        depth = best.figures["rms_depth_error_last200_m"]
        assert run.summary.rms_depth_error_last200_m == pytest.approx(depth, rel=0, abs=1e-12)
        assert (plan.out / "graph" / f"sifoflc_{key[0]}" / "spiral_dive.mcap").is_file()
    # the aids are in the graph's stack: with and without differ
    assert study.reruns[("none", "sifoflc")].summary.fitness != pytest.approx(
        study.reruns[("aids", "sifoflc")].summary.fitness
    )
    assert set(study.claim_runs) == {"best SIFOFLC, without aids", "best SIFOFLC, with aids",
                                     "paper Table 3 (direct)", "working cascade set"}  # fmt: skip
    text = render(study, command="test", started="now", load="0", wall=1.0)
    assert "graph fitness" in text and "| SIFOFLC | aids | 1 |" in text
