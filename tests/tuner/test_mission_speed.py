"""A mission record's speed over ground and through the water; the loop without shadow cores."""

from __future__ import annotations

import dataclasses

import numpy as np

from tuner.mission import MissionSpec, run_mission
from tuner.robustness import current_ned


def _run(current: tuple[float, float, float]):
    base = MissionSpec(end_time=20.0)
    physics = dataclasses.replace(base.physics, current_ned=current)
    return run_mission(dataclasses.replace(base, physics=physics))


def test_the_state_velocity_is_over_ground_and_water_speed_removes_the_current():
    still, drift = _run((0.0, 0.0, 0.0)), _run(current_ned(0.3, 90.0))
    assert drift.current_ned == current_ned(0.3, 90.0)
    np.testing.assert_array_equal(still.water_speed, still.speed)  # no current: the same
    # a uniform current only carries the vehicle: through the water it flies as in still water
    np.testing.assert_allclose(drift.water_speed, still.speed, rtol=0, atol=1e-7)  # rounding
    assert np.max(np.abs(drift.speed - still.speed)) > 0.05  # over ground it does not


def test_without_shadow_cores_the_commands_are_the_same_bit_for_bit():
    from auv_control_node.paramfile import packaged_param_file
    from tuner.mission import axis_setup_from_files

    params = packaged_param_file("sifoflc").parent
    files = [params / f"{t}_cascade.yaml" for t in ("ts_flc", "sifoflc", "fopid")]
    axes = {"heading": axis_setup_from_files(*files), "depth": axis_setup_from_files(*files)}
    spec = MissionSpec(**axes, end_time=30.0)
    assert spec.depth.cfg.swap_init == "shadow" and spec.depth.cfg.controller_type == "fopid"
    shadowed, alone = run_mission(spec), run_mission(spec, shadow=False)
    np.testing.assert_array_equal(shadowed.state, alone.state)
    np.testing.assert_array_equal(shadowed.stern, alone.stern)
    np.testing.assert_array_equal(shadowed.rudder, alone.rudder)
