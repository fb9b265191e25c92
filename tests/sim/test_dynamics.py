"""Prestero's 6-DOF model: mass matrix, fast vs reference, equilibria, fin signs, current."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_sim_node.dynamics import STATE_INDEX, RemusModel, derivatives_numpy, mass_matrix
from auv_sim_node.plant import cruise_speed
from auv_sim_node.vehicle import VehicleParams, load_vehicle, with_ballast

I = STATE_INDEX  # noqa: E741


@pytest.fixture(scope="module")
def neutral() -> VehicleParams:
    return with_ballast(load_vehicle(), "neutral")


def _u_balance(v: VehicleParams) -> float:
    return math.sqrt(v.X_prop / -v.Xuu)  # X_prop + X_u|u| u|u| = 0


U_CRUISE = _u_balance(load_vehicle())


def _cruise(u: float = U_CRUISE, **kw: float) -> list[float]:
    x = [0.0] * 12
    x[I["z"]], x[I["u"]] = 10.0, u
    for name, value in kw.items():
        x[I[name]] = value
    return x


def _random_states(rng: np.random.Generator, n: int) -> np.ndarray:
    scale = np.array([50, 50, 30, 0.5, 0.5, 3.0, 0.8, 0.3, 0.3, 0.5, 0.3, 0.3])
    x = rng.normal(size=(n, 12)) * scale
    x[:, I["u"]] += 1.5
    return x


def test_mass_matrix_symmetric_positive_definite(neutral: VehicleParams):
    m = mass_matrix(neutral)
    assert m.shape == (6, 6)
    np.testing.assert_array_equal(m, m.T)
    assert np.all(np.linalg.eigvalsh(m) > 0.0)
    assert m[0, 0] == pytest.approx(neutral.m - neutral.Xud)
    assert m[0, 4] == m[4, 0] == pytest.approx(neutral.m * neutral.zg)


def test_mass_matrix_is_inverted_once(neutral: VehicleParams):
    model = RemusModel(neutral)
    np.testing.assert_allclose(model.mass_inverse @ mass_matrix(neutral), np.eye(6), atol=1e-14)


@pytest.mark.parametrize("current", [(0.0, 0.0, 0.0), (0.4, -0.3, 0.05)])
@pytest.mark.parametrize("ballast", ["neutral", "thesis"])
def test_fast_and_numpy_agree_on_random_states(current: tuple, ballast: str):
    params = with_ballast(load_vehicle(), ballast)
    model = RemusModel(params, current_ned=current)
    rng = np.random.default_rng(20010601)
    for x in _random_states(rng, 50):
        dr, ds = rng.uniform(-0.25, 0.25, size=2)
        fast = np.array(model.derivatives(list(x), dr, ds))
        ref = derivatives_numpy(x, dr, ds, params, current_ned=current)
        np.testing.assert_allclose(fast, ref, rtol=0.0, atol=1e-12 * max(1.0, np.abs(ref).max()))


def test_fast_and_numpy_agree_with_general_cg_and_cb_offsets(neutral: VehicleParams):
    # The REMUS file has xg = yg = xb = yb = zb = 0; the full Eq. 3/4 terms are still exercised.
    params = dataclasses.replace(neutral, xg=0.01, yg=-0.004, xb=0.003, yb=0.002, zb=-0.001)
    model = RemusModel(params, x_prop=2.0, k_prop=0.3, current_ned=(0.2, 0.1, -0.05))
    rng = np.random.default_rng(7)
    for x in _random_states(rng, 20):
        fast = np.array(model.derivatives(tuple(x), 0.1, -0.05))
        ref = derivatives_numpy(
            x, 0.1, -0.05, params, x_prop=2.0, k_prop=0.3, current_ned=(0.2, 0.1, -0.05)
        )
        np.testing.assert_allclose(fast, ref, rtol=0.0, atol=1e-12 * max(1.0, np.abs(ref).max()))


def test_returns_a_tuple_of_twelve_floats(neutral: VehicleParams):
    out = RemusModel(neutral).derivatives(_cruise(), 0.0, 0.0)
    assert isinstance(out, tuple)
    assert len(out) == 12
    assert all(type(v) is float for v in out)


def test_at_rest_neutral_without_thrust_nothing_moves(neutral: VehicleParams):
    model = RemusModel(neutral, x_prop=0.0, k_prop=0.0)  # model-level overrides (tests, studies)
    for psi in (0.0, 1.0, -2.5):
        x = [3.0, -4.0, 25.0, 0.0, 0.0, psi, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        assert model.derivatives(x, 0.0, 0.0) == (0.0,) * 12


def test_thesis_ballast_at_rest_rises():
    buoyant = dataclasses.replace(load_vehicle(), B=load_vehicle().W + 7.0)
    model = RemusModel(buoyant, x_prop=0.0, k_prop=0.0)
    xd = model.derivatives(_cruise(u=0.0), 0.0, 0.0)
    assert xd[I["w"]] < 0.0  # upward (NED z is down)
    assert (xd[I["v"]], xd[I["p"]], xd[I["r"]]) == (0.0, 0.0, 0.0)  # stays in the vertical plane


def test_surge_balance_at_cruise_speed(neutral: VehicleParams):
    assert cruise_speed(neutral) == _u_balance(neutral)
    xd = RemusModel(neutral).derivatives(_cruise(), 0.0, 0.0)
    assert xd[I["u"]] == pytest.approx(0.0, abs=1e-15)  # X_u|u| u|u| + X_prop = 0
    assert xd[I["x"]] == pytest.approx(U_CRUISE)
    assert xd[I["p"]] < 0.0  # K_prop < 0 starts a roll to port


def test_positive_stern_plane_pitches_nose_down(neutral: VehicleParams):
    model = RemusModel(neutral, k_prop=0.0)
    xd = model.derivatives(_cruise(), 0.0, math.radians(5.0))
    assert xd[I["q"]] < 0.0
    assert model.derivatives(_cruise(), 0.0, -math.radians(5.0))[I["q"]] > 0.0


def test_positive_rudder_yaws_nose_to_port(neutral: VehicleParams):
    # interface.py: positive rudder = trailing edge to port = nose to port, NED r < 0.
    model = RemusModel(neutral, k_prop=0.0)
    xd = model.derivatives(_cruise(), math.radians(5.0), 0.0)
    assert xd[I["r"]] < 0.0
    assert xd[I["v"]] > 0.0  # the tail is pushed to starboard


def test_rudder_response_is_mirror_symmetric(neutral: VehicleParams):
    model = RemusModel(neutral, k_prop=0.0)
    plus = model.derivatives(_cruise(), 0.1, 0.0)
    minus = model.derivatives(_cruise(), -0.1, 0.0)
    lateral = [I[n] for n in ("y", "phi", "psi", "v", "p", "r")]
    longitudinal = [I[n] for n in ("x", "z", "theta", "u", "w", "q")]
    for i in lateral:
        assert plus[i] == pytest.approx(-minus[i], abs=1e-15)
    for i in longitudinal:
        assert plus[i] == pytest.approx(minus[i], abs=1e-15)


def test_roll_offset_balances_propeller_torque(neutral: VehicleParams):
    phi = math.asin(neutral.K_prop / (neutral.zg * neutral.W))
    assert math.degrees(phi) == pytest.approx(-5.32, abs=0.01)  # Prestero: -5.3 deg at sea
    xd = RemusModel(neutral).derivatives(_cruise(phi=phi), 0.0, 0.0)
    assert max(abs(v) for v in xd[6:]) < 1e-15


def test_kinematics_heading_east(neutral: VehicleParams):
    xd = RemusModel(neutral).derivatives(_cruise(psi=math.pi / 2, r=0.1), 0.0, 0.0)
    assert xd[I["x"]] == pytest.approx(0.0, abs=1e-15)
    assert xd[I["y"]] == pytest.approx(U_CRUISE)
    assert xd[I["psi"]] == pytest.approx(0.1)


def test_drifting_with_the_current_feels_no_force(neutral: VehicleParams):
    current = (0.3, -0.4, 0.02)
    model = RemusModel(neutral, x_prop=0.0, k_prop=0.0, current_ned=current)
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # psi = 90 deg
    u, v, w = rot.T @ np.array(current)
    x = [0.0, 0.0, 10.0, 0.0, 0.0, math.pi / 2, u, v, w, 0.0, 0.0, 0.0]
    xd = model.derivatives(x, 0.0, 0.0)
    np.testing.assert_allclose(xd[:3], current, atol=1e-15)
    np.testing.assert_allclose(xd[3:], 0.0, atol=1e-15)


def test_current_only_shifts_the_flow_seen_by_the_hull(neutral: VehicleParams):
    # With omega = 0 the body accelerations depend on the water-relative velocity only.
    current = (0.25, 0.1, 0.0)
    still = RemusModel(neutral)
    moving = RemusModel(neutral, current_ned=current)
    x = _cruise(v=0.05, w=-0.02)
    x_abs = list(x)
    x_abs[I["u"]] += current[0]
    x_abs[I["v"]] += current[1]
    a, b = still.derivatives(x, 0.1, 0.1), moving.derivatives(x_abs, 0.1, 0.1)
    np.testing.assert_allclose(b[6:], a[6:], atol=1e-14)
    np.testing.assert_allclose(np.subtract(b[:2], a[:2]), current[:2], atol=1e-14)
