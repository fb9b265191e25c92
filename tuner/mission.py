"""The spiral-dive mission in a plain Python loop over the pure cores (no ROS).

This is the reference the graph is checked against (same cores, same tick order, same message
round trips of the measured angles) and the fastest way to run a mission: the limit of what the
graph can reach, the engine of the stability and control-rate studies.

Tick order, identical to the lockstep graph: at tick k (t_k = k * tick_period) the simulator's state
is measured (yaw and pitch go through the odometry quaternion, as in the nodes), the guidance gives
the references at t_k, every controller whose period divides t_k computes its fin command, and the
simulator integrates [t_k, t_k+1] with the latest commands (held between controller ticks).

The nodes step the inactive types' shadow cores every tick (and discard their outputs) to be warm
at a swap. A run without swaps does not need them: ``run_mission(spec, shadow=False)`` (the
tuner's mission engine) runs each axis with ``swap_init = prime``, which steps the active core
alone; its commands are the same bit for bit (``tests/tuner/test_mission_speed.py``), at about
a quarter less wall time.

Sensors (``MissionSpec.sensors``, :mod:`auv_sim_node.sensors`): the controllers see the measured
state of each tick (what the simulator node publishes on the odometry topics), the record keeps
the true state (what it publishes on ``odom/truth``, and what scoring uses); the measured one is
in :attr:`MissionRecord.measured`. Off (``None`` or all options at 0), the loop is unchanged.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from auv_contract.frames import euler_from_quat, quat_from_euler
from auv_control_node.axis import AxisConfig, AxisController, Measurement
from auv_control_node.paramfile import load_param_file
from auv_score.bagdata import RunData
from auv_sim_node.plant import PhysicsConfig
from auv_sim_node.sensors import SensorConfig, SensorModel
from auv_sim_node.simulator import VehicleSimulator
from auv_sim_node.vehicle import VehicleParams, load_vehicle
from guidance_node.profiles import GuidanceConfig, SpiralReference

AXIS_RUN_KEYS = tuple(f.name for f in dataclasses.fields(AxisConfig))
"""Run settings of a controller parameter file that the plain loop applies (as the node)."""


@dataclass(frozen=True)
class AxisSetup:
    """One controller node's settings: run config and ``{stage: {type: params}}``."""

    cfg: AxisConfig = field(default_factory=AxisConfig)
    params: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)

    def law(self, axis: str) -> AxisController:
        """A fresh controller of ``axis`` (``heading`` | ``depth``) with these settings."""
        return AxisController(axis, self.cfg, self.params)


def axis_setup_from_files(*paths: str | Path, **run: Any) -> AxisSetup:
    """An :class:`AxisSetup` from controller parameter files (later files win) and overrides."""
    params: dict[str, dict[str, Any]] = {}
    settings: dict[str, Any] = {}
    for path in paths:
        loaded = load_param_file(path)
        for key, value in loaded.items():
            if isinstance(value, Mapping):
                for type_name, values in value.items():
                    params.setdefault(key, {}).setdefault(type_name, {}).update(values)
            elif key in AXIS_RUN_KEYS:
                settings[key] = value
    settings.update(run)
    return AxisSetup(AxisConfig(**settings), params)


@dataclass(frozen=True)
class MissionSpec:
    """Everything a spiral-dive run depends on."""

    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    guidance: GuidanceConfig = field(default_factory=GuidanceConfig)
    heading: AxisSetup = field(default_factory=AxisSetup)
    depth: AxisSetup = field(default_factory=AxisSetup)
    tick_period: float = 0.05
    end_time: float = 300.0
    vehicle: VehicleParams | None = None
    """Vehicle parameters; ``None`` = the packaged Prestero file."""
    sensors: SensorConfig | None = None
    """What the controllers' odometry gets wrong; ``None`` = the true state (as all options 0)."""


@dataclass
class MissionRecord:
    """Arrays over the ticks 0..N (fins: over the intervals 0..N-1, padded with the last value)."""

    t: np.ndarray
    state: np.ndarray
    """(N+1, 12): x, y, z, phi, theta, psi, u, v, w, p, q, r (NED) [m, rad, m/s, rad/s]."""
    rudder: np.ndarray
    stern: np.ndarray
    depth_ref: np.ndarray
    yaw_ref: np.ndarray
    pitch_cmd: np.ndarray
    diverged: bool = False
    current_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """The constant ocean current of the run (north, east, down) [m/s]."""
    measured: np.ndarray | None = None
    """(N+1, 12): the state the controllers saw (sensors on), else ``None`` (the truth)."""

    @property
    def speed(self) -> np.ndarray:
        """Speed over ground |(u, v, w)| [m/s].

        The state's body velocity is relative to the ground (the model adds the current in the
        kinematics, :mod:`auv_sim_node.dynamics`); see :attr:`water_speed`.
        """
        return np.linalg.norm(self.state[:, 6:9], axis=1)

    @property
    def water_speed(self) -> np.ndarray:
        """Speed through the water |(u, v, w) - R^T v_c| [m/s] (equal to :attr:`speed` in still
        water; R: body-to-NED rotation of the ZYX Euler angles)."""
        phi, th, psi = self.state[:, 3], self.state[:, 4], self.state[:, 5]
        sph, cph, sth, cth = np.sin(phi), np.cos(phi), np.sin(th), np.cos(th)
        sps, cps = np.sin(psi), np.cos(psi)
        n, e, d = self.current_ned
        uc = cps * cth * n + sps * cth * e - sth * d
        vc = (cps * sth * sph - sps * cph) * n + (sps * sth * sph + cps * cph) * e + cth * sph * d
        wc = (cps * sth * cph + sps * sph) * n + (sps * sth * cph - cps * sph) * e + cth * cph * d
        rel = self.state[:, 6:9] - np.column_stack((uc, vc, wc))
        return np.linalg.norm(rel, axis=1)

    def to_run(self, label: str = "mission") -> RunData:
        """The record in the shape the bag scorer uses (yaw unwrapped as in bags)."""
        state = self.state.copy()
        state[:, 5] = np.unwrap(state[:, 5]) if np.all(np.isfinite(state[:, 5])) else state[:, 5]
        return RunData(Path(label), self.t, state, self.depth_ref, self.yaw_ref, self.rudder,
                       self.stern, False, "mission")  # fmt: skip


def measure(state: tuple[float, ...]) -> Measurement:
    """What a controller node extracts from the ``odom_ned`` message of ``state``."""
    phi, theta, psi = euler_from_quat(quat_from_euler(state[3], state[4], state[5]))
    return Measurement(psi=psi, z=float(state[2]), theta=theta, u=float(state[6]), phi=phi,
                       q=float(state[10]), r=float(state[11]))  # fmt: skip


@functools.cache
def _packaged_vehicle() -> VehicleParams:
    """The packaged vehicle file, read once (the parameters are frozen)."""
    return load_vehicle()


def _unshadowed(cfg: AxisConfig) -> AxisConfig:
    """``cfg`` with ``swap_init = prime``: only the active core is stepped (no swap follows)."""
    return cfg if cfg.swap_init == "prime" else dataclasses.replace(cfg, swap_init="prime")


def run_mission(
    spec: MissionSpec, *, divergence_depth: float = 1e3, shadow: bool = True
) -> MissionRecord:
    """Run the mission; stops early (``diverged``) on a non-finite state or absurd excursion.

    ``shadow=False``: do not step the inactive types' cores (module docstring; only for a run in
    which no axis swaps its type).
    """
    vehicle = spec.vehicle if spec.vehicle is not None else _packaged_vehicle()
    sim = VehicleSimulator(vehicle, spec.physics)
    sensors = SensorModel(spec.sensors) if spec.sensors is not None else None
    if sensors is not None and not sensors.enabled:
        sensors = None
    guide = SpiralReference(spec.guidance)
    cfgs = {"heading": spec.heading.cfg, "depth": spec.depth.cfg}
    if not shadow:  # no swap in this run: the inactive types' shadow cores are not stepped
        cfgs = {axis: _unshadowed(cfg) for axis, cfg in cfgs.items()}
    laws = {
        "heading": AxisController("heading", cfgs["heading"], spec.heading.params),
        "depth": AxisController("depth", cfgs["depth"], spec.depth.params),
    }
    tick_ns = round(spec.tick_period * 1e9)
    period_ns = {axis: round(law.cfg.control_period * 1e9) for axis, law in laws.items()}
    n = round(spec.end_time / spec.tick_period)
    t = np.arange(n + 1) * (tick_ns * 1e-9)
    states = np.full((n + 1, 12), np.nan)
    fins = np.full((n + 1, 2), np.nan)
    refs = np.full((n + 1, 3), np.nan)
    seen = np.full((n + 1, 12), np.nan) if sensors is not None else None
    cmd = {"heading": 0.0, "depth": 0.0}
    diverged = False
    last = n
    for k in range(n + 1):
        t_ns = k * tick_ns
        state = sim.state
        states[k] = state
        ref = guide.at(t_ns * 1e-9)
        refs[k, 0], refs[k, 1] = ref.depth, ref.yaw
        if sensors is not None:  # one measurement per published tick, the last one included
            state = sensors.measure(state)
            seen[k] = state
        if k == n:
            break
        meas = measure(state)
        for axis, law in laws.items():
            if t_ns % period_ns[axis] == 0:
                cmd[axis] = law.step(
                    meas, ref.depth, ref.yaw, depth_rate=ref.depth_rate, yaw_rate=ref.yaw_rate
                )
        refs[k, 2] = laws["depth"].pitch_command
        applied = sim.advance(spec.tick_period, cmd["heading"], cmd["depth"])
        fins[k] = applied.rudder, applied.stern
        if not sim.finite or abs(sim.state[2]) > divergence_depth:
            diverged, last = True, k + 1
            states[last] = sim.state
            break
    fins[last] = fins[last - 1]
    sl = slice(0, last + 1)
    return MissionRecord(
        t=t[sl], state=states[sl], rudder=fins[sl, 0], stern=fins[sl, 1],
        depth_ref=refs[sl, 0], yaw_ref=refs[sl, 1], pitch_cmd=refs[sl, 2], diverged=diverged,
        current_ned=spec.physics.current_ned, measured=None if seen is None else seen[sl],
    )  # fmt: skip
