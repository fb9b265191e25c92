"""The registry's small-signal models as state space (auv_control_node.linear) against the cores.

Each model is exact where the fin is not saturated: it steps as the core does, to round-off.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_control_node.linear import (
    StateSpace,
    backward_difference,
    controller_ss,
    has_continuous_model,
    oustaloup_ss,
    static_gain,
)
from auv_control_node.oustaloup import OustaloupFilter, oustaloup_response
from auv_control_node.paramfile import load_param_file, packaged_param_file
from auv_control_node.registry import CONTROLLER_TYPES, make_controller


def _run(ss: StateSpace, e: np.ndarray) -> np.ndarray:
    """The model's output for the input sequence ``e`` from a zero state."""
    xi = np.zeros((ss.a.shape[0], 1))
    u = np.empty_like(e)
    for k, ek in enumerate(e):
        u[k] = (ss.c @ xi).item() + ss.d * ek
        xi = ss.a @ xi + ss.b * ek
    return u


@pytest.mark.parametrize(("alpha", "int_order"), [(1.21, 0), (0.6, 0), (1.4, 0), (-0.5, 0),
                                                  (-1.0, -1), (-0.7, -1)])  # fmt: skip
def test_the_discrete_oustaloup_model_steps_exactly_as_the_filter(alpha: float, int_order: int):
    h = 0.05
    e = 0.01 * np.sin(np.arange(300) * 0.2) + 0.002 * np.arange(300) * h
    e[0] = 0.0  # both start from rest
    core = OustaloupFilter(alpha, h, int_order=int_order)
    u_core = np.array([core.step(float(ek)) for ek in e])
    u_lin = _run(oustaloup_ss(alpha, h, int_order=int_order), e)
    assert np.max(np.abs(u_core)) > 1e-3  # a real signal, not round-off
    np.testing.assert_allclose(u_lin, u_core, rtol=0, atol=1e-12)  # docs/stability.md: to 1e-12


@pytest.mark.parametrize("alpha", [1.21, 0.6, -0.4])
def test_the_continuous_oustaloup_model_is_the_filters_transfer_function(alpha: float):
    w = np.logspace(-4, 4, 200)
    ss = oustaloup_ss(alpha, None)
    assert ss.h is None and ss.a.shape == (4, 4)
    np.testing.assert_allclose(ss.response(w), oustaloup_response(w, alpha), rtol=1e-8)


def test_a_difference_branch_has_no_continuous_model():
    assert has_continuous_model("sifoflc", {}) and has_continuous_model("fopid", {})
    assert not has_continuous_model("ts_flc", {})
    with pytest.raises(ValueError, match="backward difference: give the period h"):
        controller_ss("ts_flc", {}, None)
    with pytest.raises(ValueError, match="direct form"):
        oustaloup_ss(1.5, 0.05, int_order=1)


def test_blocks_add_in_parallel_and_scale():
    h = 0.1
    diff, gain = backward_difference(h), static_gain(2.0, h)
    w = np.array([0.1, 1.0, 10.0])
    np.testing.assert_allclose(diff.response(w), (1.0 - np.exp(-1j * w * h)) / h, rtol=1e-12)
    both = diff.plus(gain).scaled(3.0, add_d=0.5)
    np.testing.assert_allclose(both.response(w), 3.0 * (diff.response(w) + 2.0) + 0.5, rtol=1e-12)
    assert both.a.shape == (1, 1) and gain.a.shape == (0, 0)
    with pytest.raises(ValueError, match="periods differ"):
        diff.plus(static_gain(1.0, 0.05))


def test_the_sifoflc_model_is_its_registered_branches():
    """u = k (D^alpha e + lam e), k = r / sqrt(1 + lam^2) for the default map (slope 1)."""
    h, cfg = 0.05, {"alpha": 0.8, "r": 2.0, "lam": 0.5}
    k = 2.0 / math.sqrt(1.25)
    w = np.logspace(-2, math.log10(math.pi / h) - 1e-9, 50)
    expected = k * (oustaloup_ss(0.8, h).response(w) + 0.5)
    np.testing.assert_allclose(controller_ss("sifoflc", cfg, h).response(w), expected, rtol=1e-9)


def test_the_linear_sifoflc_model_is_the_core_in_its_unsaturated_region():
    params, h = {"alpha": 1.21, "r": -0.5}, 0.05
    core = make_controller("sifoflc", params, h)
    ss = controller_ss("sifoflc", params, h)
    rng = np.random.default_rng(3)
    e = 0.05 * rng.standard_normal(200)
    e[0] = 0.0
    xi = np.zeros((ss.a.shape[0], 1))
    worst = 0.0
    for ek in e:
        u_lin = (ss.c @ xi).item() + ss.d * ek
        xi = ss.a @ xi + ss.b * ek
        u_core = core.step(float(ek))
        if abs(u_core) < 0.99 * math.radians(13.8):
            worst = max(worst, abs(u_core - u_lin))
    assert worst < 1e-9


def test_the_linear_ts_model_is_the_core_in_its_central_region():
    params, h = {"r": -0.7, "k_edot": 2.0}, 0.05
    core = make_controller("ts_flc", params, h)
    ss = controller_ss("ts_flc", params, h)
    e = 0.002 * np.sin(np.arange(100) * 0.3)
    xi = np.zeros((1, 1))
    for k, ek in enumerate(e):
        u_lin = (ss.c @ xi).item() + ss.d * ek
        xi = ss.a @ xi + ss.b * ek
        u_core = core.step(float(ek))
        if k > 0:  # the core starts with e_dot = 0, the model with e[-1] = 0
            assert abs(u_core - u_lin) < 1e-12


@pytest.mark.parametrize("type_name", CONTROLLER_TYPES)
def test_every_registered_linear_model_is_its_core_for_small_errors(type_name: str):
    """The registry's small-signal model of each type (paper set, heading) against its core."""
    params, h = load_param_file(packaged_param_file(type_name))["heading"][type_name], 0.05
    core = make_controller(type_name, params, h)
    ss = controller_ss(type_name, params, h)
    e = 1e-6 * np.sin(np.arange(200) * 0.3)  # e[0] = 0: both start from rest
    xi = np.zeros((ss.a.shape[0], 1))
    u_lin = np.empty_like(e)
    u_core = np.empty_like(e)
    for k, ek in enumerate(e):
        u_lin[k] = (ss.c @ xi).item() + ss.d * ek
        xi = ss.a @ xi + ss.b * ek
        u_core[k] = core.step(float(ek))
    assert np.max(np.abs(u_core)) < 0.5 * math.radians(13.8)  # unsaturated
    np.testing.assert_allclose(u_core, u_lin, rtol=0, atol=1e-9 * np.max(np.abs(u_core)))
