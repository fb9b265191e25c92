"""The quiet warm starts (auv_studies.quiet_starts, tuner/data/starts): each start file is what
the study writes, loads over the graph's files, is accepted by the nodes' gain check and lands in
the robust search box."""

from __future__ import annotations

from pathlib import Path

import pytest

from auv_control_node.paramfile import load_param_file
from auv_control_node.registry import CONTROLLER_TYPES
from auv_control_node.safety import check_law
from auv_studies.missions import param_file
from auv_studies.quiet_starts import GRAPH_FILES, Candidate, overlay, write_start
from tuner.mission import axis_setup_from_files
from tuner.search.evaluate import EvaluationOptions
from tuner.search.space import build_space
from tuner.search.tune import initial_positions

STARTS = Path(__file__).resolve().parents[2] / "tuner" / "data" / "starts"


def test_a_candidate_is_stage_fields_and_run_settings():
    params = overlay(
        "ts_flc", {"cascade_depth.r": -0.2, "heading.integral.ki": 0.0, "depth_filter_tau": 1.0}
    )
    assert params["cascade_depth"] == {"ts_flc": {"r": -0.2}}
    assert params["heading"] == {"integral": {"ki": 0.0}}
    assert params["depth_filter_tau"] == 1.0 and params["structure"] == "cascade"


def test_a_start_file_holds_the_aids_and_both_axes_best_points(tmp_path: Path):
    heading = Candidate({"heading.r": 2.0, "yaw_filter_tau": 0.2}, 1, 0.005, 0.0074)
    depth = Candidate({"cascade_pitch.r": -0.7, "depth_filter_tau": 1.0}, 2, 0.015, 0.1)
    path = write_start("ts_flc", heading, depth, tmp_path)
    params = load_param_file(path)
    assert params["heading"]["ts_flc"]["r"] == 2.0 and params["yaw_filter_tau"] == 0.2
    assert params["cascade_pitch"]["ts_flc"]["r"] == -0.7 and params["depth_filter_tau"] == 1.0
    assert params["feedforward_speed"] == 1.5436  # aids_water.yaml's
    assert "# depth: {'cascade_pitch.r': -0.7" in path.read_text()


@pytest.mark.parametrize("type_name", CONTROLLER_TYPES)
def test_every_start_is_accepted_and_in_the_robust_box(type_name: str):
    files = [param_file(f) for f in GRAPH_FILES]
    for start in (STARTS / f"{type_name}_quiet.yaml", STARTS / f"{type_name}_unfiltered.yaml"):
        for axis in ("heading", "depth"):
            setup = axis_setup_from_files(*files, start, controller_type=type_name)
            check = check_law(setup.law(axis))
            assert check.safe, (start.name, axis, check.reason)
        space = build_space(type_name, structure="cascade", aids=True, robust_ranges=True,
                            filters=True)  # fmt: skip
        (x,) = initial_positions(space, [start], EvaluationOptions())
        assert all(lo <= v <= hi for v, lo, hi in zip(x, space.lower, space.upper, strict=True)), (
            start.name,
            [
                (n, v)
                for n, v, lo, hi in zip(space.names, x, space.lower, space.upper, strict=True)
                if not lo <= v <= hi
            ],
        )
