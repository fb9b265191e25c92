"""Robust HPSO (tuner.search): aggregates, the aids as dimensions, an evaluation over scenarios,
the results header, and a whole tuning re-run on held-out scenarios and in the graph."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from auv_control_node.paramfile import load_param_file
from tuner.search.evaluate import EvaluationOptions, evaluate, make_task
from tuner.search.hpso import HpsoOptions
from tuner.search.robust import AggregateError, aggregate
from tuner.search.space import build_space
from tuner.search.tune import run_config, tune

TWO = """source: a test
scenarios:
  still: {}
  heavy:
    physics: {ballast: thesis}
"""
ONE = "source: a test\nscenarios:\n  drift:\n    current: {speed: 0.3, from_deg: 10.0}\n"


def test_aggregates_worst_mean_and_cvar():
    scores = [1.0, 4.0, 2.0, 8.0]
    assert aggregate(scores, "worst") == 8.0
    assert aggregate(scores, "mean") == 3.75
    assert aggregate(scores, "cvar", 0.25) == 8.0  # the worst quarter: one of four
    assert aggregate(scores, "cvar", 0.5) == 6.0  # the worst two
    assert aggregate(scores, "cvar", 1.0) == aggregate(scores, "mean")
    for bad in (("best", 0.25), ("cvar", 0.0)):
        with pytest.raises(AggregateError):
            aggregate(scores, *bad)


def test_the_aids_are_dimensions_and_their_file_is_complete(tmp_path: Path):
    plain, aided = (build_space("fopid", structure="cascade", aids=a) for a in (False, True))
    extra = aided.names[len(plain.names) :]
    assert extra == ("heading_controller.heading.integral.ki",
                     "depth_controller.cascade_depth.integral.ki",
                     "heading_controller.yaw_rate_ff_gain")  # fmt: skip
    fixed = dict(aided.fixed)
    assert fixed["depth_controller.feedforward"] is True
    assert fixed["depth_controller.feedforward_speed"] == 1.5436  # aids_water.yaml
    mid = tuple((aided.lower + aided.upper) / 2)
    params = aided.ros_parameters(mid)
    assert params["feedforward"] is True and params["yaw_rate_ff_gain"] == pytest.approx(0.6)
    assert params["cascade_depth"]["integral"]["ki"] == pytest.approx(-0.25)
    f = tmp_path / "p.yaml"
    f.write_text(json.dumps({"/**": {"ros__parameters": params}}))
    assert load_param_file(f)["heading"]["integral"]["ki"] == pytest.approx(0.25)
    with pytest.raises(Exception, match="cascade structure only"):
        build_space("sifoflc", structure="direct", aids=True)


def test_a_robust_evaluation_scores_each_scenario_and_aggregates(tmp_path: Path):
    (tmp_path / "two.yaml").write_text(TWO)
    space = build_space("sifoflc", structure="cascade")
    opts = EvaluationOptions(engine="mission", end_time=20.0, scenarios=str(tmp_path / "two.yaml"),
                             objective="tracking", aggregate="worst")  # fmt: skip
    x = (space.lower + space.upper) / 2
    rec = evaluate(make_task(0, 0, x, space, opts, tmp_path))[-1]
    per = rec.summary["scenarios"]
    assert rec.ok and list(per) == ["still", "heavy"]
    assert rec.fitness == max(e["score"] for e in per.values())
    assert per["still"]["score"] != per["heavy"]["score"]
    paper = evaluate(make_task(0, 0, x, space, dataclasses.replace(
        opts, scenarios="", objective="eq12"), tmp_path))[-1]  # fmt: skip
    assert "scenarios" not in paper.summary and paper.fitness == per["still"]["eq12"]


def test_the_header_keeps_the_papers_config_and_names_a_robust_one(tmp_path: Path):
    space, hpso = build_space("ts_flc"), HpsoOptions()
    paper = run_config(space, hpso, 1, EvaluationOptions())["evaluation"]
    assert not {"scenarios", "objective", "aggregate", "cvar_fraction"} & set(paper)
    (tmp_path / "two.yaml").write_text(TWO)
    robust = run_config(space, hpso, 1, EvaluationOptions(scenarios=str(tmp_path / "two.yaml")))
    first = robust["evaluation"]["scenarios_digest"]
    (tmp_path / "two.yaml").write_text(TWO.replace("thesis", "neutral"))
    from tuner.search.evaluate import training_scenarios

    training_scenarios.cache_clear()
    again = run_config(space, hpso, 1, EvaluationOptions(scenarios=str(tmp_path / "two.yaml")))
    assert again["evaluation"]["scenarios_digest"] != first  # the content, not only the name


@pytest.mark.graph
def test_a_robust_tuning_reruns_its_best_held_out_and_in_the_graph(tmp_path: Path):
    (tmp_path / "two.yaml").write_text(TWO)
    (tmp_path / "one.yaml").write_text(ONE)
    opts = EvaluationOptions(engine="mission", scenarios=str(tmp_path / "two.yaml"),
                             objective="tracking", aggregate="mean")  # fmt: skip
    result = tune("sifoflc", structure="cascade", seed=3, particles=2, generations=1,
                  backend="inline", results_path=tmp_path / "r.jsonl", end_time=20.0,
                  evaluation=opts, aids=True, held_out=str(tmp_path / "one.yaml"))  # fmt: skip
    check = result.validation
    assert check is not None and check.graph is not None and check.graph.ok
    assert abs(check.graph.fitness - check.nominal.fitness) < 1e-9  # the graph is the loop
    assert list(check.held_out.summary["scenarios"]) == ["drift"]
    text = result.summary_path.read_text()
    assert "the best on its training scenarios" in text and "nominal (recorded graph)" in text
    assert result.validation_path is not None and result.validation_path.is_file()
    best = load_param_file(result.params_path)
    assert best["feedforward_speed"] == 1.5436 and "integral" in best["cascade_depth"]


def test_the_filters_are_run_setting_dimensions_of_each_node(tmp_path: Path):
    aided = build_space("ts_flc", structure="cascade", aids=True)
    filtered = build_space("ts_flc", structure="cascade", aids=True, filters=True)
    assert filtered.names[len(aided.names) :] == (
        "heading_controller.yaw_filter_tau", "depth_controller.depth_filter_tau",
        "depth_controller.pitch_filter_tau")  # fmt: skip
    direct = build_space("ts_flc", filters=True)
    assert direct.names[-2:] == (
        "heading_controller.yaw_filter_tau",
        "depth_controller.depth_filter_tau",
    )  # no pitch measured
    params = filtered.ros_parameters(tuple(filtered.upper))
    f = tmp_path / "p.yaml"
    f.write_text(json.dumps({"/**": {"ros__parameters": params}}))
    assert load_param_file(f)["depth_filter_tau"] == filtered.upper[-2]


def test_a_set_the_nodes_would_refuse_is_not_flown_and_scores_graded(tmp_path: Path):
    space = build_space("fopid", structure="cascade", filters=True)
    opts = EvaluationOptions(engine="mission", end_time=20.0, objective="tracking",
                             gain_check=True)  # fmt: skip
    names = space.names
    x = (space.lower + space.upper) / 2
    slow, slower = x.copy(), x.copy()
    slow[names.index("heading_controller.yaw_filter_tau")] = 2.0
    slower[names.index("heading_controller.heading.fopid.kp")] = space.upper[
        names.index("heading_controller.heading.fopid.kp")]  # fmt: skip
    slower[names.index("heading_controller.yaw_filter_tau")] = 2.0
    a, b = (evaluate(make_task(0, 0, p, space, opts, tmp_path))[-1] for p in (slow, slower))
    for rec in (a, b):
        assert rec.status == "refused" and rec.final and rec.metrics is None
        assert "gain check" in rec.message and rec.summary["refused"]
        assert opts.penalty / 2 <= rec.fitness <= 0.6 * opts.penalty
        assert rec.wall_time == 0.0  # nothing was flown
    assert a.fitness != b.fitness  # graded
    header = run_config(space, HpsoOptions(), 1, opts)["evaluation"]
    assert header["gain_check"] is True
    assert "gain_check" not in run_config(space, HpsoOptions(), 1, EvaluationOptions())[
        "evaluation"]  # fmt: skip


def test_a_warm_start_puts_the_files_values_in_the_first_particles():
    from auv_control_node.paramfile import packaged_param_file
    from tuner.search.hpso import Hpso
    from tuner.search.tune import initial_positions

    space = build_space("sifoflc", structure="cascade", aids=True, filters=True)
    water = packaged_param_file("sifoflc").parent / "aids_water.yaml"
    start = initial_positions(space, [water], EvaluationOptions())
    values = dict(zip(space.names, start[0], strict=True))
    assert values["heading_controller.yaw_rate_ff_gain"] == 0.539  # from aids_water.yaml
    assert values["depth_controller.cascade_depth.integral.ki"] == -0.05
    assert values["heading_controller.yaw_filter_tau"] == 0.0  # not in the file: the default
    cold = Hpso(space.lower, space.upper, HpsoOptions(), seed=4)
    warm = Hpso(space.lower, space.upper, HpsoOptions(), seed=4, initial=start)
    x, y = cold.ask(), warm.ask()
    assert np.array_equal(y[0], np.clip(start[0], space.lower, space.upper))
    assert np.array_equal(x[1:], y[1:])  # the rest of the swarm is the seed's
    config = run_config(space, HpsoOptions(), 4, EvaluationOptions(), start)
    assert len(config["initial"]) == 1
    assert "initial" not in run_config(space, HpsoOptions(), 4, EvaluationOptions())


def test_the_main_job_flies_the_robust_set_unless_told_otherwise(tmp_path: Path):
    from tuner.commands import run_params

    path, over = run_params("sifoflc", None, paper=False, working=False)
    assert path.name == "sifoflc_robust.yaml" and over  # over the graph's own files
    assert run_params("sifoflc", None, paper=False, working=True)[0].name == (
        "sifoflc_cascade.yaml")  # fmt: skip
    paper, alone = run_params("fopid", None, paper=True, working=False)
    assert paper.name == "fopid.yaml" and not alone  # the paper's Table 3 set, alone
    mine = tmp_path / "mine.yaml"
    assert run_params("ts_flc", str(mine), paper=False, working=False) == (mine, False)
