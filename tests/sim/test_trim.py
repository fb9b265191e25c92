"""Straight-and-level trim and the open-loop eigenvalues of its linearisation."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_sim_node.dynamics import STATE_INDEX
from auv_sim_node.errors import TrimError
from auv_sim_node.plant import ConfiguredVehicle, PhysicsConfig
from auv_sim_node.trim import TrimPoint, linearize, subsystem, trim_level
from auv_sim_node.vehicle import VehicleParams, load_vehicle

I = STATE_INDEX  # noqa: E741


@pytest.fixture(scope="module")
def vehicle() -> VehicleParams:
    return load_vehicle()


@pytest.fixture(scope="module")
def trims(vehicle: VehicleParams) -> dict[str, TrimPoint]:
    return {
        b: trim_level(ConfiguredVehicle(vehicle, PhysicsConfig(ballast=b)))
        for b in ("neutral", "thesis")
    }


def _jacobians(vehicle: VehicleParams, trim: TrimPoint, ballast: str):
    configured = ConfiguredVehicle(vehicle, PhysicsConfig(ballast=ballast))
    return linearize(configured, trim.state, (trim.rudder, trim.stern))


def test_neutral_trim_is_the_surge_balance_and_the_roll_offset(vehicle: VehicleParams, trims: dict):
    t = trims["neutral"]
    v = vehicle  # W = B (neutral): surge balance and roll balance K_prop = zg W sin(phi)
    assert t.u == pytest.approx(math.sqrt(v.X_prop / -v.Xuu), abs=1e-9)
    assert t.phi == pytest.approx(math.asin(v.K_prop / (v.zg * v.W)), abs=1e-9)
    assert t.theta == pytest.approx(0.0, abs=1e-9)
    assert (t.rudder, t.stern) == pytest.approx((0.0, 0.0), abs=1e-9)
    assert (t.state[I["v"]], t.state[I["w"]]) == pytest.approx((0.0, 0.0), abs=1e-9)
    assert t.residual < 1e-10


def test_buoyant_trim_flies_nose_down_with_stern_plane(vehicle: VehicleParams, trims: dict):
    # B > W: level flight needs a net down force, so the trim pitches nose down and holds it with
    # trailing-edge-up (negative) stern plane; the extra drag of that attitude costs speed.
    assert vehicle.B > vehicle.W
    t, level = trims["thesis"], trims["neutral"]
    assert t.theta < 0.0 and t.stern < 0.0
    assert t.u < level.u
    assert t.residual < 1e-10


@pytest.mark.parametrize("ballast", ["neutral", "thesis"])
def test_trim_is_an_equilibrium(vehicle: VehicleParams, trims: dict, ballast: str):
    t = trims[ballast]
    model = ConfiguredVehicle(vehicle, PhysicsConfig(ballast=ballast)).model
    xd = model.derivatives(t.state, t.rudder, t.stern)
    assert max(abs(v) for v in xd[2:]) < 1e-10  # level, no rotation, no acceleration


def test_trim_uses_initial_depth_and_yaw(vehicle: VehicleParams):
    t = trim_level(ConfiguredVehicle(vehicle, PhysicsConfig(initial_depth=12.0, initial_yaw=1.0)))
    assert (t.state[I["z"]], t.state[I["psi"]]) == (12.0, 1.0)


def test_trim_failure_is_reported(vehicle: VehicleParams):
    # No thrust and positive buoyancy: no level flight exists.
    floating = dataclasses.replace(vehicle, X_prop=0.0, B=vehicle.W + 7.0)
    with pytest.raises(TrimError, match="trim did not converge"):
        trim_level(ConfiguredVehicle(floating, PhysicsConfig(ballast="thesis")))


def test_jacobian_matches_the_model(vehicle: VehicleParams, trims: dict):
    t = trims["neutral"]
    a, b = _jacobians(vehicle, t, "neutral")
    assert a.shape == (12, 12)
    assert b.shape == (12, 2)
    model = ConfiguredVehicle(vehicle, PhysicsConfig()).model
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


@pytest.mark.parametrize("ballast", ["thesis", "neutral"])
def test_open_loop_unstable_in_both_planes(vehicle: VehicleParams, trims: dict, ballast: str):
    # The reduced plane blocks: one real unstable sway-yaw root (Munk yaw moment, N_uv), one
    # unstable heave-pitch pair (Munk pitch moment M_uw against the small zg W restoring).
    a, _ = _jacobians(vehicle, trims[ballast], ballast)
    lateral = _unstable(a, [I["v"], I["r"]])
    assert len(lateral) == 1 and lateral.imag == pytest.approx([0.0], abs=1e-9)
    longitudinal = _unstable(a, [I["w"], I["q"], I["theta"]])
    assert len(longitudinal) == 2 and abs(longitudinal[0].imag) > 1e-3
    assert longitudinal[0] == pytest.approx(longitudinal[1].conjugate(), abs=1e-12)


def test_full_model_at_neutral_trim_is_the_blocks_plus_roll(vehicle: VehicleParams, trims: dict):
    # x, y, z, psi are free integrators; roll (restored by zg W, barely damped by K_p|p|) is a
    # stable oscillation; with W = B and K_prop rolling the vehicle, the heave-pitch pair of the
    # longitudinal block survives unchanged in the full model (it does not feel the roll).
    a, _ = _jacobians(vehicle, trims["neutral"], "neutral")
    eig = np.linalg.eigvals(a)
    assert sum(abs(eig) < 1e-6) == 4
    roll = eig[abs(eig.imag) > 1.0]
    assert len(roll) == 2 and (roll.real < 0.0).all() and (roll.real > -0.1).all()
    pair = _unstable(a, [I["w"], I["q"], I["theta"]])
    assert sorted(eig[eig.real > 1e-6].real)[:2] == pytest.approx(sorted(pair.real), abs=1e-3)
