"""One control axis (heading or depth) as the node runs it: stages, swapping, retuning (pure).

An axis turns a measurement and a reference into a fin angle in the plant's sign convention
(:mod:`auv_control_node.tracking`):

* ``heading``: yaw error -> rudder (one stage, ``heading``);
* ``depth``, structure ``direct`` (the paper's): depth error -> stern plane (one stage, ``depth``);
* ``depth``, structure ``cascade`` (the standard REMUS structure): depth error -> pitch command
  (stage ``cascade_depth``, output limit = ``pitch_limit``) -> pitch error -> stern plane (stage
  ``cascade_pitch``). Each stage is a controller of the chosen type with its own parameters.

Every stage keeps one core per controller type. The inactive types run in shadow: they are stepped
with the same error every tick and their outputs discarded, so their filters are warm at a swap of
``controller_type`` (no cold-start kick). With ``swap_init = prime`` the incoming core is instead
primed at the swap with the current error and rate (cheaper; approximate history). Either way a
warm core still commands what *its* law wants, which can be far from the outgoing command (two
laws, one error; a shadow FOPID's integrator winds up on the error the other law leaves). The swap
is therefore a bumpless transfer per stage (:mod:`auv_control_node.swap`): at the swap tick the
stage sends the outgoing command, an integrating FOPID takes it over through its integral state
(back-calculation), any other law through an offset that decays with ``swap_blend_time``. A
retuned core is rebuilt and primed at the current error and rate, so a retune never starts a
filter from zero.

A retune of the law that flies is bumpless the same way (``swap_blend_time`` > 0): at the first
step with the new parameters the old core is stepped too and the stage goes from its command to
the new core's through the swap's transfer (an integrating FOPID takes the old command over
through its integral state, so its integral share is kept; any other law through the decaying
offset), and a retuned integral path continues from the old path's value (its gain acts on the
error from there on; a path switched off hands its value to the decaying offset). Which retunes
may apply at all is :mod:`auv_control_node.safety`'s question (the node asks it).

What the measurements add to each stage's error may be low-pass filtered before the stage sees
it (``yaw_filter_tau``, ``depth_filter_tau``, ``pitch_filter_tau``:
:mod:`auv_control_node.measurement_filter`; off by default, fixed for a run): the filter acts on
the tracking error, so a ramping reference (the spiral's yaw and depth) costs no steady lag, and
its noise is the measurement's; the feed-forward's speed is never filtered.

Gyro rate damping (beyond the paper; ``yaw_rate_damping`` on the heading axis,
``pitch_rate_damping`` on the depth axis; off by default, fixed for a run): the fin gets
``k (rate - rate_ref)`` in the plant's convention on top of the law, the Euler rate of the
angle the axis steers from what a rate gyro and the attitude measure (the odometry's body rates
q, r, roll and pitch): psi_dot = (q sin(phi) + r cos(phi)) / cos(theta) for the rudder with the
reference yaw rate as rate_ref, theta_dot = q cos(phi) - r sin(phi) for the stern plane with
rate_ref = 0. On the REMUS both fins' moments oppose a positive rate (``plant_linear.yaml``:
dr/d(rudder) < 0, dq/d(stern) < 0), so k > 0 damps. A law that differentiates a noisy compass
or depth gauge gets its lead from the gyro instead, and its error may be filtered harder for the
same margin. The term is common to every controller type (a swap or retune does not touch it)
and goes into the gain check (:func:`auv_control_node.safety.check_axis`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from auv_contract.errors import ConfigError
from auv_contract.paramspec import check_ranges, config_from_mapping, param
from auv_control_node.aids import IntegralConfig, IntegralPath, pitch_feedforward
from auv_control_node.measurement_filter import LowPass
from auv_control_node.registry import CONTROLLER_TYPES, Controller, make_config, make_controller
from auv_control_node.swap import BLEND_TIME_DEFAULT, StageTransfer
from auv_control_node.tracking import (
    PITCH_CMD_SIGN,
    RUDDER_SIGN,
    STERN_SIGN_CASCADE,
    STERN_SIGN_DIRECT,
    depth_error,
    heading_error,
    pitch_error,
)

AXES = ("heading", "depth")
STAGES = {
    ("heading", "direct"): ("heading",),
    ("depth", "direct"): ("depth",),
    ("depth", "cascade"): ("cascade_depth", "cascade_pitch"),
}
ALL_STAGES = ("heading", "depth", "cascade_depth", "cascade_pitch")
INTEGRAL = "integral"
"""Key of a stage's integral path in parameters (``<stage>.integral.ki``)."""


@dataclass(frozen=True, kw_only=True)
class AxisConfig:
    """How one controller node runs its axis."""

    controller_type: str = param(
        "sifoflc",
        "Active controller type (swap at runtime: bumpless, at the next tick boundary)",
        choices=CONTROLLER_TYPES,
    )
    control_period: float = param(
        0.05,
        "Control period in sim time (a multiple of the simulator's tick_period)",
        unit="s",
        lo=1e-3,
        hi=1.0,
        read_only=True,
    )
    structure: str = param(
        "direct",
        "Depth axis: direct (paper: depth error -> stern plane) or "
        "cascade (depth error -> pitch command -> stern plane)",
        choices=("direct", "cascade"),
        read_only=True,
    )
    pitch_limit: float = param(
        math.radians(20.0), "Cascade: limit of the pitch command", unit="rad", lo=0.01, hi=1.2
    )
    swap_init: str = param(
        "shadow",
        "State of the incoming controller's filters at a swap: "
        "shadow (it ran all along) or prime (primed at the current error)",
        choices=("shadow", "prime"),
    )
    feedforward: bool = param(
        False,
        "Reference feed-forward (beyond the paper, auv_control_node.aids): cascade pitch "
        "command + the pitch the depth ramp needs at the measured speed; rudder + "
        "yaw_rate_ff_gain times the reference yaw rate",
    )
    feedforward_speed: float = param(
        0.0,
        "Speed through the water for the pitch feed-forward (the commanded cruise speed; "
        "params/water_speed.yaml: 1.5436 m/s); 0 = the odometry's forward speed u, which is "
        "over ground and so wrong in a current",
        unit="m/s",
        lo=0.0,
        hi=10.0,
    )
    yaw_rate_ff_gain: float = param(
        0.0,
        "Feed-forward rudder per unit of reference yaw rate (plant sign convention)",
        unit="rad/(rad/s)",
        lo=-100.0,
        hi=100.0,
    )
    unsafe_gains: bool = param(
        False,
        "Expert override: apply a retune or swap that the gain check (auv_control_node.safety: "
        "near-zero gains, an unstable loop, a modulus margin below 0.1) refuses; each one is "
        "logged as a warning with the reason",
    )
    depth_filter_tau: float = param(
        0.0,
        "Depth axis: time constant of the first-order low-pass on the depth error (what the "
        "measured depth adds to it; auv_control_node.measurement_filter); 0 = off (the paper's "
        "raw measurement)",
        unit="s",
        lo=0.0,
        hi=30.0,
        read_only=True,
    )
    pitch_filter_tau: float = param(
        0.0,
        "Cascade depth axis: time constant of the low-pass on the pitch error; 0 = off",
        unit="s",
        lo=0.0,
        hi=30.0,
        read_only=True,
    )
    yaw_filter_tau: float = param(
        0.0,
        "Heading axis: time constant of the low-pass on the yaw error (continuous through "
        "+-180 deg); 0 = off",
        unit="s",
        lo=0.0,
        hi=30.0,
        read_only=True,
    )
    yaw_rate_damping: float = param(
        0.0,
        "Heading axis: gyro rate damping, rudder + k (psi_dot - psi_dot_ref) with the yaw rate "
        "from the measured body rates and attitude (beyond the paper; module docstring); "
        "0 = off",
        unit="rad/(rad/s)",
        lo=0.0,
        hi=50.0,
        read_only=True,
    )
    pitch_rate_damping: float = param(
        0.0,
        "Depth axis: gyro rate damping, stern plane + k theta_dot with the pitch rate from the "
        "measured body rates and roll (beyond the paper); 0 = off",
        unit="rad/(rad/s)",
        lo=0.0,
        hi=50.0,
        read_only=True,
    )
    swap_blend_time: float = param(
        BLEND_TIME_DEFAULT,
        "Bumpless swap: time constant of the decay from the outgoing to the incoming command "
        "(integrating FOPID: integrator initialised instead); 0 = off (hard switch)",
        unit="s",
        lo=0.0,
        hi=60.0,
    )

    def __post_init__(self) -> None:
        check_ranges(self)


@dataclass(frozen=True)
class Measurement:
    """What the axes need from the odometry (NED): yaw [rad], depth [m], pitch [rad], the
    forward speed u [m/s] (only the pitch feed-forward uses it; NaN = unknown), and the roll
    [rad] and body pitch and yaw rates q, r [rad/s] (only the rate damping uses them; NaN =
    unknown)."""

    psi: float
    z: float
    theta: float
    u: float = math.nan
    phi: float = math.nan
    q: float = math.nan
    r: float = math.nan

    def finite(self) -> bool:
        """No NaN or infinity."""
        return all(math.isfinite(v) for v in (self.psi, self.z, self.theta))


class AxisController:
    """The control law of one axis with every controller type ready.

    Args:
        axis: ``heading`` or ``depth``.
        cfg: Run configuration of the axis.
        params: ``{stage: {type: parameter mapping or config}}``; missing entries use defaults.
            A stage may also hold ``"integral"``: its :class:`~auv_control_node.aids.IntegralConfig`
            (the integral path, off unless ``ki != 0``).

    Raises:
        ConfigError: unknown axis, stage, type or parameter.
    """

    def __init__(self, axis: str, cfg: AxisConfig, params: Mapping[str, Mapping[str, Any]]) -> None:
        if axis not in AXES:
            raise ConfigError(f"axis = {axis!r}; expected one of: {', '.join(AXES)}")
        structure = cfg.structure if axis == "depth" else "direct"
        self.axis, self.cfg, self.stages = axis, cfg, STAGES[(axis, structure)]
        self._cores: dict[str, dict[str, Controller]] = {}
        for stage in self.stages:
            given = params.get(stage, {})
            self._cores[stage] = {
                t: self._build(stage, t, given.get(t, {})) for t in CONTROLLER_TYPES
            }
        self._integral: dict[str, IntegralPath] = {}
        self._pushing: dict[str, int] = {}  # sign of each stage's saturation at the last step
        for stage in self.stages:
            self.retune(stage, INTEGRAL, params.get(stage, {}).get(INTEGRAL, {}))
        self._errors: dict[str, tuple[float, float]] = {}
        self._transfer = {
            stage: StageTransfer(cfg.control_period, cfg.swap_blend_time) for stage in self.stages
        }
        self._outgoing: str | None = None  # the type swapped away from, until the next step
        self._retuned: dict[str, Controller] = {}  # stage -> the active core a retune replaced
        self._retuned_paths: dict[str, IntegralPath] = {}  # stage -> the replaced integral path
        self.output = self.pitch_command = 0.0
        self.held = 0
        h = cfg.control_period
        self._filters = (
            LowPass(cfg.yaw_filter_tau, h, angle=True),
            LowPass(cfg.depth_filter_tau, h),
            LowPass(cfg.pitch_filter_tau, h),
        )
        self.speed = math.nan
        """Forward speed of the last finite measurement [m/s] (NaN before): the operating point
        of the gain check."""

    def _build(self, stage: str, type_name: str, params: Any) -> Controller:
        cfg = make_config(type_name, params, source=f"{stage}.{type_name}")
        if stage == "cascade_depth":  # the outer stage's output is a pitch command
            cfg = dataclasses.replace(cfg, fin_limit=self.cfg.pitch_limit)
        return make_controller(type_name, cfg, self.cfg.control_period)

    @property
    def damping(self) -> float:
        """The axis's gyro rate damping [rad/(rad/s)] (0: off; read-only)."""
        return self.cfg.yaw_rate_damping if self.axis == "heading" else self.cfg.pitch_rate_damping

    @property
    def active_type(self) -> str:
        """The controller type whose output is used."""
        return self.cfg.controller_type

    def config_of(self, stage: str, type_name: str) -> Any:
        """The config of one core."""
        return self._cores[stage][type_name].config

    def integral_config(self, stage: str) -> IntegralConfig | None:
        """The config of the stage's integral path (``None``: off)."""
        path = self._integral.get(stage)
        return path.config if path is not None else None

    def set_run_config(self, cfg: AxisConfig) -> None:
        """Apply a new run config at a tick boundary (type swap, limits, swap mode)."""
        fixed = ("structure", "control_period", "depth_filter_tau", "pitch_filter_tau",
                 "yaw_filter_tau", "yaw_rate_damping", "pitch_rate_damping")  # fmt: skip
        if any(getattr(cfg, f) != getattr(self.cfg, f) for f in fixed):
            raise ConfigError(f"{', '.join(fixed)} cannot change during a run")
        swapping = cfg.controller_type != self.cfg.controller_type
        if swapping and self._outgoing is None:
            self._outgoing = self.cfg.controller_type  # A -> B -> C in one boundary: A -> C
        self.cfg = cfg
        for transfer in self._transfer.values():
            transfer.set_time_constant(cfg.swap_blend_time)
        if self._outgoing == cfg.controller_type:
            self._outgoing = None  # swapped back before any step: nothing happened
        if swapping and self._outgoing is not None and cfg.swap_init == "prime":
            for stage in self.stages:
                e, e_dot = self._errors.get(stage, (0.0, 0.0))
                self._cores[stage][cfg.controller_type].prime(e, e_dot)

    def retune(self, stage: str, type_name: str, params: Mapping[str, Any]) -> None:
        """Replace one core's parameters; the new core is primed at the current error and rate.

        ``type_name = "integral"`` replaces the stage's integral path (it restarts empty).
        """
        if stage not in self._cores:
            raise ConfigError(
                f"stage {stage!r} is not used by this axis ({', '.join(self.stages)})"
            )
        if type_name == INTEGRAL:
            cfg = (
                params
                if isinstance(params, IntegralConfig)
                else config_from_mapping(IntegralConfig, params, source=f"{stage}.{INTEGRAL}")
            )
            old = self._integral.pop(stage, None)
            if cfg.enabled:
                self._integral[stage] = IntegralPath(cfg, self.cfg.control_period)
            if old is not None and self._bumpless(stage):
                self._retuned_paths.setdefault(stage, old)
            return
        core = self._build(stage, type_name, params)
        e, e_dot = self._errors.get(stage, (0.0, 0.0))
        core.prime(e, e_dot)
        if type_name == self.active_type and self._bumpless(stage):
            self._retuned.setdefault(stage, self._cores[stage][type_name])
        self._cores[stage][type_name] = core

    def _bumpless(self, stage: str) -> bool:
        """Whether a retune of the law that flies goes through the transfer: the stage has run
        and the blend is on."""
        return stage in self._errors and self.cfg.swap_blend_time > 0.0

    def limit(self, stage: str, type_name: str) -> float:
        """Output limit [rad] of one core (the pitch limit for ``cascade_depth``)."""
        return self._cores[stage][type_name].config.fin_limit

    def _stage(self, stage: str, e: float) -> float:
        e_prev = self._errors.get(stage, (e, 0.0))[0]
        self._errors[stage] = (e, (e - e_prev) / self.cfg.control_period)
        active, outgoing = self.cfg.controller_type, self._outgoing
        u = {}
        for type_name, core in self._cores[stage].items():
            if type_name in (active, outgoing) or self.cfg.swap_init == "shadow":
                u[type_name] = core.step(e)
        transfer, limit = self._transfer[stage], self.limit(stage, active)
        retuned = self._retuned.pop(stage, None)
        path, old_path = self._integral.get(stage), self._retuned_paths.pop(stage, None)
        pushing = self._pushing.get(stage, 0)
        if old_path is not None and path is None:  # switched off: its value decays in the blend
            transfer.offset += old_path.term(e, pushing)
        core = self._cores[stage][active]
        if outgoing is not None:
            out_limit = self.limit(stage, outgoing)
            out = transfer.start(u[outgoing], out_limit, u[active], core, limit)
        elif retuned is not None:  # a retune of the law that flies: from its old command
            out_limit = retuned.config.fin_limit
            out = transfer.start(retuned.step(e), out_limit, u[active], core, limit)
        else:
            out = transfer.apply(u[active], limit)
        if path is None:
            return out
        if old_path is not None:  # retuned: continue from the old path's value
            path.term(e, pushing)
            path.continue_from(old_path.term(e, pushing))
            total = out + path.value
        else:
            total = out + path.term(e, pushing)
        self._pushing[stage] = 1 if total > limit else (-1 if total < -limit else 0)
        return min(max(total, -limit), limit)

    def step(
        self,
        meas: Measurement,
        depth_ref: float,
        yaw_ref: float,
        *,
        depth_rate: float = 0.0,
        yaw_rate: float = 0.0,
    ) -> float:
        """One control period: the fin angle [rad] in the plant convention.

        ``depth_rate`` [m/s] and ``yaw_rate`` [rad/s] are the references' rates (guidance's
        feed-forward rates; used by ``feedforward`` and, the yaw rate, by ``yaw_rate_damping``;
        NaN: 0 for the damping). A non-finite measurement or reference holds the previous
        output (counted in ``held``), and so does a non-finite body rate when the axis damps
        with it.
        """
        rate = self._rate_error(meas, yaw_rate) if self.damping > 0.0 else 0.0
        if not (meas.finite() and math.isfinite(depth_ref) and math.isfinite(yaw_ref)) or (
            not math.isfinite(rate)
        ):
            self.held += 1
            return self.output
        if math.isfinite(meas.u):
            self.speed = meas.u
        self._step(meas, depth_ref, yaw_ref, depth_rate, yaw_rate)
        if rate:
            limit = self.limit(self.stages[-1], self.active_type)
            self.output = min(max(self.output + self.damping * rate, -limit), limit)
        self._outgoing = None  # a swap's transfer has started
        return self.output

    def _rate_error(self, meas: Measurement, yaw_rate: float) -> float:
        """The damped Euler rate minus its reference [rad/s] (module docstring; NaN: a rate or
        angle is unknown)."""
        sph, cph = math.sin(meas.phi), math.cos(meas.phi)
        if self.axis == "depth":
            return meas.q * cph - meas.r * sph
        r_ref = yaw_rate if math.isfinite(yaw_rate) else 0.0
        return (meas.q * sph + meas.r * cph) / math.cos(meas.theta) - r_ref

    def _step(
        self, meas: Measurement, depth_ref: float, yaw_ref: float, z_dot: float, r_ref: float
    ) -> None:
        ff = self.cfg.feedforward
        yaw_f, depth_f, pitch_f = self._filters
        if self.axis == "heading":
            e_psi = yaw_f.step(heading_error(yaw_ref, meas.psi))
            self.output = RUDDER_SIGN * self._stage("heading", e_psi)
            if ff and math.isfinite(r_ref):
                limit = self.limit("heading", self.active_type)
                rudder = self.output + self.cfg.yaw_rate_ff_gain * r_ref
                self.output = min(max(rudder, -limit), limit)
        elif self.stages == ("depth",):
            e_z = depth_f.step(depth_error(depth_ref, meas.z))
            self.output = STERN_SIGN_DIRECT * self._stage("depth", e_z)
        else:
            e_z = depth_f.step(depth_error(depth_ref, meas.z))
            theta_cmd = PITCH_CMD_SIGN * self._stage("cascade_depth", e_z)
            if ff:
                lim = self.cfg.pitch_limit
                speed = self.cfg.feedforward_speed or meas.u  # through the water, or u
                theta_cmd += pitch_feedforward(z_dot, speed, lim)
                theta_cmd = min(max(theta_cmd, -lim), lim)
            self.pitch_command = theta_cmd
            e_theta = pitch_f.step(pitch_error(theta_cmd, meas.theta))
            self.output = STERN_SIGN_CASCADE * self._stage("cascade_pitch", e_theta)
