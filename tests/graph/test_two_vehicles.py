"""Two vehicles in one world: one simulator, one /clock, one bag, each vehicle as if alone."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest

from auv_bag import open_bag
from auv_launch import load_description
from auv_launch.launch import launch
from auv_score.bagdata import load_run
from auv_score.cli import main as score_main
from auv_score.summary import summarize

pytestmark = pytest.mark.graph

GRAPHS = Path(__file__).resolve().parents[2] / "auv_launch" / "graphs"
END = 20.0
START2 = (0.0, 20.0, 2.0)  # remus2: 20 m east and 2 m down of remus1 (north, east, depth) [m]


def _run(graph: str, tmp: Path, overrides: dict) -> Path:
    result = launch(
        load_description(GRAPHS / f"{graph}.yaml"),
        mode="composed",
        run_dir=tmp,
        overrides={"auv_sim.end_time": END, **overrides},
        timeout=120,
    )
    assert result.ok, result.message
    return tmp / f"{graph}.mcap"


def test_each_vehicle_of_the_pair_flies_and_scores_as_it_does_alone(tmp_path):
    pair = _run("two_spirals", tmp_path / "pair", {"auv_sim.remus2.initial_position": START2})
    alone = {
        "/remus1": _run("spiral_dive", tmp_path / "one", {}),
        "/remus2": _run(
            "spiral_dive",
            tmp_path / "two",
            {"auv_sim.initial_east": START2[1], "auv_sim.initial_depth": START2[2]},
        ),
    }
    clocks = [m.log_time_ns for m in open_bag(pair).messages() if m.topic == "/clock"]
    assert len(clocks) == 401 and len(set(clocks)) == 401  # one clock: one message per tick
    for ns, solo in alone.items():
        both, one = load_run(pair, odom_topic=f"{ns}/odom_ned"), load_run(solo)
        assert both.t.shape == one.t.shape == (401,)
        assert np.array_equal(both.state, one.state), ns
        expected = summarize(one).fitness
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            assert score_main([str(pair), "--namespace", ns, "--json"]) == 0
        (row,) = json.loads(out.getvalue())
        assert abs(row["summary"]["fitness"] - expected) < 1e-9, ns
    starts = [load_run(pair, odom_topic=f"{ns}/odom_ned").state[0, :3] for ns in alone]
    assert starts[0].tolist() == [0.0, 0.0, 0.0] and starts[1].tolist() == list(START2)
