"""The shipped robust sets (auv_control_node/params/*_robust.yaml, python -m auv_studies.verdict
--ship): complete over the graph's own controller files, they fly as they were tuned (their
recorded nominal score to 1e-9), pass the gain check, and the graph flies them as the plain loop."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from auv_control_node.paramfile import load_param_file, packaged_param_file
from auv_control_node.registry import CONTROLLER_TYPES
from auv_control_node.safety import check_law
from auv_score.objectives import score_run
from tuner.mission import MissionSpec, axis_setup_from_files, run_mission

PARAMS = packaged_param_file("sifoflc").parent
GRAPH_FILES = tuple(PARAMS / f"{t}_cascade.yaml" for t in ("fopid", "ts_flc", "sifoflc"))
"""The default graph's controller files, in its order (auv_launch/graphs/spiral_dive.yaml)."""


def _files(type_name: str) -> tuple[Path, ...]:
    return (*GRAPH_FILES, PARAMS / f"{type_name}_robust.yaml")


@pytest.mark.parametrize("type_name", CONTROLLER_TYPES)
def test_a_robust_set_flies_as_it_was_tuned(type_name: str):
    files = _files(type_name)
    params = load_param_file(files[-1])
    assert params["controller_type"] == type_name and params["feedforward_speed"] == 1.5436
    header = files[-1].read_text(encoding="utf-8")
    recorded = float(re.search(r"# nominal tracking score: (\S+)", header).group(1))
    axes = {"heading": axis_setup_from_files(*files), "depth": axis_setup_from_files(*files)}
    rec = run_mission(MissionSpec(**axes), shadow=False)
    assert score_run(rec.to_run(), "tracking").value == pytest.approx(recorded, rel=0, abs=1e-9)
    for axis, setup in axes.items():
        assert check_law(setup.law(axis)).safe


@pytest.mark.graph
def test_the_graph_flies_a_robust_set_as_the_plain_loop(tmp_path: Path):
    from auv_launch.launch import launch
    from auv_score.bagdata import load_run
    from tuner.spiral_graph import spiral_dive_graph

    files = _files("sifoflc")
    desc, overrides = spiral_dive_graph("sifoflc", files[-1], 20.0, over_graph_files=True)
    result = launch(desc, mode="composed", overrides=overrides, run_dir=tmp_path, timeout=120)
    assert result.ok, result.message
    run = load_run(tmp_path / "spiral_dive.mcap")
    axes = {"heading": axis_setup_from_files(*files), "depth": axis_setup_from_files(*files)}
    ref = run_mission(MissionSpec(**axes, end_time=20.0))
    assert np.array_equal(run.state[:, [0, 1, 2, 6, 7, 8]], ref.state[:, [0, 1, 2, 6, 7, 8]])
    assert np.array_equal(run.stern[:-1], ref.stern[:-1])
