"""Sensors that lie: noise, constant bias, quantization and latency on the measured state (pure).

The simulator's state is the truth. A :class:`SensorModel` turns the true 12-state of each tick
(``x, y, z, phi, theta, psi, u, v, w, p, q, r``: NED position [m], ZYX Euler angles of the FSD
body in NED [rad], FSD body velocities [m/s] and rates [rad/s], see :mod:`auv_sim_node.dynamics`
and :mod:`auv_contract.frames`) into what the vehicle's sensors report, per component:

1. ``measured = true + bias + sigma * n`` with ``n`` a standard normal draw;
2. rounded to the nearest multiple of the group's quantization step (ties to even), if any;
3. delayed by ``latency_ticks`` ticks (all components alike: one odometry message).

Groups (the fields of :class:`SensorConfig`): position (north x, east y), depth (z, positive
down), roll, pitch, yaw, body velocity (u, v, w), body rates (p, q, r); one noise standard
deviation and one quantization step per group, biases per component.

Yaw wrap: the true yaw is unwrapped (the spiral turns many times). A heading sensor reports a
wrapped heading: the bias and noise are added to the true heading wrapped to [-pi, pi), the result
is quantized on the heading's grid and wrapped again, and the measured yaw is returned on the
true yaw's branch (``true + wrap(measured - wrapped true)``): it never jumps by 2 pi against the
truth, and a consumer that reads it through a quaternion (every node, the plain loop) gets the
compass heading. Roll and pitch are used as they are (a pitch beyond +-pi/2 would flip the
Euler angles of the odometry quaternion; the vehicle never gets there).

Latency: the measurement published at tick ``n`` is the one taken at tick ``n - k``; it keeps the
stamp of tick ``n`` (the lockstep handshake answers stamps: the consumer cannot tell the age,
as with a real sensor whose transport delay is unknown). During the first ``k`` ticks there is no
measurement that old yet: the first measurement (tick 0's) is published, i.e. the sensor holds
its first reading until the delay line is full.

Randomness: each component has its own generator, ``numpy.random.Generator(PCG64)`` seeded from
``SeedSequence(seed).spawn(12)[i]`` (component ``i`` in state order), drawing one standard normal
per tick while its group's noise is on. So a run is deterministic for a seed, and a component's
noise sequence does not depend on which other components are noisy. A zero config (every field at
its default) is the identity bit for bit: :meth:`SensorModel.measure` returns the state object it
was given and draws nothing.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from auv_contract.errors import ConfigError
from auv_contract.paramspec import check_ranges, config_from_mapping, fields_of, param
from auv_contract.yamlfile import read_yaml
from auv_sim_node.dynamics import STATE_NAMES

SENSOR_PREFIX = "sensors."
"""Prefix of the simulator node's sensor parameters (``sensors.depth_noise`` ...)."""

YAW = STATE_NAMES.index("psi")

_T = " (any sensor option on: the true state is also published, on odom/truth and odom_ned/truth)"
"""Said in every option's description: the truth topics cost a publish per tick, so only then."""


def _option(
    default: Any, what: str, unit: str, lo: float, hi: float, length: int | None = None
) -> Any:
    """A read-only sensor option whose description says when the truth is published."""
    return param(default, what + _T, unit=unit, lo=lo, hi=hi, length=length, read_only=True)


def _noise(what: str, unit: str, hi: float) -> Any:
    return _option(0.0, f"Standard deviation of the {what} noise; 0 = off", unit, 0.0, hi)


def _bias(what: str, unit: str, hi: float, length: int | None = None) -> Any:
    default = 0.0 if length is None else (0.0,) * length
    return _option(default, f"Constant bias of the {what}", unit, -hi, hi, length)


def _step(what: str, unit: str, hi: float) -> Any:
    return _option(0.0, f"Quantization step of the {what}; 0 = off", unit, 0.0, hi)


@dataclass(frozen=True, kw_only=True)
class SensorConfig:
    """What the odometry sensors get wrong (module docstring); every default is 'exact'.

    All fields are read-only parameters of the simulator node (prefix ``sensors.``): a change in
    mid-run would break the seeded sequence and the delay line.
    """

    position_noise: float = _noise("north and east position (x, y)", "m", 1000.0)
    depth_noise: float = _noise("depth (NED z)", "m", 100.0)
    roll_noise: float = _noise("roll", "rad", 1.0)
    pitch_noise: float = _noise("pitch", "rad", 1.0)
    yaw_noise: float = _noise("heading (NED yaw, added to the wrapped heading)", "rad", 1.0)
    velocity_noise: float = _noise("body velocity (each of u, v, w)", "m/s", 10.0)
    rate_noise: float = _noise("body rate (each of p, q, r)", "rad/s", 10.0)
    position_bias: tuple[float, float] = _bias("position (north x, east y)", "m", 1e4, 2)
    depth_bias: float = _bias("depth (positive: reads deeper)", "m", 100.0)
    roll_bias: float = _bias("roll", "rad", 1.0)
    pitch_bias: float = _bias("pitch", "rad", 1.0)
    yaw_bias: float = _bias("heading", "rad", math.pi)
    velocity_bias: tuple[float, float, float] = _bias("body velocity (u, v, w)", "m/s", 10.0, 3)
    rate_bias: tuple[float, float, float] = _bias("body rates (p, q, r)", "rad/s", 10.0, 3)
    position_step: float = _step("position (x, y)", "m", 1000.0)
    depth_step: float = _step("depth", "m", 100.0)
    attitude_step: float = _step(
        "roll, pitch and heading (heading on its wrapped grid)", "rad", 1.0
    )
    velocity_step: float = _step("body velocity", "m/s", 10.0)
    rate_step: float = _step("body rates", "rad/s", 10.0)
    latency_ticks: int = _option(
        0,
        "Latency of the measured odometry in ticks: tick n publishes the measurement of tick "
        "n - k (with tick n's stamp); the first k ticks repeat tick 0's measurement; 0 = off",
        "",
        0,
        10000,
    )
    seed: int = param(
        0, "Seed of the sensor noise (one generator per state component)", lo=0, hi=2**31 - 1,
        read_only=True,
    )  # fmt: skip

    def __post_init__(self) -> None:
        check_ranges(self)

    def per_component(self) -> tuple[tuple[float, float, float], ...]:
        """``(noise std, bias, quantization step)`` of each state component, in state order."""
        px, py = self.position_bias
        bu, bv, bw = self.velocity_bias
        bp, bq, br = self.rate_bias
        pos, vel, rate = self.position_noise, self.velocity_noise, self.rate_noise
        att = self.attitude_step
        return (
            (pos, px, self.position_step),
            (pos, py, self.position_step),
            (self.depth_noise, self.depth_bias, self.depth_step),
            (self.roll_noise, self.roll_bias, att),
            (self.pitch_noise, self.pitch_bias, att),
            (self.yaw_noise, self.yaw_bias, att),
            (vel, bu, self.velocity_step),
            (vel, bv, self.velocity_step),
            (vel, bw, self.velocity_step),
            (rate, bp, self.rate_step),
            (rate, bq, self.rate_step),
            (rate, br, self.rate_step),
        )

    @property
    def enabled(self) -> bool:
        """Whether any option is on (the measured state can differ from the truth)."""
        return self.latency_ticks > 0 or any(any(c) for c in self.per_component())

    def changes(self) -> dict[str, Any]:
        """The options that differ from their defaults, and the seed if any is on (for labels
        and logs)."""
        out = {
            info.name: getattr(self, info.name)
            for info in fields_of(self)
            if info.name != "seed" and getattr(self, info.name) != info.default
        }
        return {**out, "seed": self.seed} if out else out


def _wrap(angle: float) -> float:
    """``angle`` wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _generator(seed: np.random.SeedSequence) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(seed))


def _quantize(value: float, step: float) -> float:
    if not math.isfinite(value):
        return value
    return step * round(value / step)


@dataclass
class _Channel:
    index: int
    std: float
    bias: float
    step: float
    rng: np.random.Generator | None


class SensorModel:
    """The measured state, tick by tick (module docstring).

    Args:
        cfg: The sensor options; ``SensorConfig()`` (all off) makes :meth:`measure` the identity.
    """

    def __init__(self, cfg: SensorConfig | None = None) -> None:
        self.cfg = cfg if cfg is not None else SensorConfig()
        self.reset()

    @property
    def enabled(self) -> bool:
        """Whether the measurement can differ from the truth (``cfg.enabled``)."""
        return self._enabled

    def reset(self) -> None:
        """Back to the first tick: fresh generators from the seed, empty delay line."""
        cfg = self.cfg
        self._enabled = cfg.enabled
        seeds = np.random.SeedSequence(cfg.seed).spawn(len(STATE_NAMES))
        self._channels = [
            _Channel(i, std, bias, step, _generator(seeds[i]) if std else None)
            for i, (std, bias, step) in enumerate(cfg.per_component())
            if std or bias or step
        ]
        self._line: deque[tuple[float, ...]] = deque(maxlen=cfg.latency_ticks + 1)
        self.ticks = 0
        """Measurements taken since the last reset."""

    def corrupt(self, state: Sequence[float]) -> tuple[float, ...]:
        """Noise, bias and quantization of one tick's state, without the delay (draws noise)."""
        out = list(state)
        for ch in self._channels:
            true = float(state[ch.index])
            heading = ch.index == YAW and math.isfinite(true)
            base = _wrap(true) if heading else true
            value = base + ch.bias
            if ch.rng is not None:
                value += ch.std * float(ch.rng.standard_normal())
            if ch.step:
                value = _quantize(value, ch.step)
            if heading:  # wrapped, then back on the true yaw's branch
                value = true + _wrap(_wrap(value) - base)
            out[ch.index] = value
        return tuple(out)

    def measure(self, state: Sequence[float]) -> Sequence[float]:
        """The measured state published at this tick; call it exactly once per tick.

        Returns ``state`` itself when the config is all off.
        """
        if not self._enabled:
            return state
        self.ticks += 1
        self._line.append(self.corrupt(state) if self._channels else tuple(state))
        return self._line[0]


def sensor_config_from(values: Mapping[str, Any], *, source: str = "") -> SensorConfig:
    """The :class:`SensorConfig` in a node's parameters: ``sensors.<field>`` keys (flat, as
    ``-p`` and overrides give them) and/or a nested ``sensors:`` mapping (a YAML parameter file);
    other keys are ignored.

    Raises:
        ConfigError: An unknown ``sensors.`` field or an invalid value.
    """
    picked: dict[str, Any] = {}
    nested = values.get(SENSOR_PREFIX[:-1])
    if isinstance(nested, Mapping):
        picked.update(nested)
    for key, value in values.items():
        if key.startswith(SENSOR_PREFIX):
            picked[key[len(SENSOR_PREFIX) :]] = value
    return config_from_mapping(SensorConfig, picked, source=source)


def _ros_parameters(doc: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if isinstance(doc, Mapping):
        for key, value in doc.items():
            if key == "ros__parameters" and isinstance(value, Mapping):
                out.update(value)
            else:
                out.update(_ros_parameters(value))
    return out


def sensor_config_from_files(
    files: Iterable[str | Path], values: Mapping[str, Any] | None = None
) -> SensorConfig:
    """:func:`sensor_config_from` of ROS parameter files (every ``ros__parameters`` section,
    later files win) and then ``values`` (inline parameters, overrides) on top.

    Raises:
        ConfigError: A file cannot be read or holds an invalid sensor option.
    """
    files = tuple(files)
    merged: dict[str, Any] = {}
    for path in files:
        params = _ros_parameters(read_yaml(path))
        nested = params.pop(SENSOR_PREFIX[:-1], None)
        if isinstance(nested, Mapping):
            params.update({SENSOR_PREFIX + k: v for k, v in nested.items()})
        merged.update(params)
    merged.update(values or {})
    try:
        return sensor_config_from(merged)
    except ConfigError as err:
        names = ", ".join(str(f) for f in files)
        raise ConfigError(f"{names or 'parameters'}: {err}") from err
