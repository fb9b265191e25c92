"""The HPSO tuner end to end through real graph runs and bags (2 particles x 1 generation, 5 s).

Every graph gets its own ROS domain from the launcher; the local backend runs them in two spawn
worker processes. The resume-after-kill test uses the cheap mission engine in a subprocess that
is SIGKILLed half way.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from conftest import wait_for

from auv_control_node.paramfile import load_param_file
from auv_score import ScoringOptions
from tuner.search import EvaluationOptions, EvaluationTask, evaluate, read_results, tune
from tuner.search.tune import TuneResult

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
SHORT = ScoringOptions(steady_window=2.0)  # a 5 s mission is shorter than the default 10 s window
GRAPH = EvaluationOptions(scoring=SHORT)
END = 5.0


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> TuneResult:
    path = tmp_path_factory.mktemp("tune") / "sifoflc.jsonl"
    seen = []
    result = tune("sifoflc", seed=21, particles=2, generations=1, workers=2, end_time=END,
                  results_path=path, evaluation=GRAPH, progress=seen.append)  # fmt: skip
    assert [p.evaluations for p in seen] == [1, 2, 3, 4]
    assert all(p.total == 4 and p.per_minute > 0 for p in seen) and seen[-1].eta == 0.0
    return result


def test_results_file_holds_every_real_evaluation(tiny: TuneResult):
    log = read_results(tiny.results_path)
    assert log.config["evaluation"]["engine"] == "graph"
    assert log.config["evaluation"]["mode"] == "composed"
    assert log.config["space"]["controller_type"] == "sifoflc"
    finals = log.finals()
    assert sorted(finals) == [(0, 0), (0, 1), (1, 0), (1, 1)]
    for rec in finals.values():
        assert rec.status == "ok" and rec.attempt == 1, rec.message
        assert set(rec.metrics) == {"p_vibration", "q_vibration", "r_vibration", "p_ts", "q_ts",
                                    "r_ts", "z_itae", "psi_itae"}  # fmt: skip
        assert math.isfinite(rec.fitness) and rec.wall_time > 0
        assert rec.bag.endswith(f"g{rec.generation:03d}_p{rec.particle:03d}/a1/spiral_dive.mcap")
        assert rec.summary["duration_s"] == pytest.approx(END)
        assert set(rec.params) == set(tiny.space.names)
    assert [g["generation"] for g in log.generations] == [0, 1]
    assert log.generations[-1]["best_fitness"] == tiny.best_fitness


def test_only_the_best_bag_is_kept(tiny: TuneResult):
    bags = {rec.bag: Path(rec.bag).exists() for rec in tiny.records}
    assert bags == {b: b == tiny.best_record.bag for b in bags}
    assert tiny.best_record.fitness == tiny.best_fitness == min(r.fitness for r in tiny.records)


def test_best_parameters_load_as_a_controller_parameter_file(tiny: TuneResult):
    params = load_param_file(tiny.params_path)
    assert params["controller_type"] == "sifoflc"
    for d in tiny.space.dimensions:
        assert params[d.stage]["sifoflc"][d.field] == tiny.best_params[d.name]
    assert tiny.plot_path.read_bytes()[:4] == b"\x89PNG"
    assert "best fitness" in tiny.summary_path.read_text()


def _task_of(tiny: TuneResult, options: EvaluationOptions, **extra) -> EvaluationTask:
    from tuner.search import make_task

    best = tiny.best_record
    task = make_task(9, 0, best.position, tiny.space, options, tiny.results_path.parent / "extra")
    return EvaluationTask(**{**task.__dict__, "overrides": {**task.overrides, **extra}})


def test_graph_runs_score_like_the_plain_loop_mission_and_process_mode(tiny: TuneResult):
    mission = EvaluationOptions(engine="mission", end_time=END, scoring=SHORT)
    (loop,) = evaluate(_task_of(tiny, mission))
    assert loop.fitness == pytest.approx(tiny.best_fitness, rel=1e-9, abs=1e-9)
    process = EvaluationOptions(mode="process", end_time=END, scoring=SHORT)
    (proc,) = evaluate(_task_of(tiny, process))
    assert proc.status == "ok", proc.message
    assert proc.fitness == pytest.approx(tiny.best_fitness, rel=1e-9, abs=1e-9)


def test_a_dying_graph_is_penalised_and_retried(tiny: TuneResult):
    bad = {"heading_controller.heading.sifoflc.alpha": 5.0}  # the node refuses it and exits
    recs = evaluate(_task_of(tiny, EvaluationOptions(end_time=END, scoring=SHORT), **bad))
    assert [(r.attempt, r.final, r.status, r.fitness) for r in recs] == [
        (1, False, "failed", 1000.0),
        (2, True, "failed", 1000.0),
    ]
    assert "heading_controller" in recs[-1].message


def test_a_hung_graph_times_out_and_is_penalised(tiny: TuneResult):
    opts = EvaluationOptions(end_time=300.0, timeout=0.5, retries=1, scoring=SHORT)
    recs = evaluate(_task_of(tiny, opts))
    assert [(r.status, r.final) for r in recs] == [("timeout", False), ("timeout", True)]
    assert recs[-1].fitness == opts.penalty


KILLED_RUN = """
import sys
from tuner.search import EvaluationOptions, tune
tune("ts_flc", seed=3, particles=4, generations=4, backend="inline", end_time=60.0,
     results_path=sys.argv[1], resume=len(sys.argv) > 2,
     evaluation=EvaluationOptions(engine="mission"))
"""


def test_resume_after_a_kill_reaches_the_uninterrupted_best(tmp_path: Path):
    script = tmp_path / "run.py"
    script.write_text(textwrap.dedent(KILLED_RUN))
    full, cut = tmp_path / "full.jsonl", tmp_path / "cut.jsonl"
    subprocess.run([sys.executable, str(script), str(full)], cwd=ROOT, check=True, timeout=300)
    proc = subprocess.Popen([sys.executable, str(script), str(cut)], cwd=ROOT)

    def evaluations() -> int:
        return cut.read_text().count('"kind": "evaluation"') if cut.exists() else 0

    try:
        assert wait_for(lambda: evaluations() >= 6, timeout=120.0)
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
    done = evaluations()
    assert 6 <= done < 20, "the run finished before it could be killed"
    subprocess.run([sys.executable, str(script), str(cut), "resume"], cwd=ROOT, check=True,
                   timeout=300)  # fmt: skip
    a, b = read_results(full), read_results(cut)
    assert len(b.finals()) == len(a.finals()) == 20
    assert b.generations[-1]["best_fitness"] == a.generations[-1]["best_fitness"]
    assert b.generations[-1]["best_position"] == a.generations[-1]["best_position"]
    key = {k: (r.position, r.fitness) for k, r in a.finals().items()}
    assert {k: (r.position, r.fitness) for k, r in b.finals().items()} == key
    assert json.loads(cut.read_text().splitlines()[0])["config"] == a.config
