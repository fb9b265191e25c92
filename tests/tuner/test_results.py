"""The append-only results file (search.results) and resuming a tuning from it (search.tune)."""

from __future__ import annotations

import json
import shutil
from importlib.resources import files
from pathlib import Path

import pytest

from auv_score import ScoringOptions, default_metric_set
from tuner.search.evaluate import EvaluationOptions
from tuner.search.results import (
    EvaluationRecord,
    ResultsError,
    ResultsFile,
    config_hash,
    read_results,
)
from tuner.search.tune import Progress, TuneResult, tune

MS = default_metric_set().version
CONFIG = {"seed": 1, "hpso": {"q": 0.7, "particles": 2}, "space": {"dims": ["a", "b"]}}
# The cheap objective: the mission engine (plain loop, no ROS), 12 s missions.
CHEAP = EvaluationOptions(engine="mission")
RUN = {"particles": 4, "generations": 3, "backend": "inline", "end_time": 12.0, "evaluation": CHEAP}


def _record(gen: int, particle: int, fitness: float, **kw) -> EvaluationRecord:
    given = {"attempt": 1, "final": True, "status": "ok", **kw}
    return EvaluationRecord(
        generation=gen,
        particle=particle,
        fitness=fitness,
        params={"x.a": 0.1 + 0.2, "x.b": 1 / 3},
        position=(0.1 + 0.2, 1 / 3),
        metrics={"p_vibration": 3.0},
        **given,
    )


# -- the file -----------------------------------------------------------------------------------
def test_records_round_trip_exactly(tmp_path: Path):
    path = tmp_path / "r.jsonl"
    recs = [_record(0, 0, 12.345678901234567, bag="/b.mcap", wall_time=1.5), _record(0, 1, 1e-17)]
    with ResultsFile.create(path, CONFIG, metric_set=MS) as out:
        for rec in recs:
            out.append(rec)
        out.append_generation(0, 1e-17, (0.1 + 0.2, 1 / 3), 6.17, 0)
    log = read_results(path)
    assert log.config == CONFIG and log.header["config_hash"] == config_hash(CONFIG)
    assert log.metric_set == MS
    assert [(r.fitness, r.position, r.params, r.bag) for r in log.evaluations] == [
        (r.fitness, r.position, r.params, r.bag) for r in recs
    ]
    assert log.evaluations[0].time  # stamped when written
    assert log.generations[0]["best_position"] == [0.1 + 0.2, 1 / 3]
    assert not log.truncated
    lines = path.read_text().splitlines()
    assert [json.loads(line)["kind"] for line in lines] == [
        "header",
        "evaluation",
        "evaluation",
        "generation",
    ]


def test_each_line_is_on_disk_as_soon_as_it_is_appended(tmp_path: Path):
    path = tmp_path / "r.jsonl"
    out = ResultsFile.create(path, CONFIG, metric_set=MS)
    out.append(_record(0, 0, 1.0))
    assert len(read_results(path).evaluations) == 1  # read while the file is still open
    out.close()


def test_finals_keep_the_final_attempt_of_each_particle(tmp_path: Path):
    path = tmp_path / "r.jsonl"
    with ResultsFile.create(path, CONFIG, metric_set=MS) as out:
        out.append(_record(0, 0, 1000.0, attempt=1, final=False, status="timeout"))
        out.append(_record(0, 0, 5.0, attempt=2))
    finals = read_results(path).finals()
    assert list(finals) == [(0, 0)] and finals[(0, 0)].attempt == 2


def test_create_refuses_to_overwrite(tmp_path: Path):
    path = tmp_path / "r.jsonl"
    ResultsFile.create(path, CONFIG, metric_set=MS).close()
    with pytest.raises(ResultsError, match="results file exists; resume it"):
        ResultsFile.create(path, CONFIG, metric_set=MS)


def test_open_refuses_another_config_and_names_the_differences(tmp_path: Path):
    path = tmp_path / "r.jsonl"
    ResultsFile.create(path, CONFIG, metric_set=MS).close()
    other = {**CONFIG, "seed": 2, "hpso": {"q": 0.5, "particles": 2}}
    with pytest.raises(ResultsError, match=r"refusing to resume.*hpso\.q \(0\.7 != 0\.5\); seed"):
        ResultsFile.open(path, other, metric_set=MS)


def test_open_refuses_another_metric_set_in_one_line(tmp_path: Path):
    path = tmp_path / "r.jsonl"
    ResultsFile.create(path, CONFIG, metric_set="m7-000000000000").close()
    with pytest.raises(ResultsError) as info:
        ResultsFile.open(path, CONFIG, metric_set=MS)
    message = str(info.value)
    assert "\n" not in message and message.startswith(f"{path}: scored with metric set ")
    assert "m7-000000000000" in message and MS in message and "refusing to resume" in message


def test_a_header_without_a_metric_set_is_refused_not_misread(tmp_path: Path):
    path = tmp_path / "r.jsonl"
    ResultsFile.create(path, CONFIG, metric_set=MS).close()
    header = json.loads(path.read_text())
    del header["metric_set"]  # a file written before metric-set versions
    path.write_text(json.dumps(header) + "\n")
    with pytest.raises(ResultsError, match=rf"metric set none \(a header .*\), this run .*{MS}"):
        ResultsFile.open(path, CONFIG, metric_set=MS)


def test_a_torn_last_line_is_ignored_and_cut_off_on_open(tmp_path: Path):
    path = tmp_path / "r.jsonl"
    with ResultsFile.create(path, CONFIG, metric_set=MS) as out:
        out.append(_record(0, 0, 1.0))
    with path.open("a") as f:
        f.write('{"kind": "evaluation", "generation": 0, "parti')  # killed mid-write
    log = read_results(path)
    assert log.truncated and len(log.evaluations) == 1
    out, _ = ResultsFile.open(path, CONFIG, metric_set=MS)
    with out:
        out.append(_record(0, 1, 2.0))
    log = read_results(path)
    assert not log.truncated and [r.particle for r in log.evaluations] == [0, 1]


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "the first line is not a results header"),
        ('{"kind": "evaluation"}\n', "the first line is not a results header"),
        ('{"kind": "header", "format": "other/9"}\n', "format 'other/9', expected"),
        (
            '{"kind": "header", "format": "remus-tuner-results/1"}\nnot json\n{}\n',
            r":2: not a JSON",
        ),
        (
            '{"kind": "header", "format": "remus-tuner-results/1"}\n{"kind": "evaluation"}\n',
            "malformed evaluation record",
        ),
    ],
)
def test_broken_files_are_refused(tmp_path: Path, text: str, match: str):
    path = tmp_path / "r.jsonl"
    path.write_text(text)
    with pytest.raises(ResultsError, match=match):
        read_results(path)


def test_a_missing_file_is_an_error(tmp_path: Path):
    with pytest.raises(ResultsError, match="cannot read results file"):
        read_results(tmp_path / "none.jsonl")


def _one_more_metric(folder: Path) -> Path:
    """A copy of the packaged metric file with a metric the paper does not have (z_ts)."""
    data = Path(str(files("auv_score") / "data"))
    shutil.copy(data / "table_a2_targets.yaml", folder / "table_a2_targets.yaml")
    path = folder / "metrics.yaml"
    path.write_text(
        (data / "metrics.yaml").read_text()
        + "  - {name: z_ts, paper: false, unit: s, kind: settling_time, signal: e_z,\n"
        + "     target: {value: 20, source: test}, definition: test}\n"
    )
    return path


# -- resume ------------------------------------------------------------------------------------
def _key(result: TuneResult) -> list[tuple]:
    return [(r.generation, r.particle, r.position, r.fitness) for r in result.records if r.final]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory: pytest.TempPathFactory) -> TuneResult:
    path = tmp_path_factory.mktemp("full") / "r.jsonl"
    return tune("sifoflc", seed=4, results_path=path, **RUN)


class _Crash(Exception):
    pass


def _crash_after(n: int):
    def progress(p: Progress) -> None:
        if p.evaluations >= n:
            raise _Crash

    return progress


def test_a_resumed_run_ends_where_an_uninterrupted_one_does(uninterrupted: TuneResult, tmp_path):
    path = tmp_path / "r.jsonl"
    with pytest.raises(_Crash):
        tune("sifoflc", seed=4, results_path=path, progress=_crash_after(7), **RUN)
    assert len(read_results(path).evaluations) == 7  # everything up to the crash is on disk
    resumed = tune("sifoflc", seed=4, results_path=path, resume=True, **RUN)
    assert resumed.replayed == 7
    assert resumed.best_fitness == uninterrupted.best_fitness
    assert resumed.best_position == uninterrupted.best_position
    assert _key(resumed) == _key(uninterrupted)
    assert [h.best_fitness for h in resumed.history] == [
        h.best_fitness for h in uninterrupted.history
    ]
    log = read_results(path)
    assert [g["generation"] for g in log.generations] == [0, 1, 2, 3]  # no duplicates
    assert len(log.finals()) == 16


def test_a_fresh_run_keeps_the_time_each_record_was_written(uninterrupted: TuneResult):
    assert all(r.time for r in uninterrupted.records)
    on_disk = read_results(uninterrupted.results_path).evaluations
    assert [r.time for r in on_disk] == [r.time for r in uninterrupted.records]


def test_resuming_a_finished_run_runs_nothing(uninterrupted: TuneResult):
    again = tune("sifoflc", seed=4, results_path=uninterrupted.results_path, resume=True, **RUN)
    assert again.replayed == 16 and again.best_fitness == uninterrupted.best_fitness
    assert len(read_results(uninterrupted.results_path).evaluations) == 16


def test_resume_with_another_seed_is_refused(uninterrupted: TuneResult):
    with pytest.raises(ResultsError, match=r"seed \(4 != 5\)"):
        tune("sifoflc", seed=5, results_path=uninterrupted.results_path, resume=True, **RUN)


def test_resume_with_another_metric_set_is_refused_with_the_versions(
    uninterrupted: TuneResult, tmp_path: Path
):
    metric_file = _one_more_metric(tmp_path)  # the packaged set plus one metric
    scoring = ScoringOptions(metric_file=str(metric_file))
    new = scoring.metric_set().version
    run = {**RUN, "evaluation": EvaluationOptions(engine="mission", scoring=scoring)}
    with pytest.raises(ResultsError) as info:
        tune("sifoflc", seed=4, results_path=uninterrupted.results_path, resume=True, **run)
    message = str(info.value)
    assert message == (
        f"{uninterrupted.results_path}: scored with metric set {MS}, this run scores with "
        f"{new}; refusing to resume or replay it (use another results file)"
    )


def test_a_new_metric_is_in_every_record_of_a_new_results_file(tmp_path: Path):
    scoring = ScoringOptions(metric_file=str(_one_more_metric(tmp_path)))
    run = {**RUN, "particles": 2, "generations": 1}
    run["evaluation"] = EvaluationOptions(engine="mission", scoring=scoring)
    result = tune("sifoflc", seed=4, results_path=tmp_path / "r.jsonl", **run)
    log = read_results(result.results_path)
    assert log.metric_set == scoring.metric_set().version
    assert all(tuple(r.metrics) == scoring.metric_set().names for r in log.evaluations if r.ok)
    assert "z_ts" in result.summary_path.read_text()
    again = tune("sifoflc", seed=4, results_path=result.results_path, resume=True, **run)
    assert again.replayed == 4 and again.best_fitness == result.best_fitness


def test_a_file_that_does_not_replay_is_refused(uninterrupted: TuneResult, tmp_path: Path):
    lines = uninterrupted.results_path.read_text().splitlines()
    rec = json.loads(lines[3])
    rec["position"][0] += 1e-9  # as if another optimizer had written it
    lines[3] = json.dumps(rec)
    path = tmp_path / "r.jsonl"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ResultsError, match="does not replay"):
        tune("sifoflc", seed=4, results_path=path, resume=True, **RUN)


def test_the_outputs_are_written(uninterrupted: TuneResult):
    from auv_control_node.paramfile import load_param_file

    params = load_param_file(uninterrupted.params_path)
    assert params["controller_type"] == "sifoflc"
    assert (
        params["depth"]["sifoflc"]["r"]
        == uninterrupted.best_params["depth_controller.depth.sifoflc.r"]
    )
    assert uninterrupted.plot_path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = uninterrupted.summary_path.read_text()
    assert f"best fitness: {uninterrupted.best_fitness:.6g}" in summary
    assert "z_itae" in summary and "heading_controller.heading.sifoflc.alpha" in summary
