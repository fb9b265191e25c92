"""Fixed-step integration: classic RK4 for the vehicle, exact solution of the fin actuator.

Both work on plain floats (the per-step hot path); inputs are held constant within a step.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

State = tuple[float, ...]


def rk4_step(f: Callable[..., Sequence[float]], x: Sequence[float], dt: float, *args: Any) -> State:
    """One classic fourth-order Runge-Kutta step (Prestero 2001, Eqs. 6.16-6.18), any dimension.

    Args:
        f: Time-invariant derivative ``f(x, *args) -> x_dot``; ``x`` may be a list or tuple.
        x: State at the start of the step.
        dt: Step [s].
        *args: Inputs, held constant over the step (e.g. rudder and stern angles [rad]).

    Returns:
        The state after ``dt``, as a new tuple (``x`` is not modified).
    """
    h2 = 0.5 * dt
    k1 = f(x, *args)
    k2 = f([a + h2 * b for a, b in zip(x, k1, strict=True)], *args)
    k3 = f([a + h2 * b for a, b in zip(x, k2, strict=True)], *args)
    k4 = f([a + dt * b for a, b in zip(x, k3, strict=True)], *args)
    h6 = dt / 6.0
    return tuple(
        [
            a + h6 * (b1 + 2.0 * (b2 + b3) + b4)
            for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4, strict=True)
        ]
    )


def rk4_step12(
    f: Callable[..., Sequence[float]], x: Sequence[float], dt: float, *args: Any
) -> State:
    """:func:`rk4_step` hand-unrolled for the 12-state vehicle (about 1.5x faster; same result)."""
    h2 = 0.5 * dt
    # fmt: off
    x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11 = x
    a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11 = f(x, *args)
    b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11 = f((
        x0 + h2 * a0, x1 + h2 * a1, x2 + h2 * a2, x3 + h2 * a3, x4 + h2 * a4, x5 + h2 * a5,
        x6 + h2 * a6, x7 + h2 * a7, x8 + h2 * a8, x9 + h2 * a9, x10 + h2 * a10, x11 + h2 * a11,
    ), *args)
    c0, c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11 = f((
        x0 + h2 * b0, x1 + h2 * b1, x2 + h2 * b2, x3 + h2 * b3, x4 + h2 * b4, x5 + h2 * b5,
        x6 + h2 * b6, x7 + h2 * b7, x8 + h2 * b8, x9 + h2 * b9, x10 + h2 * b10, x11 + h2 * b11,
    ), *args)
    d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11 = f((
        x0 + dt * c0, x1 + dt * c1, x2 + dt * c2, x3 + dt * c3, x4 + dt * c4, x5 + dt * c5,
        x6 + dt * c6, x7 + dt * c7, x8 + dt * c8, x9 + dt * c9, x10 + dt * c10, x11 + dt * c11,
    ), *args)
    h6 = dt / 6.0
    return (
        x0 + h6 * (a0 + 2.0 * (b0 + c0) + d0), x1 + h6 * (a1 + 2.0 * (b1 + c1) + d1),
        x2 + h6 * (a2 + 2.0 * (b2 + c2) + d2), x3 + h6 * (a3 + 2.0 * (b3 + c3) + d3),
        x4 + h6 * (a4 + 2.0 * (b4 + c4) + d4), x5 + h6 * (a5 + 2.0 * (b5 + c5) + d5),
        x6 + h6 * (a6 + 2.0 * (b6 + c6) + d6), x7 + h6 * (a7 + 2.0 * (b7 + c7) + d7),
        x8 + h6 * (a8 + 2.0 * (b8 + c8) + d8), x9 + h6 * (a9 + 2.0 * (b9 + c9) + d9),
        x10 + h6 * (a10 + 2.0 * (b10 + c10) + d10), x11 + h6 * (a11 + 2.0 * (b11 + c11) + d11),
    )
    # fmt: on


def rk4_steps(
    f: Callable[..., Sequence[float]], x: Sequence[float], dt: float, n: int, *args: Any
) -> State:
    """``n`` :func:`rk4_step` calls with the same inputs; returns the final state (tuple)."""
    step = rk4_step12 if len(x) == 12 else rk4_step
    state = tuple(x)
    for _ in range(n):
        state = step(f, state, dt, *args)
    return state


def fin_step(
    angle: float, command: float, dt: float, time_constant: float, rate_limit: float
) -> tuple[float, float]:
    """Exact solution of the fin actuator over one step with a constant command.

    The actuator is ``angle_dot = clip((command - angle) / T, -R, R)`` (first-order lag with time
    constant T and rate limit R); ``T = 0`` means no lag (a pure rate limit, or an instantaneous fin
    if ``R = 0`` too) and ``R = 0`` means no rate limit. The solution is piecewise: a ramp at the
    rate limit while ``|command - angle| > R T``, then the exponential approach.

    Args:
        angle: Fin angle at the start of the step [rad].
        command: Commanded angle, constant over the step [rad].
        dt: Step [s].
        time_constant: T [s], 0 = no lag.
        rate_limit: R [rad/s], 0 = no rate limit.

    Returns:
        ``(end, mean)``: the angle at the end of the step and its exact average over the step
        [rad]; the vehicle is driven with the average, held constant within the RK4 step.
    """
    err = command - angle
    if err == 0.0 or dt <= 0.0:
        return angle, angle
    sign = 1.0 if err > 0.0 else -1.0
    t = 0.0  # time used so far
    area = 0.0  # integral of the angle over [0, t]
    if rate_limit > 0.0:
        # Ramp phase: the lag would move faster than R while |err| > R T (always, if T = 0).
        ramp_until = abs(err) - rate_limit * time_constant
        if ramp_until > 0.0:
            t_ramp = min(ramp_until / rate_limit, dt)
            area = angle * t_ramp + 0.5 * sign * rate_limit * t_ramp * t_ramp
            angle += sign * rate_limit * t_ramp
            t = t_ramp
            if t >= dt:
                return angle, area / dt
    rest = dt - t
    if time_constant > 0.0:
        decay = math.exp(-rest / time_constant)
        gap = angle - command
        area += command * rest + gap * time_constant * (1.0 - decay)
        angle = command + gap * decay
    else:  # no lag: the fin sits at the command (after the ramp, if rate limited)
        area += command * rest
        angle = command
    return angle, area / dt
