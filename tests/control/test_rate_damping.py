"""Gyro rate damping (AxisConfig yaw_rate_damping, pitch_rate_damping): the fin term on the
Euler rate, its hold on a missing rate, and its small-signal model in the gain check."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from linear_flight import fly_linear

from auv_contract.errors import ConfigError
from auv_control_node.axis import AxisController, Measurement
from auv_control_node.paramfile import packaged_param_file
from auv_control_node.safety import check_law
from tuner.mission import axis_setup_from_files

PARAMS = packaged_param_file("fopid").parent
FOPID = PARAMS / "fopid_cascade.yaml"
SIFOFLC = (PARAMS / "sifoflc_cascade.yaml",)


def _law(axis: str, *files, **changes) -> AxisController:
    setup = axis_setup_from_files(*files, controller_type=files[0].stem.split("_")[0])
    return AxisController(axis, dataclasses.replace(setup.cfg, **changes), setup.params)


def test_off_it_is_the_axis_without_rates():
    meas = [Measurement(psi=0.01 * math.sin(0.3 * k), z=0.1, theta=0.02) for k in range(40)]
    with_rates = [dataclasses.replace(m, phi=0.1, q=0.3, r=-0.2) for m in meas]
    plain, off = _law("heading", FOPID), _law("heading", FOPID)
    assert [plain.step(m, 0.0, 0.0) for m in meas] == [off.step(m, 0.0, 0.0) for m in with_rates]
    assert plain.held == 0


def test_the_term_is_k_times_the_euler_rate_error_on_top_of_the_law():
    k, phi, theta, q, r, r_ref = 2.0, 0.2, -0.1, 0.01, 0.03, 0.042
    meas = Measurement(psi=0.0, z=0.0, theta=theta, phi=phi, q=q, r=r)
    base = _law("heading", FOPID).step(meas, 0.0, 0.0, yaw_rate=r_ref)
    damped = _law("heading", FOPID, yaw_rate_damping=k).step(meas, 0.0, 0.0, yaw_rate=r_ref)
    psi_dot = (q * math.sin(phi) + r * math.cos(phi)) / math.cos(theta)
    assert damped - base == pytest.approx(k * (psi_dot - r_ref), rel=1e-12)
    base = _law("depth", FOPID).step(meas, 0.0, 0.0)
    damped = _law("depth", FOPID, pitch_rate_damping=k).step(meas, 0.0, 0.0)
    theta_dot = q * math.cos(phi) - r * math.sin(phi)
    assert damped - base == pytest.approx(k * theta_dot, rel=1e-12)


def test_a_missing_rate_holds_the_fin_only_when_the_axis_damps():
    law = _law("heading", FOPID, yaw_rate_damping=1.0)
    first = law.step(Measurement(psi=0.01, z=0.0, theta=0.0, phi=0.0, q=0.0, r=0.01), 0.0, 0.0)
    assert law.step(Measurement(psi=0.02, z=0.0, theta=0.0), 0.0, 0.0) == first
    assert law.held == 1
    undamped = _law("heading", FOPID)
    undamped.step(Measurement(psi=0.02, z=0.0, theta=0.0), 0.0, 0.0)
    assert undamped.held == 0


def test_the_damping_cannot_change_during_a_run_nor_be_negative():
    law = _law("depth", FOPID)
    with pytest.raises(ConfigError, match="cannot change during a run"):
        law.set_run_config(dataclasses.replace(law.cfg, pitch_rate_damping=1.0))
    with pytest.raises(ConfigError, match="yaw_rate_damping"):
        dataclasses.replace(law.cfg, yaw_rate_damping=-1.0)


@pytest.mark.parametrize("k", [0.5, 3.0])
def test_the_heading_loop_model_with_damping_is_what_the_axis_does(k: float):
    law = _law("heading", FOPID, yaw_rate_damping=k, yaw_filter_tau=0.5)
    flown, model = fly_linear(law, np.array([[1e-5], [2e-6], [0.0], [0.0], [0.0]]), 300)
    np.testing.assert_allclose(flown, model, rtol=0, atol=1e-9 * np.abs(flown).max())


def test_the_cascade_loop_model_with_damping_is_what_the_axis_does():
    law = _law("depth", FOPID, pitch_rate_damping=1.5, depth_filter_tau=0.5, pitch_filter_tau=0.2)
    flown, model = fly_linear(law, np.array([[1e-5], [1e-6], [0.0], [0.0]]), 300)
    np.testing.assert_allclose(flown, model, rtol=0, atol=1e-9 * np.abs(flown).max())


def test_damping_buys_back_the_margin_a_heavy_filter_costs():
    """The working SIFOFLC heading with a 1 s yaw filter is refused undamped and accepted with
    2 rad/(rad/s) of yaw rate damping; far too much damping is refused again (the sampled loop
    goes unstable)."""
    filtered = check_law(_law("heading", *SIFOFLC, yaw_filter_tau=1.0))
    damped = check_law(_law("heading", *SIFOFLC, yaw_filter_tau=1.0, yaw_rate_damping=2.0))
    excessive = check_law(_law("heading", *SIFOFLC, yaw_filter_tau=1.0, yaw_rate_damping=40.0))
    assert not filtered.safe and damped.safe and not excessive.safe
    assert damped.modulus_margin > 0.4
    assert "unstable" in excessive.reason


def test_the_node_and_the_plain_loop_measure_the_same_rates_and_roll():
    """The controller node decodes the odom_ned bytes the simulator publishes into the same
    Measurement the plain loop (tuner.mission.measure) takes from the state."""
    from auv_contract.convert import odometry_ned_bytes
    from auv_control_node.ros.node import measurement
    from tuner.mission import measure

    state = (1.0, -2.0, 3.0, 0.12, -0.07, 2.9, 1.5, 0.02, -0.03, 0.004, -0.011, 0.042)
    _, decoded = measurement(odometry_ned_bytes(state, 5_000_000))
    expected = measure(state)
    for field in ("psi", "z", "theta", "u", "phi", "q", "r"):
        assert getattr(decoded, field) == pytest.approx(getattr(expected, field), abs=1e-15)
    assert (decoded.phi, decoded.q, decoded.r) == pytest.approx((0.12, -0.011, 0.042), abs=1e-12)
