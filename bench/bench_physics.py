"""Physics speed: RK4 steps per second of the fast core and of the numpy reference, side by side.

Run: ``.venv/bin/python bench/bench_physics.py [--steps N] [--repeat R]``. Each variant integrates
the same open-loop cruise (X_prop = 3.86 N, W = B, 1 deg of rudder and stern plane) from the same
state with dt = 0.01 s; the figure is the best of R runs. The final states of the fast core and
the numpy reference are compared (they must agree to round-off). Timing depends on the machine
and its load; tests never assert on it.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable

import numpy as np

from auv_sim_node.dynamics import RemusModel, derivatives_numpy
from auv_sim_node.integrate import rk4_step, rk4_step12
from auv_sim_node.plant import ConfiguredVehicle, PhysicsConfig
from auv_sim_node.simulator import VehicleSimulator
from auv_sim_node.vehicle import VehicleParams, load_vehicle

DT = 0.01
FIN = math.radians(1.0)


def _best(runs: list[Callable[[], object]], repeat: int) -> list[float]:
    """Best wall time [s] of each run; the runs are interleaved so that load drifts hit all."""
    best = [math.inf] * len(runs)
    for _ in range(repeat):
        for i, run in enumerate(runs):
            t0 = time.perf_counter()
            run()
            best[i] = min(best[i], time.perf_counter() - t0)
    return best


def _fast(
    params: VehicleParams,
    x0: tuple[float, ...],
    n: int,
    step: Callable[..., tuple[float, ...]] = rk4_step12,
) -> tuple[float, ...]:
    f, x, dt, fin = RemusModel(params).derivatives, x0, DT, FIN
    for _ in range(n):
        x = step(f, x, dt, fin, fin)
    return x


def _simulator(params: VehicleParams, n: int) -> tuple[float, ...]:
    sim = VehicleSimulator(params, PhysicsConfig(dt=DT, initial="cruise"))
    sim.advance(n * DT, FIN, FIN)
    return sim.state


def _numpy(params: VehicleParams, x0: tuple[float, ...], n: int) -> np.ndarray:
    x, dt, fin = np.array(x0), DT, FIN
    h2, h6 = 0.5 * dt, dt / 6.0
    for _ in range(n):
        k1 = derivatives_numpy(x, fin, fin, params)
        k2 = derivatives_numpy(x + h2 * k1, fin, fin, params)
        k3 = derivatives_numpy(x + h2 * k2, fin, fin, params)
        k4 = derivatives_numpy(x + dt * k3, fin, fin, params)
        x = x + h6 * (k1 + 2.0 * (k2 + k3) + k4)
    return x


def main(argv: list[str] | None = None) -> int:
    """Print the steps/s table; returns the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20_000, help="RK4 steps per timed run")
    parser.add_argument("--repeat", type=int, default=3, help="timed runs per variant (best)")
    args = parser.parse_args(argv)
    n, n_np = args.steps, max(1, args.steps // 10)
    configured = ConfiguredVehicle(load_vehicle(), PhysicsConfig(ballast="neutral"))
    params = configured.vehicle
    x0 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, configured.cruise_speed, 0, 0, 0, 0, 0)
    x0 = tuple(float(v) for v in x0)

    t_fast, t_gen, t_sim, t_np = _best(
        [
            lambda: _fast(params, x0, n),
            lambda: _fast(params, x0, n, rk4_step),
            lambda: _simulator(params, n),
            lambda: _numpy(params, x0, n_np),
        ],
        args.repeat,
    )
    diff = float(np.max(np.abs(np.array(_fast(params, x0, n_np)) - _numpy(params, x0, n_np))))

    rows = [
        ("fast core, RemusModel + rk4_step12", n / t_fast),
        ("fast core, RemusModel + generic rk4_step", n / t_gen),
        ("VehicleSimulator.advance (fast core)", n / t_sim),
        ("numpy reference, derivatives_numpy + RK4", n_np / t_np),
    ]
    print(f"RK4 physics steps per second (dt = {DT} s, best of {args.repeat}):")
    for name, rate in rows:
        print(f"  {name:<44s} {rate:>10,.0f} steps/s  {1e6 / rate:8.1f} us/step")
    print(f"  ratio fast core / numpy reference: {rows[0][1] / rows[3][1]:.1f}x")
    print(f"  300 s spiral at dt = {DT} s: {300 / DT / rows[0][1]:.2f} s of physics (fast core)")
    print(f"  max |state difference| after {n_np} steps, fast vs numpy: {diff:.1e}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
