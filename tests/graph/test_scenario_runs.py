"""A scenario flies the same in the graph as in the plain loop, and the bag says which it flew."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from auv_bag import open_bag
from auv_bag.recorder_config import RUN_METADATA
from auv_control_node.paramfile import packaged_param_file
from auv_launch.launch import launch
from auv_score.bagdata import load_run
from tuner.mission import MissionSpec, axis_setup_from_files, run_mission
from tuner.scenarios import parse_scenarios, scenario_run_overrides
from tuner.spiral_graph import spiral_dive_graph

pytestmark = pytest.mark.graph

END = 20.0
EVERYTHING = """source: a test of every condition at once
scenarios:
  everything:
    physics: {ballast: thesis, fin_time_constant: 0.1, fin_rate_limit: 0.35, initial_depth: 1.0}
    current: {speed: 0.3, from_deg: 200.0}
    sensors: {depth_noise: 0.03, yaw_noise: 0.01, latency_ticks: 1, seed: 5}
    coefficients:
      draw: {spread: 0.2, seed: 9}
"""


def test_a_scenario_in_the_graph_is_the_plain_loop_and_its_bag_names_it(tmp_path: Path):
    sc = parse_scenarios(EVERYTHING, where="everything.yaml").get("everything")
    f = packaged_param_file("sifoflc").with_name("sifoflc_cascade.yaml")
    desc, overrides = spiral_dive_graph("sifoflc", f, END)
    overrides.update(scenario_run_overrides(sc, tmp_path / "vehicle"))
    result = launch(desc, mode="composed", overrides=overrides, run_dir=tmp_path, timeout=120)
    assert result.ok, result.message
    bag = tmp_path / "spiral_dive.mcap"
    run = load_run(bag)
    axes = {"heading": axis_setup_from_files(f), "depth": axis_setup_from_files(f)}
    spec = MissionSpec(**axes, end_time=END)
    ref = run_mission(sc.apply(spec))
    assert ref.measured is not None  # the sensors were on: the bag's state is the truth
    assert np.array_equal(run.state[:, [0, 1, 2, 6, 7, 8]], ref.state[:, [0, 1, 2, 6, 7, 8]])
    assert np.array_equal(run.stern[:-1], ref.stern[:-1])
    assert np.array_equal(run.rudder[:-1], ref.rudder[:-1])
    record = open_bag(bag).metadata_record(RUN_METADATA)
    assert record is not None and record["scenario"] == "everything"
    assert record["scenario_digest"] == sc.digest()
    assert json.loads(record["scenario_spec"])["sensors"]["latency_ticks"] == 1


def _fly_graph(files: list[Path], sc, folder: Path) -> tuple:
    """(the bag's run, the plain loop's axis setups) of the spiral with ``files`` on both
    controllers in scenario ``sc``."""
    desc, overrides = spiral_dive_graph("sifoflc", files[-1], END)
    for node in ("heading_controller", "depth_controller"):
        desc = desc.with_param_files(node, files)
    overrides.update(scenario_run_overrides(sc, folder))
    result = launch(desc, mode="composed", overrides=overrides, run_dir=folder, timeout=120)
    assert result.ok, result.message
    axes = {"heading": axis_setup_from_files(*files), "depth": axis_setup_from_files(*files)}
    return load_run(folder / "spiral_dive.mcap"), axes


def test_the_water_speed_feedforward_in_a_current_is_the_plain_loop(tmp_path: Path):
    params = packaged_param_file("sifoflc").parent
    files = [params / "sifoflc_cascade.yaml", params / "aids_water.yaml"]
    sc = parse_scenarios(
        "source: t\nscenarios:\n  drift:\n    current: {speed: 0.3, from_deg: 45.0}\n",
        where="drift.yaml",
    ).get("drift")
    run, axes = _fly_graph(files, sc, tmp_path)
    ref = run_mission(sc.apply(MissionSpec(**axes, end_time=END)))
    assert axes["depth"].cfg.feedforward_speed > 0 and ref.current_ned != (0.0, 0.0, 0.0)
    assert np.array_equal(run.state[:, [0, 1, 2, 6, 7, 8]], ref.state[:, [0, 1, 2, 6, 7, 8]])
    assert np.array_equal(run.stern[:-1], ref.stern[:-1])


def test_gyro_damping_and_error_filters_under_noise_are_the_plain_loop(tmp_path: Path):
    """The rate damping reads the odometry's body rates and roll in the node as the plain loop
    reads them from the state, noise, bias and latency included."""
    params = packaged_param_file("sifoflc").parent
    overlay = tmp_path / "damped.yaml"
    overlay.write_text(
        "/**:\n  ros__parameters:\n    yaw_rate_damping: 2.0\n    pitch_rate_damping: 1.5\n"
        "    yaw_filter_tau: 0.5\n    depth_filter_tau: 0.5\n    pitch_filter_tau: 0.2\n"
    )
    files = [params / "sifoflc_cascade.yaml", overlay]
    sc = parse_scenarios(
        "source: t\nscenarios:\n  gyro:\n    sensors: {depth_noise: 0.05, yaw_noise: 0.017, "
        "rate_noise: 0.0035, rate_bias: [0.0, 0.001, -0.001], latency_ticks: 1, seed: 3}\n",
        where="gyro.yaml",
    ).get("gyro")
    run, axes = _fly_graph(files, sc, tmp_path)
    assert axes["heading"].cfg.yaw_rate_damping == 2.0
    ref = run_mission(sc.apply(MissionSpec(**axes, end_time=END)))
    assert np.array_equal(run.state[:, [0, 1, 2, 6, 7, 8]], ref.state[:, [0, 1, 2, 6, 7, 8]])
    assert np.array_equal(run.stern[:-1], ref.stern[:-1])
    assert np.array_equal(run.rudder[:-1], ref.rudder[:-1])
