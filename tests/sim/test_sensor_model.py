"""SensorConfig and SensorModel: identity when off, seeding, noise statistics, bias,
quantization, latency in ticks, yaw wrap; and the plain loop with sensors."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_contract.errors import ConfigError
from auv_contract.paramspec import fields_of
from auv_sim_node.dynamics import STATE_INDEX
from auv_sim_node.sensors import (
    SENSOR_PREFIX,
    SensorConfig,
    SensorModel,
    sensor_config_from,
    sensor_config_from_files,
)

I = STATE_INDEX  # noqa: E741
STATE = (12.0, -3.0, 25.0, 0.01, -0.07, 7.5 * math.pi, 1.53, 0.02, -0.01, 0.001, -0.002, 0.04)
"""A true state in mid-spiral (yaw unwrapped: 3.75 turns)."""


def _series(cfg: SensorConfig, n: int, state: tuple[float, ...] = STATE) -> np.ndarray:
    model = SensorModel(cfg)
    return np.array([model.measure(state) for _ in range(n)])


# ---- config ---------------------------------------------------------------------------------
def test_every_field_is_documented_with_a_range_and_read_only():
    for info in fields_of(SensorConfig):
        assert info.description and info.read_only, info.name
        if info.kind in (float, int, tuple):
            assert info.lo is not None and info.hi is not None, info.name
    units = {i.name: i.unit for i in fields_of(SensorConfig)}
    assert units["depth_noise"] == units["position_bias"] == "m"
    assert units["yaw_noise"] == units["attitude_step"] == "rad"
    assert units["rate_noise"] == "rad/s" and units["velocity_bias"] == "m/s"


def test_defaults_are_off_and_invalid_values_are_refused():
    assert not SensorConfig().enabled and SensorConfig().changes() == {}
    assert not SensorConfig(seed=7).enabled  # the seed alone changes nothing
    assert SensorConfig(latency_ticks=1).enabled and SensorConfig(depth_step=0.1).enabled
    assert SensorConfig(rate_bias=(0.0, 0.0, 1e-3)).enabled
    with pytest.raises(ConfigError, match="depth_noise"):
        SensorConfig(depth_noise=-0.1)
    with pytest.raises(ConfigError, match="latency_ticks"):
        SensorConfig(latency_ticks=1.5)
    with pytest.raises(ConfigError, match="velocity_bias"):
        SensorConfig(velocity_bias=(0.1, 0.2))


def test_config_from_parameters_flat_nested_and_files(tmp_path):
    flat = {f"{SENSOR_PREFIX}depth_noise": 0.03, "time_mode": "lockstep", "sensors.seed": 4}
    assert sensor_config_from(flat) == SensorConfig(depth_noise=0.03, seed=4)
    nested = {"sensors": {"yaw_noise": 0.01, "latency_ticks": 2}, "end_time": 60.0}
    assert sensor_config_from(nested) == SensorConfig(yaw_noise=0.01, latency_ticks=2)
    with pytest.raises(ConfigError, match="depht_noise"):
        sensor_config_from({"sensors.depht_noise": 0.1})
    f = tmp_path / "sim.yaml"
    f.write_text("/**:\n  ros__parameters:\n    end_time: 9.0\n    sensors:\n"
                 "      depth_noise: 0.05\n      seed: 3\n")  # fmt: skip
    cfg = sensor_config_from_files([f], {"sensors.seed": 8})
    assert cfg == SensorConfig(depth_noise=0.05, seed=8)
    assert sensor_config_from_files([]) == SensorConfig()


# ---- identity -------------------------------------------------------------------------------
def test_zero_config_is_the_identity_and_draws_nothing():
    model = SensorModel()
    for _ in range(3):
        assert model.measure(STATE) is STATE
    assert model.ticks == 0
    assert SensorModel(SensorConfig(seed=99)).measure(STATE) is STATE


def test_only_the_configured_components_change():
    out = _series(SensorConfig(depth_noise=0.1, seed=1), 50)
    others = [i for i in range(12) if i != I["z"]]
    assert np.array_equal(out[:, others], np.tile(np.array(STATE)[others], (50, 1)))
    assert np.all(out[:, I["z"]] != STATE[I["z"]])


# ---- seeding --------------------------------------------------------------------------------
def test_same_seed_same_sequence_different_seed_different():
    cfg = SensorConfig(depth_noise=0.03, yaw_noise=0.01, rate_noise=0.001, seed=5)
    a, b = _series(cfg, 200), _series(cfg, 200)
    assert np.array_equal(a, b)
    c = _series(dataclasses.replace(cfg, seed=6), 200)
    assert not np.any(a[:, I["z"]] == c[:, I["z"]])
    model = SensorModel(cfg)
    first = [model.measure(STATE) for _ in range(5)]
    model.reset()
    assert [model.measure(STATE) for _ in range(5)] == first


def test_a_components_noise_does_not_depend_on_the_other_components():
    alone = _series(SensorConfig(depth_noise=0.03, seed=2), 100)
    with_more = _series(SensorConfig(depth_noise=0.03, yaw_noise=0.02, velocity_noise=0.1,
                                     seed=2), 100)  # fmt: skip
    assert np.array_equal(alone[:, I["z"]], with_more[:, I["z"]])


# ---- statistics, bias, quantization ---------------------------------------------------------
@pytest.mark.parametrize(
    ("field", "std", "components"),
    [
        ("depth_noise", 0.05, ("z",)),
        ("position_noise", 0.5, ("x", "y")),
        ("roll_noise", 0.002, ("phi",)),
        ("pitch_noise", 0.003, ("theta",)),
        ("yaw_noise", math.radians(1.0), ("psi",)),
        ("velocity_noise", 0.02, ("u", "v", "w")),
        ("rate_noise", 0.004, ("p", "q", "r")),
    ],
)
def test_noise_is_zero_mean_with_the_configured_std(field, std, components):
    n = 20000
    out = _series(SensorConfig(**{field: std}, seed=11), n)
    for name in components:
        err = out[:, I[name]] - STATE[I[name]]
        assert abs(err.std() / std - 1.0) < 0.03, name  # 3 % ~ 4 sigma of the std estimate
        assert abs(err.mean()) < 4.0 * std / math.sqrt(n), name


def test_bias_is_constant_per_component():
    cfg = SensorConfig(position_bias=(1.0, -2.0), depth_bias=0.3, roll_bias=0.01,
                       pitch_bias=-0.02, yaw_bias=0.05, velocity_bias=(0.1, 0.0, -0.1),
                       rate_bias=(0.0, 0.001, 0.002))  # fmt: skip
    out = _series(cfg, 3)
    bias = np.array([1.0, -2.0, 0.3, 0.01, -0.02, 0.05, 0.1, 0.0, -0.1, 0.0, 0.001, 0.002])
    assert np.allclose(out - np.array(STATE), bias, atol=1e-12, rtol=0)
    assert np.array_equal(out[0], out[2])


def test_quantization_rounds_to_the_step():
    cfg = SensorConfig(depth_step=0.1, position_step=1.0, velocity_step=0.05, rate_step=0.01,
                       attitude_step=math.radians(0.1))  # fmt: skip
    (out,) = _series(cfg, 1)
    assert out[I["z"]] == pytest.approx(25.0) and out[I["x"]] == 12.0 and out[I["y"]] == -3.0
    assert out[I["u"]] == pytest.approx(1.55) and out[I["v"]] == 0.0 and out[I["r"]] == 0.04
    step = math.radians(0.1)
    assert out[I["theta"]] == pytest.approx(step * round(-0.07 / step))
    for name in ("z", "u", "theta"):
        assert abs(out[I[name]] - STATE[I[name]]) <= 0.5 * 0.1 + 1e-12


def test_quantized_noise_stays_on_the_grid():
    out = _series(SensorConfig(depth_noise=0.05, depth_step=0.02, seed=3), 500)
    k = out[:, I["z"]] / 0.02
    assert np.allclose(k, np.round(k), atol=1e-9)
    assert len(np.unique(np.round(k))) > 5


# ---- yaw wrap -------------------------------------------------------------------------------
def test_yaw_stays_on_the_true_branch_across_the_wrap():
    # true heading just below +pi (wrapped): noise and bias push it across the wrap
    true = list(STATE)
    true[I["psi"]] = 5 * math.pi - 1e-3  # 2 turns + (pi - 1 mrad)
    out = _series(SensorConfig(yaw_noise=0.01, yaw_bias=0.002, seed=4), 2000, tuple(true))
    err = out[:, I["psi"]] - true[I["psi"]]
    assert np.abs(err).max() < 0.1  # never a 2 pi jump against the truth
    assert abs(err.mean() - 0.002) < 0.001 and abs(err.std() - 0.01) < 0.001


def test_yaw_is_quantized_on_the_wrapped_heading_grid():
    step = math.radians(1.0)
    true = list(STATE)
    true[I["psi"]] = 6 * math.pi + math.radians(10.3)  # three turns + 10.3 deg
    (out,) = _series(SensorConfig(attitude_step=step), 1, tuple(true))
    assert out[I["psi"]] == pytest.approx(6 * math.pi + math.radians(10.0))


# ---- latency --------------------------------------------------------------------------------
@pytest.mark.parametrize("k", [1, 2, 5])
def test_latency_publishes_the_measurement_of_k_ticks_before(k):
    states = [tuple(float(n + i) for i in range(12)) for n in range(20)]
    model = SensorModel(SensorConfig(latency_ticks=k))
    out = [model.measure(s) for s in states]
    for n in range(20):
        assert out[n] == states[max(0, n - k)]  # the first k ticks hold tick 0's measurement


def test_latency_delays_the_noisy_measurement_itself():
    states = [(0.0, 0.0, float(n), *([0.0] * 9)) for n in range(30)]
    noisy = SensorModel(SensorConfig(depth_noise=0.01, seed=9))
    late = SensorModel(SensorConfig(depth_noise=0.01, seed=9, latency_ticks=3))
    a = [noisy.measure(s) for s in states]
    b = [late.measure(s) for s in states]
    assert b[3:] == a[:-3] and b[:3] == [a[0]] * 3


# ---- the plain loop -------------------------------------------------------------------------
def test_mission_controllers_see_the_measured_state_record_keeps_the_truth():
    from auv_studies.missions import param_file
    from tuner.mission import MissionSpec, axis_setup_from_files, run_mission

    f = param_file("sifoflc_cascade")
    base = MissionSpec(heading=axis_setup_from_files(f), depth=axis_setup_from_files(f),
                       end_time=5.0)  # fmt: skip
    exact = run_mission(base)
    off = run_mission(dataclasses.replace(base, sensors=SensorConfig(seed=3)))
    assert off.measured is None and exact.measured is None
    assert np.array_equal(off.state, exact.state) and np.array_equal(off.stern, exact.stern)
    cfg = SensorConfig(depth_noise=0.03, yaw_noise=0.01, seed=1)
    noisy = run_mission(dataclasses.replace(base, sensors=cfg))
    again = run_mission(dataclasses.replace(base, sensors=cfg))
    assert np.array_equal(noisy.state, again.state)  # deterministic for a seed
    assert not np.array_equal(noisy.stern, exact.stern)  # the controllers saw the noise
    err = noisy.measured[:, I["z"]] - noisy.state[:, I["z"]]  # record = truth, measured beside it
    assert 0.02 < err.std() < 0.04
    model = SensorModel(cfg)
    assert np.array_equal(noisy.measured, np.array([model.measure(tuple(s)) for s in noisy.state]))
