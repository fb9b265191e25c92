"""Evaluation backends (search.backends) and one evaluation with its penalties (search.evaluate).

Cheap work only: ``math.sqrt`` for the backends, the mission engine (plain loop, no ROS) with
short missions for evaluations; the real graph runs are in tests/graph/test_tune_graph.py.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import pytest

from tuner.search.backends import (
    BackendError,
    InlineBackend,
    LocalBackend,
    make_backend,
)
from tuner.search.evaluate import EvaluationOptions, EvaluationTask, evaluate, make_task
from tuner.search.space import build_space
from tuner.search.tune import TuneResult, tune

SQUARES = [float(n * n) for n in range(7)]
CHEAP = EvaluationOptions(engine="mission")
RUN = {"particles": 3, "generations": 1, "end_time": 12.0, "evaluation": CHEAP}


def die_once(flag: str) -> int:
    """Kill the worker process the first time (a crash outside any evaluation), then return 42."""
    if not Path(flag).exists():
        Path(flag).touch()
        os._exit(1)
    return 42


def _final_key(result: TuneResult) -> list[tuple]:
    """The final evaluations in particle order (the file holds them in completion order)."""
    finals = [(r.generation, r.particle, r.position, r.fitness) for r in result.records if r.final]
    return sorted(finals)


# -- backends -----------------------------------------------------------------------------------
def test_inline_backend_yields_in_order():
    with InlineBackend() as backend:
        assert list(backend.run(math.sqrt, SQUARES)) == [(i, float(i)) for i in range(7)]


def test_local_backend_returns_every_result_with_its_index():
    with LocalBackend(2) as backend:
        assert backend.workers == 2
        assert dict(backend.run(math.sqrt, SQUARES)) == {i: float(i) for i in range(7)}
        assert dict(backend.run(math.sqrt, [4.0])) == {0: 2.0}  # the pool is reused


def test_local_backend_propagates_task_exceptions():
    with LocalBackend(1) as backend, pytest.raises(ValueError, match="math domain error"):
        list(backend.run(math.sqrt, [-1.0]))


def test_local_backend_survives_a_dead_worker(tmp_path: Path):
    with LocalBackend(1) as backend:
        assert list(backend.run(die_once, [str(tmp_path / "flag")])) == [(0, 42)]


def test_local_backend_gives_up_after_its_restarts():
    with LocalBackend(1, restarts=1) as backend, pytest.raises(BackendError, match="died 2 times"):
        list(backend.run(os._exit, [1]))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"name": "ray"}, "backend 'ray'; expected one of: inline, local, dask"),
        ({"name": "local", "workers": 0}, "workers = 0: expected at least 1"),
    ],
)
def test_make_backend_refuses_bad_requests(kwargs: dict, match: str):
    with pytest.raises(BackendError, match=match):
        make_backend(**kwargs)


def test_tuning_does_not_depend_on_backend_or_worker_count(tmp_path: Path):
    inline = tune("ts_flc", seed=8, backend="inline", results_path=tmp_path / "a.jsonl", **RUN)
    local = tune("ts_flc", seed=8, workers=2, results_path=tmp_path / "b.jsonl", **RUN)
    assert _final_key(local) == _final_key(inline)
    assert local.best_fitness == inline.best_fitness


def test_dask_local_cluster_runs_tasks_and_a_tuning_identically(tmp_path: Path):
    pytest.importorskip("distributed")
    from tuner.search.backends import DaskBackend

    with DaskBackend(workers=2, host="127.0.0.1") as backend:
        assert backend.workers == 2
        assert backend.client.scheduler.address.startswith("tls://127.0.0.1:")
        assert dict(backend.run(math.sqrt, SQUARES)) == {i: float(i) for i in range(7)}
    dask = tune("ts_flc", seed=8, backend="dask", workers=2, results_path=tmp_path / "d.jsonl",
                **RUN)  # fmt: skip
    inline = tune("ts_flc", seed=8, backend="inline", results_path=tmp_path / "i.jsonl", **RUN)
    assert _final_key(dask) == _final_key(inline)


def test_dask_backend_reports_an_unreachable_scheduler():
    pytest.importorskip("distributed")
    from tuner.search.backends import DaskBackend

    with pytest.raises(
        BackendError, match=r"cannot reach the Dask scheduler at tcp://127\.0\.0\.1:9"
    ):
        DaskBackend("tcp://127.0.0.1:9", connect_timeout=1.0)


def test_tune_with_an_unreachable_scheduler_is_a_one_line_error(tmp_path: Path, capsys):
    pytest.importorskip("distributed")
    from tuner import commands

    code = commands.tune(controller="ts_flc", particles=1, generations=0, backend="dask",
                         address="tcp://127.0.0.1:1", out=str(tmp_path), end_time=12.0)  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err[-1].startswith("error: cannot reach the Dask scheduler at tcp://127.0.0.1:1: ")
    assert len(err) == 2 and err[0].startswith("HPSO: ")  # the banner, then the error
    assert not list(tmp_path.iterdir())  # no results file: the same command can be run again


def _stranger(address: str) -> None:
    """Connect to ``address`` without the cluster's certificate and try to run code there."""
    from distributed import Client

    from tuner.search.backends import temporary_security

    security = temporary_security()  # a valid TLS client, but with its own self-signed pair
    with Client(address, security=security, timeout=3) as client:
        client.submit(os.getpid).result(timeout=3)


def test_dask_local_cluster_is_private(tmp_path: Path):
    pytest.importorskip("distributed")
    from distributed import Client
    from proc_sockets import children, sockets

    from tuner.search.backends import DaskBackend

    with DaskBackend(workers=1, host="127.0.0.1") as backend:
        address = backend.client.scheduler.address
        assert address.startswith("tls://127.0.0.1:")
        plain = address.replace("tls://", "tcp://")
        with pytest.raises((OSError, TimeoutError)):  # no TLS: the handshake never completes
            Client(plain, timeout=3)
        with pytest.raises((OSError, TimeoutError)):  # TLS, but not signed by the cluster's key
            _stranger(address)
        assert dict(backend.run(math.sqrt, [9.0])) == {0: 3.0}  # the tuner's own client works
        listening = [s for s in sockets(children(os.getpid())) if s.listening]
        assert len(listening) >= 3  # scheduler, a nanny, a worker (+ their HTTP servers)
        assert {s.host for s in listening} == {"127.0.0.1"}, listening
        assert 8787 not in {s.port for s in listening}  # no dashboard


# -- one evaluation -----------------------------------------------------------------------------
def _task(options: EvaluationOptions, tmp_path: Path, **overrides: float) -> EvaluationTask:
    space = build_space("sifoflc")
    task = make_task(0, 1, (space.lower + space.upper) / 2, space, options, tmp_path)
    return EvaluationTask(**{**task.__dict__, "overrides": {**task.overrides, **overrides}})


def test_a_good_run_is_scored_with_all_eight_metrics(tmp_path: Path):
    (rec,) = evaluate(_task(EvaluationOptions(engine="mission", end_time=12.0), tmp_path))
    assert rec.status == "ok" and rec.final and rec.attempt == 1
    assert len(rec.metrics) == 8 and math.isfinite(rec.fitness) and rec.fitness < 100.0
    assert rec.params["depth_controller.depth.sifoflc.r"] == -77.5
    assert rec.summary["duration_s"] == pytest.approx(12.0)
    assert rec.wall_time > 0 and rec.bag is None


def test_a_failing_run_is_penalised_and_retried_once(tmp_path: Path):
    opts = EvaluationOptions(engine="mission", end_time=12.0, penalty=777.0)
    bad = {"heading_controller.heading.sifoflc.alpha": 5.0}  # beyond the config's 1.99
    recs = evaluate(_task(opts, tmp_path, **bad))
    assert [(r.attempt, r.final, r.status, r.fitness) for r in recs] == [
        (1, False, "failed", 777.0),
        (2, True, "failed", 777.0),
    ]
    assert "alpha = 5.0" in recs[-1].message and recs[-1].metrics is None


def test_no_retries_when_asked(tmp_path: Path):
    opts = EvaluationOptions(engine="mission", end_time=12.0, retries=0)
    recs = evaluate(_task(opts, tmp_path, **{"heading_controller.heading.sifoflc.alpha": 5.0}))
    assert len(recs) == 1 and recs[0].final and recs[0].fitness == opts.penalty


def test_a_diverging_run_is_penalised_without_a_retry(tmp_path: Path):
    opts = EvaluationOptions(engine="mission", end_time=12.0, max_depth_error=0.05)
    (rec,) = evaluate(_task(opts, tmp_path))
    assert rec.status == "diverged" and rec.fitness == 1000.0 and rec.final
    assert "|depth error|" in rec.message and "> 0.05 m" in rec.message


def test_the_penalty_is_above_any_flown_fitness(tmp_path: Path):
    # The worst case the search can fly: the smallest gains of Table A1 on both axes.
    space = build_space("ts_flc")
    task = make_task(0, 0, space.lower, space, EvaluationOptions(engine="mission"), tmp_path)
    (rec,) = evaluate(task)
    assert rec.status == "ok" and rec.fitness < 100.0 < EvaluationOptions().penalty


def test_evaluation_options_are_checked():
    from auv_contract.paramspec import ConfigError

    with pytest.raises(ConfigError, match="engine = 'ros1' is not one of: graph, mission"):
        EvaluationOptions(engine="ros1")
    assert EvaluationOptions(end_time=300.0).wall_limit == 360.0
