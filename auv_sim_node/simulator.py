"""The simulation core the ROS node wraps: command hygiene, fins, RK4 stepping.

:class:`VehicleSimulator` owns the time, the 12-state (see :mod:`auv_sim_node.dynamics`) and the
actual fin angles; the vehicle it integrates is a :class:`auv_sim_node.plant.ConfiguredVehicle`
(the vehicle file's parameters under a :class:`auv_sim_node.plant.PhysicsConfig`).
:meth:`VehicleSimulator.advance` integrates a whole number of RK4 steps with the fin commands of
one control interval.

Command hygiene (per call and per fin): a NaN/inf command is rejected and counted, and the
previous accepted command is held; a command beyond +-fin_limit is saturated to the limit and
counted. With fin dynamics enabled (first-order lag and/or rate limit, solved exactly per step, see
:func:`auv_sim_node.integrate.fin_step`) the commanded angle drives the actual angle, and the
saturation also clamps the actual angle; the vehicle sees the step-average of the actual angle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from auv_contract.errors import ConfigError
from auv_sim_node.dynamics import STATE_NAMES
from auv_sim_node.integrate import fin_step, rk4_step12
from auv_sim_node.plant import ConfiguredVehicle
from auv_sim_node.trim import trim_level

if TYPE_CHECKING:
    from auv_sim_node.plant import PhysicsConfig
    from auv_sim_node.vehicle import VehicleParams

DURATION_TOL = 1e-9
"""Tolerance [s] on ``duration`` being a whole multiple of ``dt`` (see ``advance``)."""


@dataclass(frozen=True)
class AppliedFins:
    """Fin angles applied by :meth:`VehicleSimulator.advance`: the actual angles at the end of the
    interval (equal to the accepted commands when fin dynamics are off)."""

    rudder: float
    """Rudder angle [rad], positive = trailing edge to port (nose to port)."""
    stern: float
    """Stern-plane angle [rad], positive = trailing edge down (nose down)."""


class VehicleSimulator:
    """Prestero's REMUS-100 integrated with fixed-step RK4.

    Args:
        vehicle: Vehicle parameters as loaded (``ConfiguredVehicle`` applies ``cfg.ballast``).
        cfg: Physics configuration.
    """

    def __init__(self, vehicle: VehicleParams, cfg: PhysicsConfig) -> None:
        self._configure(ConfiguredVehicle(vehicle, cfg))
        self.reset()

    # -- read-only views ------------------------------------------------------------------------
    @property
    def cfg(self) -> PhysicsConfig:
        """The active configuration."""
        return self._cfg

    @property
    def configured(self) -> ConfiguredVehicle:
        """The configured vehicle in use."""
        return self._configured

    @property
    def vehicle(self) -> VehicleParams:
        """The vehicle parameters in use (ballast applied)."""
        return self._configured.vehicle

    @property
    def t(self) -> float:
        """Simulation time since the last reset [s]."""
        return self._t_base + self._steps * self._cfg.dt

    @property
    def state(self) -> tuple[float, ...]:
        """The 12-state (x, y, z, phi, theta, psi, u, v, w, p, q, r) [m, rad, m/s, rad/s]."""
        return self._x

    @property
    def fins(self) -> AppliedFins:
        """The actual fin angles now [rad]."""
        return AppliedFins(self._fin_r, self._fin_s)

    @property
    def rejected(self) -> int:
        """Number of non-finite fin commands rejected since the last reset."""
        return self._rejected

    @property
    def saturated(self) -> int:
        """Number of fin commands saturated at +-fin_limit since the last reset."""
        return self._saturated

    @property
    def finite(self) -> bool:
        """Whether every state component is finite (False once the integration has blown up)."""
        return all(math.isfinite(v) for v in self._x)

    def nonfinite(self) -> tuple[str, ...]:
        """Names (:data:`auv_sim_node.dynamics.STATE_NAMES` order) of the state components
        that are NaN or infinite; empty while the state is sound."""
        if math.isfinite(sum(self._x)):  # the per-tick check (a huge sum only looks closer)
            return ()
        return tuple(n for n, v in zip(STATE_NAMES, self._x, strict=True) if not math.isfinite(v))

    # -- control --------------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to t = 0 and the configured initial condition; counters are cleared."""
        cfg = self._cfg
        rudder = stern = 0.0
        x = [0.0] * 12
        x[2], x[5] = cfg.initial_depth, cfg.initial_yaw
        if cfg.initial == "cruise":
            x[6] = self._configured.cruise_speed
        elif cfg.initial == "cruise_trimmed":
            trim = trim_level(self._configured)
            x = list(trim.state)
            lim = cfg.fin_limit
            rudder, stern = _clip(trim.rudder, lim), _clip(trim.stern, lim)
        x[0] += cfg.initial_north  # the dynamics do not depend on the position: an offset start
        x[1] += cfg.initial_east  # flies the same trajectory, shifted
        if cfg.initial != "rest" and any(cfg.current_ned):
            # Cruise states are relative to the water: add the current in body axes.
            x[6:9] = _add_body_current(x, cfg.current_ned)
        self._x = tuple(float(v) for v in x)
        self._t_base, self._steps = 0.0, 0
        self._fin_r = self._cmd_r = rudder
        self._fin_s = self._cmd_s = stern
        self._rejected = self._saturated = 0

    def reconfigure(self, cfg: PhysicsConfig) -> None:
        """Switch to ``cfg`` keeping time, state, fins and counters.

        Everything applies from the next :meth:`advance` on, except ``initial`` and the
        ``initial_*`` position and yaw, which apply at the next :meth:`reset`.
        """
        self._t_base, self._steps = self.t, 0
        self._configure(self._configured.with_config(cfg))

    def last_command(self, name: str) -> float:
        """The held (last accepted, saturated) command of ``"rudder"`` or ``"stern"`` [rad]."""
        if name == "rudder":
            return self._cmd_r
        if name == "stern":
            return self._cmd_s
        raise ValueError(f"fin = {name!r} is not one of: rudder, stern")

    def advance(self, duration: float, rudder_cmd: float, stern_cmd: float) -> AppliedFins:
        """Integrate ``round(duration / dt)`` RK4 steps with the given fin commands.

        Args:
            duration: Interval [s], a whole multiple of ``dt`` (within 1e-9 s); 0 is allowed.
            rudder_cmd: Rudder command [rad] (hygiene as described in the module).
            stern_cmd: Stern-plane command [rad].

        Returns:
            The fin angles applied at the end of the interval.

        Raises:
            ConfigError: ``duration`` is negative, not finite or not a whole multiple of ``dt``.
        """
        cfg = self._cfg
        dt = cfg.dt
        if not (math.isfinite(duration) and duration >= 0.0):
            raise ConfigError(f"duration = {duration!r} s must be a finite number >= 0")
        n = round(duration / dt)
        if abs(n * dt - duration) > DURATION_TOL:
            raise ConfigError(f"duration = {duration!r} s is not a whole multiple of dt = {dt} s")
        self._cmd_r = dr = self._accept(rudder_cmd, self._cmd_r)
        self._cmd_s = ds = self._accept(stern_cmd, self._cmd_s)
        f, x = self._model.derivatives, self._x
        tau, rate, lim = cfg.fin_time_constant, cfg.fin_rate_limit, cfg.fin_limit
        if tau == 0.0 and rate == 0.0:
            for _ in range(n):
                x = rk4_step12(f, x, dt, dr, ds)
            if n:
                self._fin_r, self._fin_s = dr, ds
        else:
            ar, as_ = self._fin_r, self._fin_s
            for _ in range(n):
                ar, mr = fin_step(ar, dr, dt, tau, rate)
                as_, ms = fin_step(as_, ds, dt, tau, rate)
                ar, as_ = _clip(ar, lim), _clip(as_, lim)
                x = rk4_step12(f, x, dt, _clip(mr, lim), _clip(ms, lim))
            self._fin_r, self._fin_s = ar, as_
        self._x = x
        self._steps += n
        return AppliedFins(self._fin_r, self._fin_s)

    # -- internals ------------------------------------------------------------------------------
    def _configure(self, configured: ConfiguredVehicle) -> None:
        self._configured, self._cfg, self._model = configured, configured.cfg, configured.model

    def _accept(self, command: float, held: float) -> float:
        value = float(command)
        if not math.isfinite(value):
            self._rejected += 1
            return held
        lim = self._cfg.fin_limit
        if value > lim or value < -lim:
            self._saturated += 1
            return _clip(value, lim)
        return value


def _clip(value: float, limit: float) -> float:
    return limit if value > limit else -limit if value < -limit else value


def _add_body_current(x: list[float], current_ned: tuple[float, float, float]) -> list[float]:
    """Body velocity (u, v, w) of ``x`` plus the NED current expressed in body axes [m/s]."""
    phi, th, psi = x[3], x[4], x[5]
    sph, cph, sth, cth, sps, cps = (
        math.sin(phi), math.cos(phi), math.sin(th), math.cos(th), math.sin(psi), math.cos(psi)
    )  # fmt: skip
    n, e, d = current_ned
    uc = cps * cth * n + sps * cth * e - sth * d
    vc = (cps * sth * sph - sps * cph) * n + (sps * sth * sph + cps * cph) * e + cth * sph * d
    wc = (cps * sth * cph + sps * sph) * n + (sps * sth * cph - cps * sph) * e + cth * cph * d
    return [x[6] + uc, x[7] + vc, x[8] + wc]
