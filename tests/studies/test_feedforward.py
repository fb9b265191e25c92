"""The steady spiral of the nonlinear model, and the aids on the working sets (plain loop)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_control_node.paramfile import packaged_param_file
from auv_score.summary import summarize
from auv_sim_node.dynamics import STATE_INDEX
from auv_studies.feedforward import steady_spiral, yaw_rate_ff_gain
from tuner.mission import MissionSpec, axis_setup_from_files, run_mission

I = STATE_INDEX  # noqa: E741
YAW_RATE, DEPTH_RATE = math.radians(720.0) / 300.0, 30.0 / 300.0  # the mission's ramps


def _spec(*, ff: bool, ki: float = 0.0, gain: float = 0.0) -> MissionSpec:
    f = packaged_param_file("sifoflc").with_name("sifoflc_cascade.yaml")
    heading = axis_setup_from_files(f, feedforward=ff, yaw_rate_ff_gain=gain)
    depth = axis_setup_from_files(f, feedforward=ff)
    if ki:
        stages = {k: dict(v) for k, v in depth.params.items()}
        stages["cascade_depth"]["integral"] = {"ki": -ki}
        depth = dataclasses.replace(depth, params=stages)
        stages = {k: dict(v) for k, v in heading.params.items()}
        stages["heading"]["integral"] = {"ki": ki}
        heading = dataclasses.replace(heading, params=stages)
    return MissionSpec(heading=heading, depth=depth)


@pytest.fixture(scope="module")
def spiral():
    return steady_spiral(YAW_RATE, DEPTH_RATE)


def test_the_steady_spiral_is_an_equilibrium_of_the_helix(spiral):
    assert spiral.residual < 1e-10
    s = spiral.state
    psi_dot = (s[I["q"]] * math.sin(s[I["phi"]]) + s[I["r"]] * math.cos(s[I["phi"]])) / math.cos(
        s[I["theta"]]
    )
    assert psi_dot == pytest.approx(YAW_RATE, abs=1e-12)


def test_closed_loop_with_both_aids_settles_on_the_steady_spiral(spiral):
    # Integral action and feed-forward take the tracking errors to zero: the late part of the
    # closed-loop mission must then sit on the independent steady solution.
    gain = yaw_rate_ff_gain(YAW_RATE, DEPTH_RATE)
    rec = run_mission(_spec(ff=True, ki=0.05, gain=gain))
    late = rec.t >= 200.0
    fins = np.column_stack((rec.rudder, rec.stern))[late]
    assert np.nanmean(fins, axis=0) == pytest.approx((spiral.rudder, spiral.stern), abs=1e-4)
    for name in ("phi", "theta", "u", "v", "w"):
        assert np.mean(rec.state[late, I[name]]) == pytest.approx(spiral.state[I[name]], abs=1e-4)


def test_aids_remove_the_working_sets_steady_errors():
    without = summarize(run_mission(_spec(ff=False)).to_run())
    ff = summarize(
        run_mission(_spec(ff=True, gain=yaw_rate_ff_gain(YAW_RATE, DEPTH_RATE))).to_run()
    )
    both = summarize(run_mission(_spec(ff=True, ki=0.05)).to_run())
    assert without.rms_depth_error_last200_m > 0.05  # the 7 cm of a law without integral action
    assert ff.rms_yaw_error_last200_deg < 0.05 * without.rms_yaw_error_last200_deg
    assert ff.rms_depth_error_last200_m < 0.3 * without.rms_depth_error_last200_m
    assert both.rms_depth_error_last200_m < 1e-3 and both.fitness < without.fitness
