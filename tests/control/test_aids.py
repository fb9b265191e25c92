"""Structural aids (beyond the paper): the integral path and the reference feed-forward."""

from __future__ import annotations

import math

import pytest

from auv_contract.errors import ConfigError
from auv_control_node.aids import IntegralConfig, IntegralPath, pitch_feedforward
from auv_control_node.axis import AxisConfig, AxisController, Measurement
from auv_control_node.paramfile import validate_params

H = 0.05


@pytest.mark.parametrize(("z_dot", "u"), [(0.1, 1.533), (-0.2, 1.0), (0.05, 2.0)])
def test_pitch_feedforward_is_the_flight_path_angle(z_dot: float, u: float):
    theta = pitch_feedforward(z_dot, u, limit=1.0)
    assert theta == pytest.approx(-math.asin(z_dot / u), abs=1e-15)
    assert math.copysign(1.0, theta) == -math.copysign(1.0, z_dot)  # descending: nose down
    assert -u * math.sin(theta) == pytest.approx(z_dot, abs=1e-15)  # z_dot = -u sin(theta)


def test_pitch_feedforward_limits_and_unknown_speed():
    assert pitch_feedforward(0.1, 0.2, limit=0.3) == -0.3  # clipped at the pitch limit
    assert pitch_feedforward(0.1, 0.05, limit=0.3) == 0.0  # no speed, no feed-forward
    assert pitch_feedforward(0.1, math.nan, limit=0.3) == 0.0


def test_ordinary_integral_of_a_constant_error():
    path = IntegralPath(IntegralConfig(ki=0.5, lam=1.0), H)
    values = [path.term(2.0, 0) for _ in range(200)]
    # exact integrator, trapezoidal (FOH-exact) from a zero state, first sample 0:
    # ki * e * (n - 1) h after n steps
    assert values[0] == 0.0
    assert values[-1] == pytest.approx(0.5 * 2.0 * 199 * H, rel=1e-12)


def test_clamp_holds_the_integral_while_it_pushes_further_out():
    path = IntegralPath(IntegralConfig(ki=0.5), H)
    for _ in range(10):
        path.term(1.0, 0)
    held = path.value
    assert path.term(1.0, +1) == held  # saturated high, ki e > 0 pushes further: frozen
    path.term(-1.0, +1)  # the error turned: integrating again (the trapezoid of +1 -> -1 is 0)
    assert path.term(-1.0, +1) == pytest.approx(held - 0.5 * H, rel=1e-12)
    free = IntegralPath(IntegralConfig(ki=0.5, anti_windup="none"), H)
    for _ in range(10):
        free.term(1.0, 0)
    assert free.term(1.0, +1) > free.value - 1e-12 > 0.0


def test_integral_config_ranges():
    with pytest.raises(ConfigError, match="lam"):
        IntegralConfig(lam=2.5)
    assert not IntegralConfig().enabled and IntegralConfig(ki=-0.1).enabled


def _cascade(**run: object) -> AxisController:
    cfg = AxisConfig(structure="cascade", control_period=H, **run)
    return AxisController("depth", cfg, {})


def test_cascade_pitch_command_gets_the_feedforward_on_zero_error():
    law, off = _cascade(feedforward=True), _cascade()
    meas = Measurement(psi=0.0, z=5.0, theta=0.0, u=1.5)
    law.step(meas, 5.0, 0.0, depth_rate=0.1)
    off.step(meas, 5.0, 0.0, depth_rate=0.1)
    assert off.pitch_command == 0.0
    assert law.pitch_command == pitch_feedforward(0.1, 1.5, law.cfg.pitch_limit)


def test_heading_feedforward_adds_the_rudder_per_yaw_rate():
    cfg = AxisConfig(control_period=H, feedforward=True, yaw_rate_ff_gain=0.54)
    law = AxisController("heading", cfg, {})
    out = law.step(Measurement(psi=0.0, z=0.0, theta=0.0), 0.0, 0.0, yaw_rate=0.04)
    assert out == pytest.approx(0.54 * 0.04, abs=1e-15)


def test_integral_path_on_any_type_and_through_a_swap():
    params = {"heading": {"integral": {"ki": 0.2}}}
    cfg = AxisConfig(control_period=H, swap_blend_time=0.0)
    law, base = AxisController("heading", cfg, params), AxisController("heading", cfg, {})
    meas = Measurement(psi=0.0, z=0.0, theta=0.0)
    outputs = [law.step(meas, 0.0, 0.01) for _ in range(5)]
    plain = [base.step(meas, 0.0, 0.01) for _ in range(5)]
    # rudder = -(u_law + ki D^-1 e): the integral's share is ki e (n - 1) h, in the law's sense
    shares = [p - o for o, p in zip(outputs, plain, strict=True)]
    assert shares == pytest.approx([0.2 * 0.01 * k * H for k in range(5)], abs=1e-15)
    for other in ("ts_flc", "fopid"):  # one integral per stage: a swap does not restart it
        swapped = AxisConfig(control_period=H, swap_blend_time=0.0, controller_type=other)
        law.set_run_config(swapped)
        base.set_run_config(swapped)
        share = base.step(meas, 0.0, 0.01) - law.step(meas, 0.0, 0.01)
        k = 5 if other == "ts_flc" else 6
        assert share == pytest.approx(0.2 * 0.01 * k * H, abs=1e-15)


def test_parameter_files_take_an_integral_section():
    params = {"controller_type": "sifoflc", "feedforward": True,
              "cascade_depth": {"sifoflc": {"r": -2.0}, "integral": {"ki": -0.05}}}  # fmt: skip
    assert validate_params(params, source="x.yaml")["cascade_depth"]["integral"] == {"ki": -0.05}
    with pytest.raises(ConfigError, match=r"x\.yaml: cascade_depth\.integral: .*kx"):
        validate_params(
            {"controller_type": "sifoflc", "cascade_depth": {"integral": {"kx": 1.0}}},
            source="x.yaml",
        )
