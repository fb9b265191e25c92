"""Objectives and constraints as data (auv_score.objectives): the packaged file, the measures,
feasibility and the relay rule."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_score.bagdata import RunData
from auv_score.errors import ScoringFileError
from auv_score.metric_set import read_data
from auv_score.objectives import load_objectives, parse_objectives, reversals, score_run
from auv_score.summary import summarize

H = 0.05
LIM = FIN_LIMIT_DEFAULT


def _run(stern: np.ndarray, rudder: np.ndarray | None = None, depth_error: float = 0.0) -> RunData:
    t = np.arange(stern.size) * H
    state = np.zeros((t.size, 12))
    state[:, 2] = -depth_error  # z_ref - z = depth_error
    rud = np.zeros(t.size) if rudder is None else rudder
    return RunData(Path("synthetic"), t, state, np.zeros(t.size), np.zeros(t.size), rud, stern,
                   False, "profile")  # fmt: skip


def _relay(n: int = 6001, period: float = 3.0) -> np.ndarray:
    t = np.arange(n) * H
    return np.where(np.sin(2 * math.pi * t / period) >= 0, LIM, -LIM)


def test_reversals_count_moves_beyond_the_hysteresis_only():
    t = np.arange(0, 100, H)
    tri = np.radians(5.0) * np.sign(np.sin(2 * math.pi * t / 10.0))  # 10 s square wave
    assert reversals(tri, math.radians(1.0)) == 19  # 20 edges in 100 s, the first sets direction
    rng = np.random.default_rng(1)
    small = np.radians(0.3) * rng.standard_normal(t.size)  # +-0.3 deg noise: no 1 deg move
    assert reversals(np.clip(small, -np.radians(0.49), np.radians(0.49)), math.radians(1.0)) == 0
    assert reversals(np.array([0.0, 1.0, np.nan, 0.0, 1.0]), 0.5) == 2


def test_the_default_objective_is_the_papers_eq12_unchanged():
    oset = load_objectives()
    assert oset.get("eq12").constraints == () and oset.get("eq12").kind == "eq12"
    run = _run(np.full(6001, 0.01))
    res = score_run(run)
    assert res.value == res.raw == summarize(run).fitness == res.eq12 and res.feasible


def test_a_relay_cycle_is_infeasible_named_and_counted():
    run = _run(_relay(), depth_error=0.2)
    res = score_run(run, "tracking")
    assert not res.feasible and res.relay == ("stern",)
    assert res.violations == ("stern_at_limit", "stern_reversals")
    assert res.constraints["stern_at_limit"] == pytest.approx(1.0)
    assert res.constraints["stern_reversals"] == pytest.approx(2 / 3.0, abs=0.01)  # 2 per period
    assert res.terms["z_rms"] == pytest.approx(0.2)
    oset = load_objectives()
    excess = math.log(1.0 / 0.01) + math.log(res.constraints["stern_reversals"] / 0.1)
    assert res.value == pytest.approx(oset.infeasible_offset + res.raw + excess)
    assert "infeasible: stern_at_limit, stern_reversals" in res.describe()
    paper = score_run(run)  # the paper's objective does not exclude it
    assert paper.feasible and paper.relay == ("stern",)


def test_the_tracking_objective_keeps_measuring_a_still_run():
    quiet = score_run(_run(np.zeros(6001), depth_error=0.01), "tracking")
    assert quiet.feasible and quiet.raw == pytest.approx(math.log(2.0))  # z_rms at its scale
    assert quiet.terms["stern_rate"] == 0.0


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (
            lambda d: d["constraints"]["stern_at_limit"].update(measure="mean_abs_rate"),
            "a constraint",
        ),
        (lambda d: d["objectives"]["tracking"]["constraints"].append("x"), r"unknown \['x'\]"),
        (lambda d: d["objectives"]["tracking"]["terms"][0].update(signal="q"), r"signal = 'q'"),
        (lambda d: d["constraints"]["stern_reversals"].pop("hysteresis"), "hysteresis"),
        (lambda d: d.pop("window"), r"missing \['window'\]"),
    ],
)
def test_file_errors_name_the_key(edit, match):
    where, data = read_data("objectives.yaml", None)
    edit(data)
    with pytest.raises(ScoringFileError, match=match) as info:
        parse_objectives(data, where)
    assert "objectives.yaml" in str(info.value)
