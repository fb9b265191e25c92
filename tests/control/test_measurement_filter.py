"""The measurement filters (auv_control_node.measurement_filter): the discrete first-order
low-pass, its place in the axis, and its small-signal model in the gain check's loops."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from auv_contract.errors import ConfigError
from auv_control_node.axis import AxisConfig, AxisController, Measurement
from auv_control_node.closed_loop import cascade_loop, single_loop
from auv_control_node.linear import controller_ss
from auv_control_node.measurement_filter import LowPass, augment, filter_gain
from auv_control_node.paramfile import packaged_param_file
from auv_control_node.safety import _PSI, _THETA, _Z, _sampled, check_law
from auv_control_node.tracking import RUDDER_SIGN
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


def _fly_linear(law: AxisController, a, b, rows, x0: np.ndarray, n: int) -> np.ndarray:
    """The axis (its real cores and filters) on the sampled linear plant: the plant states."""
    x, out = x0.copy(), []
    for _ in range(n):
        out.append(x.ravel().copy())
        y = {name: (row @ x).item() for name, row in rows.items()}
        meas = Measurement(psi=y.get("psi", 0.0), z=y.get("z", 0.0), theta=y.get("theta", 0.0))
        fin = law.step(meas, 0.0, 0.0)
        x = a @ x + b * fin
    return np.array(out)


def _model_states(acl: np.ndarray, x0: np.ndarray, n: int) -> np.ndarray:
    """The plant states of the closed-loop matrix from x0, the filters at the first measurement
    (0: the output starts at 0) and the controller at rest."""
    z = np.zeros((acl.shape[0], 1))
    z[: len(x0)] = x0
    out = []
    for _ in range(n):
        out.append(z[: len(x0)].ravel().copy())
        z = acl @ z
    return np.array(out)


@pytest.mark.parametrize("tau", [0.0, 0.4, 1.0])
def test_the_heading_loop_model_with_a_filter_is_what_the_axis_does(tau: float):
    """From rest at zero error, the closed-loop matrix of the gain check (plant augmented with
    the filter, the registry's FOPID model) steps exactly as the axis's cores and filter on the
    same sampled plant."""
    setup = axis_setup_from_files(FOPID, controller_type="fopid")
    cfg = dataclasses.replace(setup.cfg, yaw_filter_tau=tau)
    law = AxisController("heading", cfg, setup.params)
    a, b = _sampled(1.5436, H, "lateral")
    x0 = np.array([[1e-5], [2e-6], [0.0], [0.0], [0.0]])  # v, r, psi = 0, p, phi
    flown = _fly_linear(law, a, b, {"psi": _PSI}, x0, 300)
    aa, bb, (psi,) = augment(a, b, [_PSI], [filter_gain(tau, H)])
    ctrl = controller_ss("fopid", law.config_of("heading", "fopid"), H)
    acl = single_loop(aa, bb, psi, ctrl, RUDDER_SIGN)
    np.testing.assert_allclose(flown, _model_states(acl, x0, 300), rtol=0,
                               atol=1e-9 * np.abs(flown).max())  # fmt: skip


def test_the_cascade_loop_model_with_filters_is_what_the_axis_does():
    setup = axis_setup_from_files(FOPID, controller_type="fopid")
    cfg = dataclasses.replace(setup.cfg, depth_filter_tau=1.0, pitch_filter_tau=0.1)
    law = AxisController("depth", cfg, setup.params)
    a, b = _sampled(1.5436, H, "longitudinal")
    x0 = np.array([[1e-5], [1e-6], [0.0], [0.0]])  # w, q, z = 0, theta = 0
    flown = _fly_linear(law, a, b, {"z": _Z, "theta": _THETA}, x0, 300)
    aa, bb, (z_row, th_row) = augment(a, b, [_Z, _THETA], [filter_gain(1.0, H),
                                                           filter_gain(0.1, H)])  # fmt: skip
    outer = controller_ss("fopid", law.config_of("cascade_depth", "fopid"), H)
    inner = controller_ss("fopid", law.config_of("cascade_pitch", "fopid"), H)
    acl = cascade_loop(aa, bb, z_row, th_row, outer, inner)
    np.testing.assert_allclose(flown, _model_states(acl, x0, 300), rtol=0,
                               atol=1e-9 * np.abs(flown).max())  # fmt: skip


def test_the_gain_check_sees_the_lag_a_filter_adds():
    setup = axis_setup_from_files(FOPID, controller_type="fopid")
    base = check_law(AxisController("heading", setup.cfg, setup.params))
    slow = dataclasses.replace(setup.cfg, yaw_filter_tau=20.0)
    lagged = check_law(AxisController("heading", slow, setup.params))
    assert base.safe and not lagged.safe
    assert "heading" in lagged.reason
