"""Step-halving convergence of the default RK4 step on the paper's 300 s spiral dive (closed loop).

The controller below is a TEST-ONLY PD cascade, not one of the project's autopilots: it only has to
keep the open-loop-unstable vehicle on the spiral (depth 0 -> 30 m, yaw 0 -> 720 deg over 300 s)
so that the trajectories for dt and dt/2 can be compared. Signs follow Prestero (interface.py):
positive stern plane pitches the nose down, positive rudder yaws the nose to port (r < 0).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_sim_node.dynamics import STATE_INDEX
from auv_sim_node.plant import PhysicsConfig
from auv_sim_node.simulator import VehicleSimulator
from auv_sim_node.vehicle import load_vehicle

I = STATE_INDEX  # noqa: E741
T_END, DEPTH_END, YAW_END = 300.0, 30.0, math.radians(720.0)
CONTROL_PERIOD = 0.05  # 20 Hz, commands held in between


def _test_only_pd_cascade(x: tuple[float, ...], t: float) -> tuple[float, float]:
    """(rudder, stern) [rad] for the spiral ramps at time t [s]. TEST ONLY."""
    z_ref = DEPTH_END * min(t, T_END) / T_END
    psi_ref, r_ref = YAW_END * min(t, T_END) / T_END, YAW_END / T_END
    # Too shallow (z < z_ref) -> pitch nose down (theta_c < 0); too nose-up -> positive stern.
    theta_c = max(-math.radians(20), min(math.radians(20), 0.3 * (x[I["z"]] - z_ref)))
    stern = 3.0 * (x[I["theta"]] - theta_c) + 1.5 * x[I["q"]]
    # Heading behind (psi < psi_ref) needs r > 0, i.e. negative (Prestero) rudder.
    rudder = 3.0 * (x[I["psi"]] - psi_ref) + 2.0 * (x[I["r"]] - r_ref)
    return rudder, stern


def _spiral(dt: float) -> tuple[VehicleSimulator, np.ndarray, np.ndarray]:
    sim = VehicleSimulator(load_vehicle(), PhysicsConfig(dt=dt))
    n = round(T_END / CONTROL_PERIOD)
    positions, fins = np.empty((n + 1, 3)), np.empty((n, 2))
    positions[0] = sim.state[:3]
    for k in range(n):
        applied = sim.advance(CONTROL_PERIOD, *_test_only_pd_cascade(sim.state, k * CONTROL_PERIOD))
        positions[k + 1], fins[k] = sim.state[:3], (applied.rudder, applied.stern)
    return sim, positions, fins


@pytest.fixture(scope="module")
def runs() -> dict[float, tuple]:
    dt = PhysicsConfig().dt
    return {dt: _spiral(dt), dt / 2: _spiral(dt / 2)}


def test_halving_the_default_step_moves_the_spiral_by_less_than_a_millimetre(runs: dict):
    (dt, (_, coarse, _)), (_, (_, fine, _)) = sorted(runs.items(), reverse=True)
    worst = float(np.max(np.linalg.norm(coarse - fine, axis=1)))
    assert worst < 1e-3, f"dt = {dt} s: max position difference {worst:.3g} m"
    assert worst < 1e-6  # measured 1.1e-9 m at dt = 0.01 s (0.05 s gives 6.5e-7 m)


def test_spiral_reaches_the_ramp_ends_at_cruise_speed(runs: dict):
    # The PD cascade keeps the unstable vehicle on the ramps (proportional-only: a small lag),
    # near the straight-line surge balance, rolled to port by K_prop, without fin saturation.
    sim, _, _ = runs[PhysicsConfig().dt]
    x, v = sim.state, load_vehicle()
    assert abs(x[I["z"]] - DEPTH_END) < 0.5
    assert abs(x[I["psi"]] - YAW_END) < math.radians(1.0)
    assert 0.98 < x[I["u"]] / math.sqrt(v.X_prop / -v.Xuu) < 1.0
    assert x[I["phi"]] < 0.0 and x[I["theta"]] < 0.0  # rolled to port, nose down while diving
    assert sim.saturated == 0


def test_steady_spiral_needs_positive_rudder_for_a_starboard_turn(runs: dict):
    # Surprising but right: the vehicle is directionally unstable (sway-yaw root > 0), so holding
    # a 2.4 deg/s starboard turn takes "opposite" rudder on average (nose-to-port sense; the value
    # for the packaged vehicle is pinned in test_packaged_vehicle.py).
    _, _, fins = runs[PhysicsConfig().dt]
    steady = fins[round(30.0 / CONTROL_PERIOD) :]
    assert steady[:, 0].mean() > 0.0
