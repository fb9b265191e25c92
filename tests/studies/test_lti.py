"""The linear analysis's algebra (auv_studies.linear) against python-control and known systems.

Where the study keeps its own code (the cores' first-order hold, the closed-loop matrices, the
modulus margin on its grid), python-control computes the same thing independently here.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest
import scipy.linalg as sla

from auv_control_node.linear import controller_ss, oustaloup_ss
from auv_control_node.paramfile import load_param_file
from auv_control_node.tracking import (
    PITCH_CMD_SIGN,
    RUDDER_SIGN,
    STERN_SIGN_CASCADE,
    STERN_SIGN_DIRECT,
)
from auv_studies.linear.cruise import CruiseModel, cruise_model
from auv_studies.linear.describing import invert_saturation_df, saturation_df
from auv_studies.linear.loops import (
    cascade_loop,
    fin_loop_response,
    frequency_grid,
    lateral_plant,
    longitudinal_plant,
    modulus_margin,
    single_loop,
)
from auv_studies.linear.lti import invariant_zeros, numerator, siso, to_control, zoh
from auv_studies.missions import param_file

H = 0.05


@pytest.fixture(scope="module")
def model() -> CruiseModel:
    return cruise_model()


def _working(type_name: str, stage: str) -> dict:
    return load_param_file(param_file(f"{type_name}_cascade"))[stage][type_name]


def test_zeros_poles_gain_and_numerator_of_a_known_system():
    """G(s) = 2 (s - 3)(s + 1) / ((s + 2)(s + 4)(s + 5)) in controllable canonical form."""
    den = np.poly([-2.0, -4.0, -5.0])
    num = 2.0 * np.poly([3.0, -1.0])
    a = np.vstack([-den[1:], np.eye(3)[:2]])
    b = np.array([[1.0], [0.0], [0.0]])
    c = num[None, :]
    np.testing.assert_allclose(invariant_zeros(a, b, c), [-1.0, 3.0], atol=1e-10)
    tf = siso(a, b, c)
    assert tf.gain == pytest.approx(2.0) and tf.rhp_zeros == pytest.approx([3.0])
    np.testing.assert_allclose(np.sort(tf.poles.real), [-5.0, -4.0, -2.0], atol=1e-10)
    np.testing.assert_allclose(numerator(a, b, c), num, atol=1e-12)
    s = 0.3 + 0.7j
    assert tf(s) == pytest.approx(2 * (s - 3) * (s + 1) / ((s + 2) * (s + 4) * (s + 5)))


def test_zoh_is_the_matrix_exponential_of_the_augmented_plane(model: CruiseModel):
    a, b, n = model.a_lon, model.b_lon, model.a_lon.shape[0]
    m = sla.expm(np.block([[a, b], [np.zeros((1, n + 1))]]) * H)
    ad, bd = zoh(a, b, H)
    np.testing.assert_allclose(ad, m[:n, :n], rtol=0, atol=1e-13)
    np.testing.assert_allclose(bd, m[:n, n:], rtol=0, atol=1e-13)


@pytest.mark.parametrize("alpha", [1.21, 0.6, 1.4, -0.5])
def test_the_cores_first_order_hold_is_the_triangle_hold_of_the_filter(alpha: float):
    """python-control's ``c2d(..., "foh")`` of the continuous filter: the same transfer function
    as the cores' own discretisation (other states, so the project keeps its own)."""
    w = np.logspace(-3, math.log10(math.pi / H) - 1e-6, 200)
    ours = oustaloup_ss(alpha, H).response(w)
    foh = ct.c2d(to_control(oustaloup_ss(alpha, None)), H, "foh")
    np.testing.assert_allclose(foh(np.exp(1j * w * H)), ours, rtol=1e-6)


def _same_spectrum(acl: np.ndarray, sys: ct.StateSpace) -> None:
    ours, theirs = np.sort_complex(np.linalg.eigvals(acl)), np.sort_complex(sys.poles())
    assert len(ours) == len(theirs)
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-8)


def test_the_single_loops_are_control_feedback(model: CruiseModel):
    cases = (
        (longitudinal_plant(model, H), "z", controller_ss("sifoflc", {"alpha": 1.21, "r": -102.5},
                                                          H), STERN_SIGN_DIRECT),
        (lateral_plant(model, H), "psi", controller_ss("fopid", _working("fopid", "heading"), H),
         RUDDER_SIGN),
    )  # fmt: skip
    for plant, out, ctrl, sign in cases:
        p = ct.ss(plant.a, plant.b, plant.outputs[out], 0, H)
        _same_spectrum(
            single_loop(plant, out, ctrl, sign), ct.feedback(sign * p * to_control(ctrl))
        )


@pytest.mark.parametrize("type_name", ["sifoflc", "fopid", "ts_flc"])
def test_the_cascade_loop_is_the_interconnection_of_its_blocks(type_name: str, model):
    plant = longitudinal_plant(model, H)
    outer = controller_ss(type_name, _working(type_name, "cascade_depth"), H)
    inner = controller_ss(type_name, _working(type_name, "cascade_pitch"), H)
    rows = np.vstack([plant.outputs["z"], plant.outputs["theta"]])
    blocks = [
        ct.ss(plant.a, plant.b, rows, np.zeros((2, 1)), H, inputs="fin", outputs=["z", "theta"]),
        ct.ss(*_mats(outer), H, inputs="e_z", outputs="u_o"),
        ct.ss(*_mats(inner), H, inputs="e_th", outputs="u_i"),
        ct.summing_junction(["ref", "-z"], "e_z"),
        ct.summing_junction(["theta_cmd", "-theta"], "e_th"),
        ct.ss([], [], [], [[PITCH_CMD_SIGN]], H, inputs="u_o", outputs="theta_cmd"),
        ct.ss([], [], [], [[STERN_SIGN_CASCADE]], H, inputs="u_i", outputs="fin"),
    ]
    closed = ct.interconnect(blocks, inplist=["ref"], outlist=["z"])
    _same_spectrum(cascade_loop(plant, outer, inner), closed)


def _mats(ctrl) -> tuple:
    return ctrl.a, ctrl.b, ctrl.c, [[ctrl.d]]


@pytest.mark.parametrize("type_name", ["sifoflc", "fopid", "ts_flc"])
def test_the_modulus_margin_on_the_grid_is_controls_stability_margin(type_name: str, model):
    """python-control refines between grid points: lower by at most the grid's resolution."""
    plant, w = lateral_plant(model, H), frequency_grid(H)
    ctrl = controller_ss(type_name, _working(type_name, "heading"), H)
    loop = fin_loop_response(plant, w, out="psi", ctrl=ctrl, fin_sign=RUDDER_SIGN)
    ours = modulus_margin(loop, w)
    theirs = ct.stability_margins(ct.frd(loop, w))[2]
    assert ours > 0.5 and theirs <= ours + 1e-12 and ours - theirs < 1e-5
    with pytest.raises(ValueError, match="one loop value per frequency"):
        modulus_margin(loop[:-1], w)


def test_the_saturation_describing_function():
    limit = math.radians(13.8)
    assert saturation_df(0.5 * limit, limit) == 1.0 and saturation_df(limit, limit) == 1.0
    ratio = 0.5
    expected = 2 / math.pi * (math.asin(ratio) + ratio * math.sqrt(1 - ratio**2))
    assert saturation_df(2 * limit, limit) == pytest.approx(expected, rel=1e-12)
    values = saturation_df(np.array([1.0, 3.0, 10.0]) * limit, limit)
    assert values.shape == (3,) and np.all(np.diff(values) < 0)
    assert invert_saturation_df(expected, limit) == pytest.approx(2 * limit, rel=1e-9)
