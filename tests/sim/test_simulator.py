"""VehicleSimulator and PhysicsConfig: validation, command hygiene, fins, time, initial states."""

from __future__ import annotations

import dataclasses
import math

import pytest

from auv_contract.errors import ConfigError
from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_contract.paramspec import config_from_mapping, fields_of
from auv_sim_node.dynamics import STATE_INDEX
from auv_sim_node.integrate import fin_step
from auv_sim_node.plant import PhysicsConfig
from auv_sim_node.simulator import AppliedFins, VehicleSimulator
from auv_sim_node.vehicle import VehicleParams, load_vehicle, with_ballast

I = STATE_INDEX  # noqa: E741
LIM = FIN_LIMIT_DEFAULT


@pytest.fixture(scope="module")
def vehicle() -> VehicleParams:
    return load_vehicle()


def _sim(vehicle: VehicleParams, **kw: object) -> VehicleSimulator:
    return VehicleSimulator(vehicle, PhysicsConfig(**kw))


# ---- PhysicsConfig ----------------------------------------------------------------------------
def test_defaults():
    cfg = PhysicsConfig()
    assert cfg.dt == 0.01
    assert cfg.fin_limit == FIN_LIMIT_DEFAULT == pytest.approx(math.radians(13.8))
    assert (cfg.fin_time_constant, cfg.fin_rate_limit) == (0.0, 0.0)
    assert (cfg.ballast, cfg.initial, cfg.current_ned) == ("neutral", "cruise", (0.0, 0.0, 0.0))


def test_every_field_is_documented():
    for info in fields_of(PhysicsConfig):
        assert info.description, info.name
        assert info.unit or info.kind is str, info.name


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"dt": 0.2}, r"dt = 0.2 s is outside \[0.0001, 0.05\]"),
        ({"dt": 0.0}, r"dt = 0.0 s is outside"),
        ({"fin_limit": -0.1}, r"fin_limit = -0.1 rad is outside \[0.0, 0.8\]"),
        ({"fin_time_constant": -1.0}, r"fin_time_constant = -1.0 s is outside"),
        ({"fin_rate_limit": 100.0}, r"fin_rate_limit = 100.0 rad/s is outside"),
        ({"ballast": "heavy"}, r"ballast = 'heavy' is not one of: neutral, thesis"),
        ({"initial": "moving"}, r"initial = 'moving' is not one of: rest, cruise, cruise_trimmed"),
        ({"current_ned": (0.1, 0.2)}, r"current_ned has 2 elements, expected 3"),
        ({"current_ned": (0.1, 0.2, 9.0)}, r"current_ned = 9.0 m/s is outside"),
        ({"initial_depth": float("nan")}, r"initial_depth = nan: expected a finite number"),
    ],
)
def test_range_errors(changes: dict, message: str):
    with pytest.raises(ConfigError, match=message):
        PhysicsConfig(**changes)


def test_from_mapping_rejects_unknown_keys():
    with pytest.raises(ConfigError, match=r"sim\.yaml: unknown parameter\(s\) dtt"):
        config_from_mapping(PhysicsConfig, {"dtt": 0.01}, source="sim.yaml")
    assert config_from_mapping(PhysicsConfig, {"current_ned": [0, 0, 0]}).current_ned == (0, 0, 0)


# ---- advance: time and duration ---------------------------------------------------------------
def test_time_counts_whole_steps(vehicle: VehicleParams):
    sim = _sim(vehicle)
    for _ in range(300):
        sim.advance(0.05, 0.0, 0.0)
    assert sim.t == pytest.approx(15.0, abs=1e-12)
    sim.advance(0.0, 0.0, 0.0)
    assert sim.t == pytest.approx(15.0, abs=1e-12)


@pytest.mark.parametrize("duration", [0.015, 0.0349, -0.01, float("nan"), float("inf")])
def test_duration_must_be_a_whole_multiple_of_dt(vehicle: VehicleParams, duration: float):
    sim = _sim(vehicle)
    with pytest.raises(ConfigError, match=r"duration = .* s"):
        sim.advance(duration, 0.0, 0.0)
    assert sim.t == 0.0


def test_duration_within_tolerance_is_accepted(vehicle: VehicleParams):
    sim = _sim(vehicle)
    sim.advance(0.05 + 5e-10, 0.0, 0.0)
    assert sim.t == pytest.approx(0.05, abs=1e-15)


# ---- command hygiene --------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_command_is_rejected_counted_and_previous_held(
    vehicle: VehicleParams, bad: float
):
    sim = _sim(vehicle)
    sim.advance(0.05, 0.05, -0.03)
    applied = sim.advance(0.05, bad, bad)
    assert applied == AppliedFins(0.05, -0.03)
    assert (sim.rejected, sim.saturated) == (2, 0)
    assert math.isfinite(sim.state[I["r"]])
    assert (sim.last_command("rudder"), sim.last_command("stern")) == (0.05, -0.03)


def test_out_of_range_command_is_saturated_and_counted(vehicle: VehicleParams):
    sim = _sim(vehicle)
    assert sim.advance(0.05, 1.0, -1.0) == AppliedFins(LIM, -LIM)
    assert sim.advance(0.05, LIM, 0.0) == AppliedFins(LIM, 0.0)  # at the limit: not counted
    assert (sim.rejected, sim.saturated) == (0, 2)


def test_last_command_rejects_unknown_fin(vehicle: VehicleParams):
    with pytest.raises(ValueError, match="fin = 'aileron'"):
        _sim(vehicle).last_command("aileron")


def test_reset_clears_time_state_and_counters(vehicle: VehicleParams):
    sim = _sim(vehicle, initial_depth=5.0, initial_yaw=1.0)
    start = sim.state
    sim.advance(1.0, float("nan"), 2.0)
    assert sim.state != start
    sim.reset()
    assert (sim.t, sim.state, sim.rejected, sim.saturated) == (0.0, start, 0, 0)
    assert sim.fins == AppliedFins(0.0, 0.0)
    assert (start[I["z"]], start[I["psi"]]) == (5.0, 1.0)


# ---- fin dynamics -----------------------------------------------------------------------------
def test_fin_lag_returns_the_end_angle(vehicle: VehicleParams):
    sim = _sim(vehicle, fin_time_constant=0.1)
    applied = sim.advance(0.05, 0.1, -0.1)
    angle = 0.0
    for _ in range(5):
        angle, _ = fin_step(angle, 0.1, 0.01, 0.1, 0.0)
    assert applied.rudder == pytest.approx(angle, abs=1e-15)
    assert applied.stern == pytest.approx(-angle, abs=1e-15)
    assert applied.rudder == pytest.approx(0.1 * (1 - math.exp(-0.5)), abs=1e-15)


def test_fin_rate_limit(vehicle: VehicleParams):
    sim = _sim(vehicle, fin_rate_limit=0.5)
    assert sim.advance(0.1, 0.2, 0.0).rudder == pytest.approx(0.05, abs=1e-15)
    assert sim.advance(1.0, 0.2, 0.0).rudder == pytest.approx(0.2, abs=1e-15)


def test_saturation_applies_to_the_actual_angle(vehicle: VehicleParams):
    sim = _sim(vehicle, fin_time_constant=0.05)
    sim.advance(1.0, 1.0, 1.0)  # the command is saturated, the lag approaches the limit
    assert sim.fins.rudder == sim.fins.stern == pytest.approx(LIM * (1 - math.exp(-20)), abs=1e-15)
    sim.reconfigure(dataclasses.replace(sim.cfg, fin_limit=0.1))  # a tighter limit, mid-run
    assert sim.advance(0.01, LIM, LIM) == AppliedFins(0.1, 0.1)
    assert sim.saturated == 4


def test_reconfigure_keeps_time_and_state(vehicle: VehicleParams):
    sim = _sim(vehicle)
    sim.advance(0.5, 0.0, 0.0)
    state = sim.state
    sim.reconfigure(PhysicsConfig(dt=0.005, initial="rest"))
    assert (sim.t, sim.state) == (pytest.approx(0.5), state)
    sim.advance(0.005, 0.0, 0.0)
    assert sim.t == pytest.approx(0.505, abs=1e-15)
    assert sim.state[I["u"]] != 0.0  # the new initial condition applies at the next reset only


# ---- initial conditions and short runs --------------------------------------------------------
def test_initial_cruise_speed(vehicle: VehicleParams):
    u_balance = math.sqrt(vehicle.X_prop / -vehicle.Xuu)  # X_prop + X_u|u| u|u| = 0
    assert _sim(vehicle).state[I["u"]] == pytest.approx(u_balance, abs=1e-12)
    assert _sim(vehicle, initial="rest").state == (0.0,) * 12


def test_initial_cruise_includes_the_current(vehicle: VehicleParams):
    sim = _sim(vehicle, current_ned=(0.0, 0.2, 0.0), initial_yaw=math.pi / 2)
    u_balance = math.sqrt(vehicle.X_prop / -vehicle.Xuu)
    assert sim.state[I["u"]] == pytest.approx(u_balance + 0.2, abs=1e-12)


def test_cruise_trimmed_holds_its_speed_open_loop(vehicle: VehicleParams):
    # The model is open-loop unstable in both planes (trim tests): started exactly at the trim,
    # round-off grows like exp(1.02 t) and stays invisible for 10 s; fins at trim (zero) are held.
    sim = _sim(vehicle, initial="cruise_trimmed")
    start = sim.state
    v = with_ballast(vehicle, "neutral")
    assert start[I["phi"]] == pytest.approx(math.asin(v.K_prop / (v.zg * v.W)), abs=1e-9)
    sim.advance(10.0, sim.fins.rudder, sim.fins.stern)
    assert sim.state[I["u"]] == pytest.approx(math.sqrt(v.X_prop / -v.Xuu), abs=1e-4)
    assert max(abs(a - b) for a, b in zip(sim.state[3:], start[3:], strict=True)) < 1e-9


def test_pure_surge_from_rest_matches_the_closed_form(vehicle: VehicleParams):
    # With zg = 0 and K_prop = 0 nothing couples into the other 5 DOF:
    # (m - X_udot) u_dot = X_prop + X_u|u| u^2, so u = U tanh(t / T), x = U T ln cosh(t / T),
    # with T = (m - X_udot) / (-X_uu U). (With zg > 0 the surge acceleration pitches the vehicle.)
    params = dataclasses.replace(vehicle, zg=0.0, K_prop=0.0)
    sim = VehicleSimulator(params, PhysicsConfig(initial="rest", ballast="neutral"))
    sim.advance(40.0, 0.0, 0.0)
    big_u = math.sqrt(params.X_prop / -params.Xuu)
    tc = (params.m - params.Xud) / (-params.Xuu * big_u)
    assert sim.state[I["u"]] == pytest.approx(big_u * math.tanh(40.0 / tc), abs=1e-9)
    assert sim.state[I["x"]] == pytest.approx(big_u * tc * math.log(math.cosh(40.0 / tc)), abs=1e-8)
    assert max(abs(v) for i, v in enumerate(sim.state) if i not in (I["x"], I["u"])) == 0.0


def test_open_loop_from_rest_with_propeller_torque_turns_to_port(vehicle: VehicleParams):
    # Honest open-loop behaviour: K_prop rolls the vehicle to port and it settles into a port turn
    # instead of a straight line (fins at 0); the speed stays below the straight-line balance.
    sim = _sim(vehicle, initial="rest")
    sim.advance(30.0, 0.0, 0.0)
    x = sim.state
    assert x[I["phi"]] < 0.0
    assert x[I["r"]] < -0.05
    assert 0.85 * math.sqrt(vehicle.X_prop / -vehicle.Xuu) < x[I["u"]]
    assert x[I["u"]] < math.sqrt(vehicle.X_prop / -vehicle.Xuu)


def test_stern_plane_step_pitches_nose_down_and_dives(vehicle: VehicleParams):
    sim = _sim(vehicle, initial="cruise_trimmed", initial_depth=10.0)
    sim.advance(2.0, 0.0, math.radians(5.0))
    x = sim.state
    assert x[I["q"]] < 0.0
    assert x[I["theta"]] < 0.0
    assert x[I["z"]] > 10.0


def test_rudder_step_turns_to_port(vehicle: VehicleParams):
    sim = _sim(vehicle, initial="cruise_trimmed")
    sim.advance(2.0, math.radians(5.0), 0.0)
    assert sim.state[I["r"]] < 0.0
    assert sim.state[I["psi"]] < 0.0
    assert sim.state[I["y"]] < 0.0  # heading north, drifting west = to port


def test_nonfinite_names_the_components_that_blew_up(vehicle: VehicleParams):
    sim = VehicleSimulator(vehicle, PhysicsConfig())
    assert sim.nonfinite() == ()
    sim.advance(0.05, 0.0, 0.0)
    assert sim.nonfinite() == () and sim.finite
    # a finite but absurd pitch damping (the loader refuses it through the file's bounds)
    absurd = VehicleSimulator(dataclasses.replace(vehicle, Mqq=1e308), PhysicsConfig())
    absurd.advance(0.05, 0.0, 0.1)
    assert "q" in absurd.nonfinite() and not absurd.finite
