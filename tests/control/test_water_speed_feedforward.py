"""The pitch feed-forward from the speed through the water (AxisConfig.feedforward_speed,
params/aids_water.yaml): the aided depth loop keeps its still-water RMS in a current from any
horizontal direction; from the odometry's u (over ground) it does not."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from auv_control_node.paramfile import packaged_param_file
from tuner.mission import MissionSpec, axis_setup_from_files, run_mission
from tuner.robustness import current_ned

TUNED = Path(__file__).resolve().parents[2] / "docs" / "stability_output" / "study_tuning_params"


def _spec(aids: str) -> MissionSpec:
    params = packaged_param_file("sifoflc").parent
    files = (params / "sifoflc_cascade.yaml", params / f"{aids}.yaml",
             TUNED / "sifoflc_cascade_aids_best.yaml")  # fmt: skip
    return MissionSpec(heading=axis_setup_from_files(*files), depth=axis_setup_from_files(*files))


def _depth_rms(spec: MissionSpec, from_deg: float | None) -> float:
    if from_deg is not None:
        physics = dataclasses.replace(spec.physics, current_ned=current_ned(0.3, from_deg))
        spec = dataclasses.replace(spec, physics=physics)
    rec = run_mission(spec)
    late = rec.t >= rec.t[-1] - 200.0
    return float(np.sqrt(np.mean((rec.depth_ref - rec.state[:, 2])[late] ** 2)))


def test_the_aided_depth_loop_keeps_its_rms_in_a_current_from_any_direction():
    water = _spec("aids_water")
    assert water.depth.cfg.feedforward_speed == 1.5436
    still = _depth_rms(water, None)
    assert still < 1e-5
    bound = max(2.0 * still, 1e-3)
    for from_deg in range(0, 360, 45):
        assert _depth_rms(water, from_deg) <= bound, from_deg
    ground = _spec("aids")  # the odometry's u over ground: the current enters the feed-forward
    assert ground.depth.cfg.feedforward_speed == 0.0
    assert _depth_rms(ground, 0.0) > 1e3 * _depth_rms(ground, None)
