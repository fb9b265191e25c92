"""Straight-and-level trim and the open-loop eigenvalues of its linearisation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_sim_node.dynamics import STATE_INDEX
from auv_sim_node.simulator import PhysicsConfig
from auv_sim_node.trim import TrimError, TrimPoint, linearize, model_for, subsystem, trim_level
from auv_sim_node.vehicle import VehicleParams, load_vehicle

I = STATE_INDEX  # noqa: E741


@pytest.fixture(scope="module")
def vehicle() -> VehicleParams:
    return load_vehicle()


@pytest.fixture(scope="module")
def trims(vehicle: VehicleParams) -> dict[str, TrimPoint]:
    return {b: trim_level(vehicle, PhysicsConfig(ballast=b)) for b in ("neutral", "thesis")}


def _jacobians(vehicle: VehicleParams, trim: TrimPoint, ballast: str):
    return linearize(vehicle, PhysicsConfig(ballast=ballast), trim.state, (trim.rudder, trim.stern))


def test_neutral_trim_is_the_surge_balance_and_the_roll_offset(vehicle: VehicleParams, trims: dict):
    t = trims["neutral"]
    v = vehicle  # W = B (neutral): surge balance and roll balance K_prop = zg W sin(phi)
    assert t.u == pytest.approx(math.sqrt(v.X_prop / -v.Xuu), abs=1e-9)
    assert t.phi == pytest.approx(math.asin(v.K_prop / (v.zg * v.W)), abs=1e-9)
    assert t.theta == pytest.approx(0.0, abs=1e-9)
    assert (t.rudder, t.stern) == pytest.approx((0.0, 0.0), abs=1e-9)
    assert (t.state[I["v"]], t.state[I["w"]]) == pytest.approx((0.0, 0.0), abs=1e-9)
    assert t.residual < 1e-10


def test_thesis_ballast_trim(trims: dict):
    # Cross-check: the public port markaren/threepp (python/examples/auv, Remus.trim) gives
    # u = 1.477 m/s, theta = -2.69 deg, stern -9.3 deg at B = 306 N.
    t = trims["thesis"]
    assert t.u == pytest.approx(1.4766, abs=1e-4)
    assert math.degrees(t.theta) == pytest.approx(-2.685, abs=1e-3)
    assert math.degrees(t.stern) == pytest.approx(-9.338, abs=1e-3)
    assert math.degrees(t.rudder) == pytest.approx(-0.928, abs=1e-3)  # 7 N buoyancy, rolled
    assert math.degrees(t.phi) == pytest.approx(-5.322, abs=1e-3)


@pytest.mark.parametrize("ballast", ["neutral", "thesis"])
def test_trim_is_an_equilibrium(vehicle: VehicleParams, trims: dict, ballast: str):
    t = trims[ballast]
    xd = model_for(vehicle, PhysicsConfig(ballast=ballast)).derivatives(t.state, t.rudder, t.stern)
    assert max(abs(v) for v in xd[2:]) < 1e-10  # level, no rotation, no acceleration


def test_trim_uses_initial_depth_and_yaw(vehicle: VehicleParams):
    t = trim_level(vehicle, PhysicsConfig(initial_depth=12.0, initial_yaw=1.0))
    assert (t.state[I["z"]], t.state[I["psi"]]) == (12.0, 1.0)


def test_trim_failure_is_reported(vehicle: VehicleParams):
    # No thrust and positive buoyancy: no level flight exists.
    floating = dataclasses.replace(vehicle, X_prop=0.0, B=vehicle.W + 7.0)
    with pytest.raises(TrimError, match="trim did not converge"):
        trim_level(floating, PhysicsConfig(ballast="thesis"))


def test_jacobian_matches_the_model(vehicle: VehicleParams, trims: dict):
    t = trims["neutral"]
    a, b = _jacobians(vehicle, t, "neutral")
    assert a.shape == (12, 12)
    assert b.shape == (12, 2)
    model = model_for(vehicle, PhysicsConfig())
    # d(u_dot)/du = [M^-1]_uu * 2 X_u|u| u at the neutral trim (all other X, Z, M terms vanish).
    assert a[I["u"], I["u"]] == pytest.approx(
        model.mass_inverse[0, 0] * 2 * vehicle.Xuu * t.u, rel=1e-7
    )
    rng = np.random.default_rng(3)
    dx, du = 1e-5 * rng.normal(size=12), 1e-5 * rng.normal(size=2)
    f0 = np.array(model.derivatives(t.state, t.rudder, t.stern))
    f1 = np.array(
        model.derivatives(np.add(t.state, dx).tolist(), t.rudder + du[0], t.stern + du[1])
    )
    np.testing.assert_allclose(f1 - f0, a @ dx + b @ du, atol=1e-8)
    assert b[I["q"], 1] < 0.0  # positive stern plane: nose down
    assert b[I["r"], 0] < 0.0  # positive rudder: nose to port


def test_subsystems(vehicle: VehicleParams, trims: dict):
    a, b = _jacobians(vehicle, trims["neutral"], "neutral")
    al, bl = subsystem(a, b, "longitudinal")
    ay, by = subsystem(a, b, "lateral")
    assert (al.shape, bl.shape, ay.shape, by.shape) == ((4, 4), (4, 1), (5, 5), (5, 1))
    assert al[0, 0] == a[I["w"], I["w"]]
    assert by[1, 0] == b[I["r"], 0]
    with pytest.raises(ValueError, match="plane = 'vertical'"):
        subsystem(a, b, "vertical")


def _unstable(a: np.ndarray, idx: list[int]) -> np.ndarray:
    eig = np.linalg.eigvals(a[np.ix_(idx, idx)])
    return eig[eig.real > 1e-6]


# The reduced plane blocks (v, r) and (w, q, theta), not the full model: sway-yaw +0.85 1/s and
# heave-pitch +0.37 +- 0.40i 1/s at the THESIS-ballast trim (u = 1.477 m/s), the values ports that
# linearize the decoupled planes quote. At the W = B trim (u = 1.5436 m/s) the same blocks give
# faster roots (measured here, tolerance 0.005 1/s). The full 12-state roots are tested below.
@pytest.mark.parametrize(
    ("ballast", "sway_yaw", "heave_pitch"),
    [("thesis", 0.8495, 0.3719 + 0.3994j), ("neutral", 0.9900, 0.4361 + 0.1602j)],
)
def test_open_loop_unstable_in_both_planes(
    vehicle: VehicleParams, trims: dict, ballast: str, sway_yaw: float, heave_pitch: complex
):
    a, _ = _jacobians(vehicle, trims[ballast], ballast)
    lateral = _unstable(a, [I["v"], I["r"]])
    assert lateral.real == pytest.approx([sway_yaw], abs=0.005)
    assert lateral.imag == pytest.approx([0.0], abs=1e-9)
    longitudinal = _unstable(a, [I["w"], I["q"], I["theta"]])
    assert sorted(longitudinal.imag) == pytest.approx(
        [-heave_pitch.imag, heave_pitch.imag], abs=0.005
    )
    assert longitudinal.real == pytest.approx([heave_pitch.real] * 2, abs=0.005)


def test_full_model_eigenvalues_at_thesis_trim(vehicle: VehicleParams, trims: dict):
    # With B - W = +7 N the trim pitches and heaves, and roll couples both planes: the full model's
    # unstable roots are not the reduced blocks' ones above (tolerance 0.001 1/s).
    a, _ = _jacobians(vehicle, trims["thesis"], "thesis")
    eig = np.linalg.eigvals(a)
    unstable = sorted(eig[eig.real > 1e-6], key=lambda z: (z.real, z.imag))
    expected = [0.1209, 0.2322 - 0.2194j, 0.2322 + 0.2194j, 0.9116]
    assert np.allclose(unstable, expected, atol=1e-3)


def test_full_model_eigenvalues_at_neutral_trim(vehicle: VehicleParams, trims: dict):
    # Roll (via zg) couples into the lateral plane: the unstable lateral root becomes +1.023 1/s;
    # roll itself is a lightly damped oscillation (-0.008 +- 4.92i 1/s); x, y, z, psi are free.
    a, _ = _jacobians(vehicle, trims["neutral"], "neutral")
    eig = np.linalg.eigvals(a)
    assert sum(abs(eig) < 1e-6) == 4
    assert sorted(eig[eig.real > 1e-6].real) == pytest.approx([0.436, 0.436, 1.023], abs=0.001)
    roll = eig[abs(eig.imag) > 1.0]
    assert roll.real == pytest.approx([-0.0078] * 2, abs=0.001)
    assert sorted(roll.imag) == pytest.approx([-4.918, 4.918], abs=0.001)
