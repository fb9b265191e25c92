"""No unsafe gains at runtime: the check a controller node runs before a retune or swap (pure).

A runtime change of the active law (``<stage>.<type>.<field>`` of the active type, an integral
path ``<stage>.integral.*``, or ``controller_type``) is refused with a reason when the axis it
would leave is uncontrolled or unstable in the small-signal sense:

1. **near-zero gains**: a stage whose model (the registry's, :mod:`auv_control_node.linear`, plus
   its integral path) never reaches :data:`NEAR_ZERO` rad of output per unit of error at any
   frequency from 1e-3 rad/s to Nyquist (kp = ki = kd = 0, r = 0 ...): the axis would not be
   controlled;
2. **unstable**: the closed loop of the axis (heading: yaw error -> rudder; depth: direct or
   cascade) on the plant at the current operating point, with the axis's measurement filters
   (:mod:`auv_control_node.measurement_filter`) and its gyro rate damping
   (:class:`~auv_control_node.axis.AxisConfig` ``yaw_rate_damping``, ``pitch_rate_damping``),
   has a pole on or outside the unit circle;
3. **below the stability margin**: the modulus margin min |1 + L|, the loop broken at the fin,
   is below :data:`MIN_MODULUS_MARGIN` = 0.1 (the Nyquist curve passes closer than that to -1:
   a 10 % change of the fins' effectiveness makes it unstable).

The plant is ``auv_control_node/data/plant_linear.yaml`` (written from the model by
``python -m tuner.plant_model``; this package does not import the simulator): the linearised
REMUS-100 at straight-and-level trims from 0.5 to 2 m/s; the operating point is the trim nearest
to the forward speed of the last measurement (the 1.5436 m/s cruise before any). The planes are
the decoupled longitudinal (w, q, z, theta; stern plane) and lateral (v, r, psi, p, phi; rudder)
blocks, held over the control period (zero-order hold); the signs are
:mod:`auv_control_node.tracking`'s. The fuzzy laws enter with their slope at zero error, so
the check is about small errors: it refuses what cannot work, it does not prove what can.

Expert override: with the axis's ``unsafe_gains`` true (a runtime parameter) a change that would
be refused is applied, and the node logs a warning with the reason. Changes to inactive types
are not checked (they do not fly; a swap to them is).
"""

from __future__ import annotations

import functools
import importlib.resources
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from auv_contract.errors import ConfigError
from auv_contract.paramspec import as_dict, config_from_mapping
from auv_contract.yamlfile import parse_yaml
from auv_control_node.aids import IntegralConfig
from auv_control_node.axis import INTEGRAL, STAGES, AxisConfig, AxisController
from auv_control_node.closed_loop import (
    cascade_loop,
    frequency_grid,
    modulus_margin,
    response,
    single_loop,
    stability_measure,
    zoh,
)
from auv_control_node.linear import StateSpace, controller_ss, oustaloup_ss
from auv_control_node.measurement_filter import filter_gain, lowpass_ss
from auv_control_node.registry import CONTROLLER_TYPES, make_config
from auv_control_node.tracking import (
    PITCH_CMD_SIGN,
    RUDDER_SIGN,
    STERN_SIGN_CASCADE,
    STERN_SIGN_DIRECT,
)

NEAR_ZERO = 1e-3
"""A stage whose largest small-signal gain over the band is below this does not control [rad of
output per rad or m of error]."""
MIN_MODULUS_MARGIN = 0.1
"""The stated stability margin: min |1 + L| at the fin must reach this [-], i.e. the loop stays
stable for fin effectiveness x [0.91, 1.11] and any phase error up to 5.7 deg. At the cruise
every shipped working and aided set has 0.58 or more and every equal-terms tuned best 0.11 or
more (``tests/control/test_safety.py``); the paper's Table 3 depth laws are unstable."""
NOMINAL_SPEED = 1.5436
"""The operating point before any measurement: the 1500 rpm cruise [m/s]."""
GRID_POINTS = 400
"""Frequencies of the margin's grid (log-spaced from 1e-3 rad/s to Nyquist)."""
OVERRIDE = "unsafe_gains"
"""The axis parameter that lets an expert apply a refused change (logged)."""
_Z, _THETA = np.array([[0.0, 0.0, 1.0, 0.0]]), np.array([[0.0, 0.0, 0.0, 1.0]])
"""Output rows of the depth and the pitch in the longitudinal state (w, q, z, theta)."""
_PSI = np.array([[0.0, 0.0, 1.0, 0.0, 0.0]])
"""Output row of the yaw in the lateral state (v, r, psi, p, phi)."""


class SafetyError(ConfigError):
    """The plant data file is missing or malformed."""


@dataclass(frozen=True)
class PlantPoint:
    """One operating point of the plant file: the trim speed and the two planes."""

    speed: float
    """Trim surge speed [m/s]."""
    a_lon: np.ndarray
    b_lon: np.ndarray
    a_lat: np.ndarray
    b_lat: np.ndarray


def _matrix(value: Any, shape: tuple[int, int], where: str) -> np.ndarray:
    m = np.array(value, dtype=float)
    if m.shape != shape or not np.all(np.isfinite(m)):
        raise SafetyError(f"{where}: expected a finite {shape[0]} x {shape[1]} matrix")
    return m


@functools.cache
def load_plant(path: str | None = None) -> tuple[PlantPoint, ...]:
    """The operating points of the plant file (default: the packaged one), by speed.

    Raises:
        SafetyError: the file is missing or malformed (naming the file and the key).
    """
    ref = Path(path) if path else importlib.resources.files("auv_control_node") / "data" / (
        "plant_linear.yaml")  # fmt: skip
    where = str(path or "auv_control_node/data/plant_linear.yaml")
    try:
        doc = parse_yaml(ref.read_text(encoding="utf-8"), where=where)
    except OSError as err:
        raise SafetyError(f"{where}: cannot read ({err})") from err
    points = doc.get("points") if isinstance(doc, Mapping) else None
    if not isinstance(points, list) or not points:
        raise SafetyError(f"{where}: expected a list of operating 'points'")
    out = []
    for i, p in enumerate(points):
        here = f"{where}: points[{i}]"
        try:
            out.append(PlantPoint(
                float(p["speed"]),
                _matrix(p["longitudinal"]["a"], (4, 4), f"{here}.longitudinal.a"),
                _matrix(p["longitudinal"]["b"], (4, 1), f"{here}.longitudinal.b"),
                _matrix(p["lateral"]["a"], (5, 5), f"{here}.lateral.a"),
                _matrix(p["lateral"]["b"], (5, 1), f"{here}.lateral.b"),
            ))  # fmt: skip
        except (KeyError, TypeError, ValueError) as err:
            raise SafetyError(f"{here}: malformed ({err!r})") from err
    return tuple(sorted(out, key=lambda p: p.speed))


def operating_point(speed: float) -> PlantPoint:
    """The packaged plant's point nearest to ``speed`` [m/s] (NaN: the nominal cruise)."""
    points = load_plant()
    target = speed if math.isfinite(speed) else NOMINAL_SPEED
    return min(points, key=lambda p: abs(p.speed - abs(target)))


@functools.cache
def _sampled(speed: float, h: float, plane: str) -> tuple[np.ndarray, np.ndarray]:
    p = operating_point(speed)
    a, b = (p.a_lon, p.b_lon) if plane == "longitudinal" else (p.a_lat, p.b_lat)
    return zoh(a, b, h)


def stage_model(
    type_name: str, config: Any, integral: IntegralConfig | None, h: float
) -> StateSpace:
    """Small-signal model of one stage: the core's (registry) plus its integral path."""
    model = controller_ss(type_name, config, h)
    if integral is not None and integral.enabled:
        path = oustaloup_ss(-integral.lam, h, n=integral.oustaloup_n, wb=integral.oustaloup_wb,
                            wh=integral.oustaloup_wh,
                            int_order=-1 if integral.integrator == "exact" else 0)  # fmt: skip
        model = model.plus(path.scaled(integral.ki))
    return model


@dataclass(frozen=True)
class LoopCheck:
    """The small-signal verdict on one axis at one operating point."""

    speed: float
    """Trim speed of the operating point used [m/s]."""
    stage_gains: dict[str, float]
    """Largest |C| over the band per stage [rad per unit of error]."""
    spectral_radius: float
    """Largest |pole| of the closed loop (stable < 1) [-]."""
    modulus_margin: float
    """min |1 + L| at the fin [-] (NaN when unstable)."""
    reason: str
    """Why the axis would be unsafe ("" if it is not)."""

    @property
    def safe(self) -> bool:
        """Nothing to refuse."""
        return not self.reason


def filter_taus(cfg: AxisConfig) -> dict[str, float]:
    """The measurement filters' time constants of an axis config [s], as :func:`check_axis`
    takes them."""
    return {"yaw": cfg.yaw_filter_tau, "depth": cfg.depth_filter_tau,
            "pitch": cfg.pitch_filter_tau}  # fmt: skip


def axis_loop(
    axis: str,
    structure: str,
    models: Mapping[str, StateSpace],
    h: float,
    speed: float,
    filter_taus: Mapping[str, float],
    rate_damping: float,
    w: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """(closed-loop matrix, return ratio at the fin over ``w``) of one axis on the sampled plant
    at the trim ``speed`` [m/s]: the stage models, each after its error's filter
    (:func:`auv_control_node.measurement_filter.lowpass_ss`), and the gyro rate damping on the
    Euler rate (the plant's own kinematic row of psi or theta), as :func:`check_axis` takes them.
    The closed-loop state is [plant, then each stage's filter and controller states]
    (:mod:`auv_control_node.closed_loop`)."""
    point = operating_point(speed)

    def filtered(name: str, stage: str) -> StateSpace:
        return lowpass_ss(filter_gain(float(filter_taus.get(name, 0.0)), h), h).then(models[stage])

    k = float(rate_damping)
    if axis == "heading":
        (a, b), rate = _sampled(point.speed, h, "lateral"), point.a_lat[2:3]
        ctrl = filtered("yaw", "heading")
        acl = single_loop(a + k * b @ rate, b, _PSI, ctrl, RUDDER_SIGN)
        loop = RUDDER_SIGN * ctrl.response(w) * response(a, b, _PSI, h, w)
    else:
        (a, b), rate = _sampled(point.speed, h, "longitudinal"), point.a_lon[3:4]
        if structure == "direct":
            ctrl = filtered("depth", "depth")
            acl = single_loop(a + k * b @ rate, b, _Z, ctrl, STERN_SIGN_DIRECT)
            loop = STERN_SIGN_DIRECT * ctrl.response(w) * response(a, b, _Z, h, w)
        else:
            outer, inner = filtered("depth", "cascade_depth"), filtered("pitch", "cascade_pitch")
            acl = cascade_loop(a + k * b @ rate, b, _Z, _THETA, outer, inner)
            pz, pt = response(a, b, _Z, h, w), response(a, b, _THETA, h, w)
            loop = (
                STERN_SIGN_CASCADE
                * inner.response(w)
                * (PITCH_CMD_SIGN * outer.response(w) * pz + pt)
            )
    if k:  # fin = law - L_law fin + k rate: the return ratio loses k times the rate's response
        loop = loop - k * response(a, b, rate, h, w)
    return acl, loop


def check_axis(
    axis: str,
    structure: str,
    stages: Mapping[str, tuple[str, Any, IntegralConfig | None]],
    h: float,
    speed: float = math.nan,
    filter_taus: Mapping[str, float] | None = None,
    rate_damping: float = 0.0,
) -> LoopCheck:
    """Check one axis: ``stages`` maps each stage of the axis to ``(type, config, integral)``.

    Args:
        axis: ``heading`` or ``depth``.
        structure: ``direct`` or ``cascade`` (depth).
        stages: The laws that would fly.
        h: Control period [s].
        speed: Forward speed of the operating point [m/s] (NaN: the nominal cruise).
        filter_taus: The error filters' time constants [s] (``yaw``, ``depth``, ``pitch``;
            missing or 0: unfiltered), each in series before its stage.
        rate_damping: The axis's gyro rate damping [rad/(rad/s)]: the fin gets
            ``rate_damping`` times the Euler rate (psi_dot, or theta_dot for the depth axis) on
            top of the law, unfiltered; the loop broken at the fin includes it.
    """
    taus = filter_taus or {}
    point = operating_point(speed)
    w = frequency_grid(h, GRID_POINTS)
    models = {s: stage_model(t, cfg, integ, h) for s, (t, cfg, integ) in stages.items()}
    gains = {s: float(np.max(np.abs(m.response(w)))) for s, m in models.items()}
    weak = [s for s, g in gains.items() if not g >= NEAR_ZERO]
    if weak:
        desc = ", ".join(f"{s} (largest gain {gains[s]:.2g})" for s in weak)
        reason = (f"near-zero gains in {desc}, below {NEAR_ZERO:g} rad per unit of error at "
                  f"every frequency: the {axis} axis would be uncontrolled")  # fmt: skip
        return LoopCheck(point.speed, gains, math.nan, math.nan, reason)

    acl, loop = axis_loop(axis, structure, models, h, point.speed, taus, rate_damping, w)
    radius = stability_measure(acl, h)
    if not radius < 1.0:
        reason = (f"the {axis} closed loop would be unstable at {point.speed:g} m/s: a pole at "
                  f"|z| = {radius:.6g} >= 1")  # fmt: skip
        return LoopCheck(point.speed, gains, radius, math.nan, reason)
    margin = modulus_margin(loop)
    reason = ""
    if margin < MIN_MODULUS_MARGIN:
        reason = (f"the {axis} loop's modulus margin at {point.speed:g} m/s would be "
                  f"{margin:.3g}, below the stated {MIN_MODULUS_MARGIN:g} (min |1 + L| at the "
                  "fin)")  # fmt: skip
    return LoopCheck(point.speed, gains, radius, margin, reason)


def check_law(law: AxisController) -> LoopCheck:
    """:func:`check_axis` of the law as it flies now: its active type's stages, integral paths
    and measurement filters, at the operating point of its last measured speed."""
    active = law.active_type
    stages = {s: (active, law.config_of(s, active), law.integral_config(s)) for s in law.stages}
    structure = law.cfg.structure if law.axis == "depth" else "direct"
    return check_axis(law.axis, structure, stages, law.cfg.control_period, law.speed,
                      filter_taus(law.cfg), law.damping)  # fmt: skip


def refusal_grade(check: LoopCheck) -> float:
    """How far a refused axis is from acceptable, in [0, 1] (0: safe): the margin's shortfall
    (0-0.5), an unstable pole (0.5-1, by its excess over the unit circle), near-zero gains (1).
    A search that treats refused sets as infeasible moves down this grade towards acceptance."""
    if check.safe:
        return 0.0
    if not math.isfinite(check.spectral_radius):
        return 1.0
    if check.spectral_radius >= 1.0:
        return 0.5 + 0.5 * min(1.0, check.spectral_radius - 1.0)
    return 0.5 * max(0.0, 1.0 - check.modulus_margin / MIN_MODULUS_MARGIN)


@dataclass(frozen=True)
class Verdict:
    """The answer to one set of parameter changes."""

    accepted: bool
    reason: str = ""
    """Why it is refused, or why it would have been (override)."""
    overridden: bool = False
    """Refused by the check but applied: the expert override is on (log it)."""
    check: LoopCheck | None = None
    """The loop check, when the changes touch the law that flies."""


def _candidate(
    law: AxisController, changes: Mapping[str, Any], values: Mapping[str, Any]
) -> tuple[str, dict, bool] | None:
    """(active type, {stage: (type, config, integral)}, touched) after ``changes`` over the
    parameter ``values`` (the law's configs where a value is not given); ``None`` when a value is
    not valid (the parameter's own check refuses it)."""
    active = changes.get("controller_type", law.active_type)
    if active not in CONTROLLER_TYPES:
        return None
    touched = active != law.active_type
    merged = {**values, **changes}
    stages = {}
    for stage in law.stages:
        cfg, integ = law.config_of(stage, active), law.integral_config(stage)
        ours = _fields(merged, f"{stage}.{active}.")
        mine = _fields(merged, f"{stage}.{INTEGRAL}.")
        try:
            if ours:
                cfg = make_config(active, {**as_dict(cfg), **ours})
            if mine:
                base = as_dict(integ) if integ is not None else {}
                integ = config_from_mapping(IntegralConfig, {**base, **mine})
                integ = integ if integ.enabled else None
        except (ConfigError, TypeError, ValueError):
            return None
        touched = touched or any(k.startswith((f"{stage}.{active}.", f"{stage}.{INTEGRAL}."))
                                 for k in changes)  # fmt: skip
        stages[stage] = (active, cfg, integ)
    return active, stages, touched


def _fields(changes: Mapping[str, Any], prefix: str) -> dict[str, Any]:
    return {k[len(prefix) :]: v for k, v in changes.items() if k.startswith(prefix)}


def review(
    law: AxisController, changes: Mapping[str, Any], values: Mapping[str, Any] | None = None
) -> Verdict:
    """Whether ``changes`` (parameter name -> new value, as one set) may apply to ``law``.

    ``values``: the node's parameter values before the set (a value set but not applied yet,
    at the next tick, counts; default: the law's configs). Only changes that touch the law that
    flies (its active type's stages, its integral paths, a swap) are checked, at the operating
    point of the last measured speed. With ``unsafe_gains`` on (in ``changes`` or already) a
    refusal becomes an accepted, overridden verdict.
    """
    found = _candidate(law, changes, values or {})
    if found is None:
        return Verdict(True)
    active, stages, touched = found
    if not touched:
        return Verdict(True)
    structure = law.cfg.structure if law.axis == "depth" else "direct"
    if tuple(stages) != STAGES[(law.axis, structure)]:
        return Verdict(True)
    try:
        check = check_axis(law.axis, structure, stages, law.cfg.control_period, law.speed,
                           filter_taus(law.cfg), law.damping)  # fmt: skip
    except ValueError as err:  # no small-signal model of the configuration
        check = LoopCheck(math.nan, {}, math.nan, math.nan,
                          f"no small-signal model to check it against ({err})")  # fmt: skip
    if check.safe:
        return Verdict(True, check=check)
    reason = f"{active} on the {law.axis} axis refused: {check.reason}"
    if bool(changes.get(OVERRIDE, (values or {}).get(OVERRIDE, law.cfg.unsafe_gains))):
        return Verdict(True, reason, overridden=True, check=check)
    return Verdict(
        False, reason + f"; set {OVERRIDE} true to apply it anyway (logged)", check=check
    )
