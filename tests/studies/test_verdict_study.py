"""The verdict study (auv_studies.verdict) end to end on a tiny budget: tunings of both methods,
held-out judging, graph re-runs, the robustness table and the shipped set's checks; a reduced
run says so."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from auv_studies.verdict import FULL, Plan, evaluation, main, tuning_cost
from tuner.search.results import EvaluationRecord, ResultsFile


def test_the_plan_knows_a_full_study_from_a_reduced_one(tmp_path: Path):
    assert Plan(tmp_path).full
    assert not Plan(tmp_path, seeds=(1, 2, 3)).full
    assert not Plan(tmp_path, generations=10).full
    assert FULL["particles"] * (FULL["generations"] + 1) * 8 == 1680  # missions of a robust one
    paper, robust = evaluation("paper"), evaluation("robust")
    assert paper.paper and not robust.paper
    assert (robust.scenarios, robust.objective, robust.aggregate) == (
        "training",
        "tracking",
        "mean",
    )


def test_a_tunings_cost_is_read_from_its_results_file(tmp_path: Path):
    path = tmp_path / "r.jsonl"
    with ResultsFile.create(path, {"seed": 1}, metric_set="m") as out:
        for k, (status, stamp) in enumerate([("ok", "12:00:00"), ("refused", "12:00:30"),
                                             ("ok", "12:02:00")]):  # fmt: skip
            out.append(EvaluationRecord(0, k, 1, True, status, 1.0, {}, (), wall_time=6.0,
                                        time=f"2026-12-24T{stamp}.000+00:00"))  # fmt: skip
    cost = tuning_cost(path)
    assert (cost.flown, cost.refused) == (2, 1)
    assert cost.minutes == pytest.approx((120.0 + 6.0) / 60.0)  # the first one's run included


@pytest.mark.graph
def test_a_tiny_reduced_run_goes_through_every_step(tmp_path: Path):
    report = tmp_path / "verdict.txt"
    args = ["--types", "ts_flc", "--seeds", "1", "--particles", "1", "--generations", "0",
            "--end-time", "20", "--workers", "1", "--out", str(tmp_path / "w"),
            "--report", str(report)]  # fmt: skip
    assert main(args, log=lambda _: None) == 0
    text = report.read_text(encoding="utf-8")
    assert "a REDUCED run" in text and "| T-S FLC | robust |" in text
    diff = re.search(r"T-S FLC robust: graph \S+, plain loop \S+, \|difference\| (\S+)", text)
    assert diff is not None and float(diff.group(1)) < 1e-12  # the graph flies the plain loop
    assert "| sifoflc working |" in text and "| gain check |" in text
    assert "The SIFOFLC set that holds best on the held-out scenarios" in text
    assert "Tuning wall times" in text and "| robust | T-S FLC | 1 |" in text
    kept = (tmp_path / "w" / "params" / "ts_flc_robust.yaml").is_file()  # no --ship: not shipped
    assert kept == ("| ts_flc robust (this study) |" in text)  # only a set the nodes accept
    assert kept or "Refused by the runtime gain check" in text
