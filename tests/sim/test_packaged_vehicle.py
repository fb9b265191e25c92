"""The packaged vehicle file's chosen values and what they give, pinned here and only here.

Every other test derives its expectations from the loaded coefficients (or a copy it edits), so a
changed coefficient in ``auv_sim_node/data/remus100_prestero.yaml`` fails this module and no
mechanism test. The values are the published ones where a publication has them: Prestero 2001
(Tables 2.3-2.6, 8.1, B.1, B.2) and the public port markaren/threepp (python/examples/auv,
``Remus.trim``) for the buoyant trim.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_sim_node.dynamics import STATE_INDEX
from auv_sim_node.plant import ConfiguredVehicle, PhysicsConfig
from auv_sim_node.trim import linearize, trim_level
from auv_sim_node.vehicle import VehicleParams, load_vehicle

I = STATE_INDEX  # noqa: E741


@pytest.fixture(scope="module")
def vehicle() -> VehicleParams:
    return load_vehicle()


# The file's choices where copies of the thesis disagree (the file's notes say why).
@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("W", 299.0),
        ("B", 306.0),
        ("zg", 0.0196),
        ("Xuu", -1.62),
        ("Yvv", -1310.0),
        ("Zww", -131.0),
        ("Kpp", -0.130),
        ("Kpd", -0.0704),
        ("Mqq", -188.0),
        ("Nrr", -94.0),
        ("Yuv", -28.6),
        ("Zuw", -28.6),
        ("X_prop", 3.86),
        ("K_prop", -0.543),
        ("Yuudr", 9.64),
        ("Nuudr", -6.15),
    ],
)
def test_chosen_values(vehicle: VehicleParams, name: str, value: float):
    assert getattr(vehicle, name) == value


def test_neutral_trim_is_the_papers_cruise(vehicle: VehicleParams):
    # Prestero Table 8.1 / the paper: 1.54 m/s; Prestero's -5.3 deg roll offset at sea.
    trim = trim_level(ConfiguredVehicle(vehicle, PhysicsConfig(ballast="neutral")))
    assert trim.u == pytest.approx(1.5436, abs=1e-4)
    assert math.degrees(trim.phi) == pytest.approx(-5.32, abs=0.01)


def test_buoyant_trim(vehicle: VehicleParams):
    # threepp Remus.trim at B = 306 N: u = 1.477 m/s, theta = -2.69 deg, stern -9.3 deg.
    t = trim_level(ConfiguredVehicle(vehicle, PhysicsConfig(ballast="thesis")))
    assert t.u == pytest.approx(1.4766, abs=1e-4)
    assert math.degrees(t.theta) == pytest.approx(-2.685, abs=1e-3)
    assert math.degrees(t.stern) == pytest.approx(-9.338, abs=1e-3)
    assert math.degrees(t.rudder) == pytest.approx(-0.928, abs=1e-3)
    assert math.degrees(t.phi) == pytest.approx(-5.322, abs=1e-3)


TRIMS = {
    "neutral": (1.5436048877166448, 0.0, 0.0, -0.09278888270051956, 0.0, 0.0, 0.0),
    "thesis": (
        1.4765720250218146,
        0.006128236094899898,
        -0.06898682482126572,
        -0.09289119006871577,
        -0.0468701287552956,
        -0.016205250114212696,
        -0.16297664452283311,
    ),
}
"""The straight-and-level trims (u, v, w [m/s], phi, theta, rudder, stern [rad]) to round-off."""


@pytest.mark.parametrize("ballast", sorted(TRIMS))
def test_trims_to_round_off(vehicle: VehicleParams, ballast: str):
    # The configured vehicle's trim, digit for digit: how the ballast is applied and the model
    # built may move nothing.
    t = trim_level(ConfiguredVehicle(vehicle, PhysicsConfig(ballast=ballast)))
    got = (t.u, t.state[I["v"]], t.state[I["w"]], t.phi, t.theta, t.rudder, t.stern)
    assert got == pytest.approx(TRIMS[ballast], rel=1e-12, abs=1e-15)


def _eig(vehicle: VehicleParams, ballast: str, idx: list[int] | None = None) -> np.ndarray:
    configured = ConfiguredVehicle(vehicle, PhysicsConfig(ballast=ballast))
    trim = trim_level(configured)
    a, _ = linearize(configured, trim.state, (trim.rudder, trim.stern))
    if idx is not None:
        a = a[np.ix_(idx, idx)]
    eig = np.linalg.eigvals(a)
    return np.array(sorted(eig[eig.real > 1e-6], key=lambda z: (z.real, z.imag)))


LON, LAT = [I["w"], I["q"], I["theta"]], [I["v"], I["r"]]


@pytest.mark.parametrize(
    ("ballast", "idx", "expected"),
    [
        # reduced blocks at the buoyant trim: the values ports that decouple the planes quote
        ("thesis", LON, [0.3719 - 0.3994j, 0.3719 + 0.3994j]),
        ("thesis", LAT, [0.8495]),
        ("neutral", LON, [0.4361 - 0.1602j, 0.4361 + 0.1602j]),
        ("neutral", LAT, [0.9900]),
        # full 12-state model (tolerance 1e-3 1/s)
        ("thesis", None, [0.1209, 0.2322 - 0.2194j, 0.2322 + 0.2194j, 0.9116]),
        ("neutral", None, [0.4361 - 0.1603j, 0.4361 + 0.1603j, 1.0228]),
    ],
    ids=["thesis-lon", "thesis-lat", "neutral-lon", "neutral-lat", "thesis-full", "neutral-full"],
)
def test_unstable_open_loop_roots(vehicle, ballast: str, idx, expected: list[complex]):
    assert np.allclose(_eig(vehicle, ballast, idx), expected, atol=1e-3)


def test_neutral_roll_oscillation(vehicle: VehicleParams):
    configured = ConfiguredVehicle(vehicle, PhysicsConfig(ballast="neutral"))
    trim = trim_level(configured)
    a, _ = linearize(configured, trim.state, (trim.rudder, trim.stern))
    roll = np.linalg.eigvals(a)
    roll = roll[abs(roll.imag) > 1.0]
    assert roll.real == pytest.approx([-0.0078] * 2, abs=0.001)
    assert sorted(roll.imag) == pytest.approx([-4.918, 4.918], abs=0.001)
