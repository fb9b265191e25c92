"""The error filters (auv_control_node.measurement_filter): the discrete first-order low-pass,
its place in the axis (on the error: no lag behind a ramp), and its small-signal model in the
gain check's loops."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest
from linear_flight import fly_linear

from auv_contract.errors import ConfigError
from auv_control_node.axis import AxisConfig, AxisController, Measurement
from auv_control_node.measurement_filter import LowPass, filter_gain
from auv_control_node.paramfile import packaged_param_file
from auv_control_node.safety import check_law
from tuner.mission import axis_setup_from_files

H = 0.05
FOPID = packaged_param_file("fopid").parent / "fopid_cascade.yaml"


def test_the_filter_is_the_exact_discretization_of_a_first_order_lag():
    f = LowPass(2.0, H)
    assert f.step(1.0) == 1.0  # the first measurement initialises it
    out = [f.step(0.0) for _ in range(40)]  # a step down from 1 to 0, held over each period
    np.testing.assert_allclose(out, np.exp(-H * np.arange(1, 41) / 2.0), rtol=1e-13)


def test_tau_zero_is_the_raw_measurement_and_bad_constants_are_refused():
    f = LowPass(0.0, H)
    assert not f.enabled and [f.step(x) for x in (3.0, -1.0)] == [3.0, -1.0]
    assert filter_gain(0.0, H) == 1.0
    with pytest.raises(ValueError, match="tau"):
        filter_gain(-1.0, H)
    with pytest.raises(ConfigError, match="yaw_filter_tau"):
        AxisConfig(yaw_filter_tau=-0.1)


def test_a_yaw_filter_is_continuous_through_180_degrees():
    f = LowPass(0.5, H, angle=True)
    yaws = [math.pi - 0.01, -math.pi + 0.01, -math.pi + 0.03]  # crossing +-180 deg
    out = [f.step(y) for y in yaws]
    assert all(abs(b - a) < 0.05 for a, b in itertools.pairwise(out))  # no 2 pi jump
    assert out[1] > math.pi - 0.01  # moved towards the next yaw, beyond +180 deg, unwrapped


def test_filters_off_leave_the_axis_bit_identical():
    setup = axis_setup_from_files(FOPID)
    plain = AxisController("heading", setup.cfg, setup.params)
    zero = AxisController("heading", dataclasses.replace(setup.cfg, yaw_filter_tau=0.0),
                          setup.params)  # fmt: skip
    filtered = AxisController("heading", dataclasses.replace(setup.cfg, yaw_filter_tau=1.0),
                              setup.params)  # fmt: skip
    meas = [Measurement(psi=0.01 * math.sin(0.3 * k), z=0.0, theta=0.0) for k in range(50)]
    a = [plain.step(m, 0.0, 0.0) for m in meas]
    assert [zero.step(m, 0.0, 0.0) for m in meas] == a
    assert [filtered.step(m, 0.0, 0.0) for m in meas] != a


def test_filter_constants_cannot_change_during_a_run():
    setup = axis_setup_from_files(FOPID)
    law = AxisController("depth", setup.cfg, setup.params)
    with pytest.raises(ConfigError, match="cannot change during a run"):
        law.set_run_config(dataclasses.replace(setup.cfg, depth_filter_tau=1.0))


@pytest.mark.parametrize("tau", [0.0, 0.4, 1.0])
def test_the_heading_loop_model_with_a_filter_is_what_the_axis_does(tau: float):
    """From rest at zero error, the gain check's closed-loop matrix (the filter in series before
    the registry's FOPID model) steps exactly as the axis's cores and filter on the same sampled
    plant."""
    setup = axis_setup_from_files(FOPID, controller_type="fopid")
    cfg = dataclasses.replace(setup.cfg, yaw_filter_tau=tau)
    law = AxisController("heading", cfg, setup.params)
    x0 = np.array([[1e-5], [2e-6], [0.0], [0.0], [0.0]])  # v, r, psi = 0, p, phi
    flown, model = fly_linear(law, x0, 300)
    np.testing.assert_allclose(flown, model, rtol=0, atol=1e-9 * np.abs(flown).max())


def test_the_cascade_loop_model_with_filters_is_what_the_axis_does():
    setup = axis_setup_from_files(FOPID, controller_type="fopid")
    cfg = dataclasses.replace(setup.cfg, depth_filter_tau=1.0, pitch_filter_tau=0.1)
    law = AxisController("depth", cfg, setup.params)
    x0 = np.array([[1e-5], [1e-6], [0.0], [0.0]])  # w, q, z = 0, theta = 0
    flown, model = fly_linear(law, x0, 300)
    np.testing.assert_allclose(flown, model, rtol=0, atol=1e-9 * np.abs(flown).max())


def test_a_filtered_error_has_no_lag_behind_a_ramp():
    """The filter is on the error: a measurement that follows a ramping reference exactly
    gives a zero error, however slow the filter (a filtered measurement would lag tau * rate)."""
    setup = axis_setup_from_files(FOPID)
    cfg = dataclasses.replace(setup.cfg, yaw_filter_tau=5.0)
    law, exact = (AxisController("heading", c, setup.params) for c in (cfg, setup.cfg))
    for k in range(200):
        ramp = 0.042 * k * H
        meas = Measurement(psi=ramp, z=0.0, theta=0.0)
        assert law.step(meas, 0.0, ramp) == exact.step(meas, 0.0, ramp)


def test_the_gain_check_sees_the_lag_a_filter_adds():
    setup = axis_setup_from_files(FOPID, controller_type="fopid")
    base = check_law(AxisController("heading", setup.cfg, setup.params))
    slow = dataclasses.replace(setup.cfg, yaw_filter_tau=20.0)
    lagged = check_law(AxisController("heading", slow, setup.params))
    assert base.safe and not lagged.safe
    assert "heading" in lagged.reason
