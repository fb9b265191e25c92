"""Findings of the stability study (docs/stability.md) as assertions that can fail.

Numbers in the comments are as printed by ``python -m auv_studies.stability``; the bounds around
them are loose enough for numeric noise and tight enough to fail if the model, the signs or the
controllers change the finding.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_control_node.linear import controller_ss
from auv_control_node.paramfile import load_param_file
from auv_control_node.registry import CONTROLLER_TYPES
from auv_sim_node.plant import ConfiguredVehicle, PhysicsConfig
from auv_sim_node.trim import trim_level
from auv_sim_node.vehicle import load_vehicle
from auv_studies import missions as cl
from auv_studies.linear.cruise import (
    CruiseModel,
    cruise_model,
    full_stern_to_depth_zeros,
    munk_check,
    plane_eigenvalues,
    stern_to_depth,
    zero_anatomy,
)
from auv_studies.linear.describing import sifoflc_distance_at_limit
from auv_studies.linear.loops import cascade_measure, heading_measure
from auv_studies.linear.sweeps import direct_pd_sweep, direct_sifoflc_sweep, signed_log_grid
from tuner.mission import axis_setup_from_files


@pytest.fixture(scope="module")
def model() -> CruiseModel:
    return cruise_model()


def test_stern_to_depth_has_a_right_half_plane_zero_near_6_8_rad_s(model: CruiseModel):
    tf = stern_to_depth(model)
    rhp = tf.rhp_zeros
    assert len(rhp) == 1
    assert abs(rhp[0].imag) < 1e-9
    assert 6.6 < rhp[0].real < 7.0  # measured +6.7764 rad/s
    assert tf.gain < 0.0 < tf.low_frequency_sign()  # initially up, eventually down
    coupled = full_stern_to_depth_zeros(model)
    assert np.min(np.abs(coupled - rhp[0])) < 1e-2  # the 12-state model has it too (+6.7762)


def test_the_zero_is_fin_lift_against_fin_moment(model: CruiseModel):
    an = zero_anatomy(model)
    assert an.heave_accel < 0.0  # fin lift pushes the vehicle up (-0.2986 m/s^2 per rad)
    assert an.pitch_accel < 0.0  # fin moment pitches the nose down (-1.6923 1/s^2 per rad)
    assert 0.6 < an.lever_arm < 0.7  # the fin force acts 0.638 m aft of the CB
    assert an.initial_rise < 0.0  # nonlinear step: the vehicle first rises (-0.173 mm)
    assert 0.2 < an.crossing_time < 1.0  # and turns deeper after 0.47 s


def test_heave_pitch_and_sway_yaw_are_open_loop_unstable_because_of_munk(model):
    eig = plane_eigenvalues(model)
    lon = eig["longitudinal"][eig["longitudinal"].real > 1e-6]
    assert len(lon) == 2 and abs(lon[0].imag) > 0.05  # oscillatory pair +0.4361 +- 0.1602j
    assert all(0.3 < e.real < 0.6 for e in lon)
    lat = eig["lateral"][eig["lateral"].real > 1e-6]
    assert len(lat) == 1 and abs(lat[0].imag) < 1e-9 and 0.9 < lat[0].real < 1.2  # +1.0228
    munk = munk_check()
    assert max(munk["longitudinal"].real) < 1e-6
    assert max(munk["lateral"].real) < 1e-6


def test_the_paper_sifoflc_saturates_the_fins_within_millimetres():
    d = sifoflc_distance_at_limit({"alpha": 1.21, "r": -102.50})
    assert 2.2e-3 < d < 2.5e-3  # 2.35 mm of signed distance


def test_no_depth_error_pd_stabilises_the_depth_plane_at_20_hz(model: CruiseModel):
    res = direct_pd_sweep(model, 0.05, num=13)
    assert res.stable_fraction == 0.0 and res.best > 1.0  # best 1.0154 on the 41 x 41 grid


def test_no_paper_range_sifoflc_stabilises_the_direct_structure_at_20_hz(model):
    alphas = np.round(np.arange(0.1, 1.5001, 0.1), 2)
    rs = signed_log_grid(-3, 3, 13, zero=False)
    res = direct_sifoflc_sweep(model, 0.05, alphas, rs)
    assert res.stable_fraction == 0.0 and res.best > 1.0


@pytest.mark.parametrize("type_name", CONTROLLER_TYPES)
def test_working_files_load_and_are_linearly_stable_from_10_to_100_hz(type_name, model):
    path = cl.param_file(f"{type_name}_cascade")
    params = load_param_file(path)
    assert params["structure"] == "cascade"
    setup = axis_setup_from_files(path, controller_type=type_name, structure="cascade")
    assert set(setup.params) == {"heading", "cascade_depth", "cascade_pitch"}
    for rate in cl.RATES_HZ:
        h = 1.0 / rate
        outer = controller_ss(type_name, params["cascade_depth"][type_name], h)
        inner = controller_ss(type_name, params["cascade_pitch"][type_name], h)
        heading = controller_ss(type_name, params["heading"][type_name], h)
        assert cascade_measure(model, outer, inner) < 1.0
        assert heading_measure(model, heading) < 1.0


def _trim_speed() -> float:
    """Straight-and-level speed of the loaded vehicle at the missions' neutral ballast [m/s]."""
    return trim_level(ConfiguredVehicle(load_vehicle(), PhysicsConfig(ballast="neutral"))).u


def test_working_cascade_sifoflc_tracks_the_spiral():
    res = cl.run_set(cl.working_set("sifoflc"), 20, end_time=100.0, window=50.0)
    m, x = res.metrics.summary, res.metrics.extras
    assert not x.diverged and math.isfinite(m.fitness) and m.metrics
    assert abs(m.final_depth_error_m) < 0.12  # 0.074 m (no integral action on the ramp)
    assert m.rms_yaw_error_last200_deg < 0.5  # 0.228 deg
    assert m.stern_saturated_pct < 1.0 and m.rudder_saturated_pct < 1.0
    assert x.stern_flips == 0.0 and x.pitch_oscillation < 0.5
    assert abs(m.cruise_speed_mps / _trim_speed() - 1.0) < 0.02 and m.peak_abs_pitch_deg < 10.0


def test_the_paper_sifoflc_set_is_a_bang_bang_limit_cycle():
    res = cl.run_set(cl.paper_set("sifoflc"), 20, end_time=100.0, window=50.0)
    m, x = res.metrics.summary, res.metrics.extras
    assert not x.diverged  # bounded, by the nonlinear hydrodynamics only
    assert m.stern_saturated_pct > 90.0  # 99.9 % over 300 s
    assert x.stern_saturated_window_pct > 90.0
    assert x.pitch_oscillation > 20.0  # +-41 deg over 300 s
    assert m.cruise_speed_mps < 0.88 * _trim_speed()  # 1.23 m/s instead of 1.54
    assert m.rudder_saturated_pct > 50.0  # the heading law chatters at 20 Hz (82 %)


def test_the_study_summary_is_the_main_jobs_record():
    """One record: a mission's study summary is :func:`summarize` of the same record."""
    from auv_score.summary import summarize
    from tuner.mission import run_mission

    heading, depth = cl.working_set("fopid").setups(0.05)
    rec = run_mission(cl.mission_spec(heading, depth, end_time=60.0))
    study = cl.mission_summary(rec, window=20.0)
    assert study.summary == summarize(rec.to_run())
    assert study.extras.window_s == 20.0 and not study.extras.diverged
    row = study.as_dict()
    assert row["fitness"] == study.summary.fitness and "pitch_oscillation" in row


def test_a_diverged_mission_is_summarized_but_not_scored():
    from tuner.mission import run_mission

    heading, depth = cl.paper_set("sifoflc").setups(0.05)
    rec = run_mission(cl.mission_spec(heading, depth, end_time=20.0), divergence_depth=1.0)
    assert rec.diverged
    study = cl.mission_summary(rec)
    assert study.extras.diverged and study.summary.metrics == {}
    assert math.isnan(study.summary.fitness) and math.isfinite(study.summary.peak_abs_pitch_deg)
