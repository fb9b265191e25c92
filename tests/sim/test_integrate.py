"""RK4 (order, unrolled == generic) and the exact fin actuator solution."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_sim_node.dynamics import RemusModel
from auv_sim_node.integrate import fin_step, rk4_step, rk4_step12, rk4_steps
from auv_sim_node.vehicle import load_vehicle


def _oscillator(x, omega):
    return (x[1], -omega * omega * x[0])


def test_rk4_is_fourth_order():
    errors = []
    for n in (200, 400, 800):
        x = rk4_steps(_oscillator, (1.0, 0.0), 2.0 / n, n, 3.0)
        errors.append(abs(x[0] - math.cos(6.0)))
    assert errors[0] / errors[1] == pytest.approx(16.0, rel=0.05)
    assert errors[1] / errors[2] == pytest.approx(16.0, rel=0.05)


def test_unrolled_step_equals_generic_step():
    f = RemusModel(load_vehicle()).derivatives
    x = (1.0, 2.0, 10.0, -0.09, 0.05, 0.7, 1.5, 0.02, -0.03, 0.01, -0.02, 0.05)
    assert rk4_step12(f, x, 0.01, 0.03, -0.02) == rk4_step(f, x, 0.01, 0.03, -0.02)
    assert rk4_steps(f, x, 0.01, 5, 0.03, -0.02) == rk4_steps(
        lambda s, a, b: tuple(f(s, a, b)), list(x), 0.01, 5, 0.03, -0.02
    )


def test_rk4_does_not_mutate_its_input():
    x = [1.0, 0.0]
    rk4_step(_oscillator, x, 0.1, 2.0)
    assert x == [1.0, 0.0]


# ---- fin actuator -----------------------------------------------------------------------------
def _fine(
    angle: float, cmd: float, dt: float, tau: float, rate: float, n: int = 100_000
) -> tuple[float, float]:
    """Reference for tau > 0: the actuator ODE by midpoint steps; returns (end, mean)."""

    def slope(a: float) -> float:
        return max(-rate, min(rate, (cmd - a) / tau))

    h, area = dt / n, 0.0
    for _ in range(n):
        mid = angle + 0.5 * h * slope(angle)
        new = angle + h * slope(mid)
        area += 0.5 * h * (angle + new)
        angle = new
    return angle, area / dt


def test_fin_without_dynamics_jumps_to_the_command():
    assert fin_step(0.1, -0.2, 0.01, 0.0, 0.0) == (-0.2, -0.2)


def test_fin_lag_closed_form():
    end, mean = fin_step(0.0, 0.2, 0.05, 0.1, 0.0)
    decay = math.exp(-0.5)
    assert end == pytest.approx(0.2 * (1 - decay), abs=1e-15)
    assert mean == pytest.approx(0.2 - 0.2 * 0.1 / 0.05 * (1 - decay), abs=1e-15)


@pytest.mark.parametrize(
    ("angle", "cmd", "dt", "rate", "end", "mean"),
    [
        (0.0, 0.2, 0.05, 1.0, 0.05, 0.025),  # ramp for the whole step
        (0.0, 0.02, 0.05, 1.0, 0.02, (0.01 * 0.02 + 0.02 * 0.03) / 0.05),  # reaches it at 0.02 s
        (0.1, -0.2, 0.1, 0.5, 0.05, 0.075),  # downwards
    ],
)
def test_fin_rate_limit_closed_form(angle, cmd, dt, rate, end, mean):
    assert fin_step(angle, cmd, dt, 0.0, rate) == pytest.approx((end, mean), abs=1e-15)


@pytest.mark.parametrize(
    ("angle", "cmd", "dt", "tau", "rate"),
    [
        (0.0, 0.24, 0.05, 0.1, 1.0),  # ramp, then lag inside the step
        (0.0, 0.24, 0.05, 0.1, 0.5),  # ramp all step
        (0.2, -0.2, 0.2, 0.05, 2.0),
        (0.0, 0.01, 0.05, 0.1, 1.0),  # lag only (slope below the rate limit)
        (0.0, 0.2, 0.05, 0.1, 1e9),  # rate limit never active
    ],
)
def test_fin_lag_and_rate_limit_match_the_ode(angle, cmd, dt, tau, rate):
    assert fin_step(angle, cmd, dt, tau, rate) == pytest.approx(
        _fine(angle, cmd, dt, tau, rate), abs=1e-9
    )


@pytest.mark.parametrize(("tau", "rate"), [(0.1, 0.0), (0.0, 1.0), (0.1, 1.0), (0.3, 0.4)])
def test_fin_solution_is_exact_under_step_splitting(tau: float, rate: float):
    end, mean = fin_step(0.0, 0.24, 0.1, tau, rate)
    a1, m1 = fin_step(0.0, 0.24, 0.05, tau, rate)
    a2, m2 = fin_step(a1, 0.24, 0.05, tau, rate)
    assert a2 == pytest.approx(end, abs=1e-15)
    assert 0.5 * (m1 + m2) == pytest.approx(mean, abs=1e-15)


def test_fin_converges_to_the_command():
    angle = 0.0
    for _ in range(200):
        angle, _ = fin_step(angle, 0.2, 0.01, 0.1, 0.5)
    assert angle == pytest.approx(0.2, abs=1e-8)
    assert np.isfinite(angle)
