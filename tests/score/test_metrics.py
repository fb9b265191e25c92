"""Response metrics on analytic signals with known answers (auv_score.metrics)."""

from __future__ import annotations

import numpy as np
import pytest

from auv_score.metrics import (
    SignalError,
    itae,
    oscillation_count,
    settling_band,
    settling_time,
    steady_value,
)

# 100 Hz over 60 s, as in the reference oracles (control_algorithms.md §5).
T = np.linspace(0.0, 60.0, 6001)


def step_like(t: np.ndarray) -> np.ndarray:
    """Damped step 1 - exp(-0.2 t) cos t (steady value 1)."""
    return 1.0 - np.exp(-0.2 * t) * np.cos(t)


def zero_mean(t: np.ndarray) -> np.ndarray:
    """Damped oscillation 0.1 exp(-0.5 t) sin 2t (steady value ~0)."""
    return 0.1 * np.exp(-0.5 * t) * np.sin(2.0 * t)


# Oracles from control_algorithms.md §5 (reference script, T_w = 10 s, 5 % band, floor 1e-6).
# Tolerances: the oracle's last printed digit.
ORACLES = [
    pytest.param(step_like, 0.999998, 1e-6, 0.05, 1e-6, 13.334, 1e-3, 4, id="step"),
    pytest.param(zero_mean, 0.0, 1e-6, 0.003482, 1e-6, 5.916, 1e-3, 3, id="zero-mean"),
]


@pytest.mark.parametrize(("f", "x_ss", "x_tol", "delta", "d_tol", "t_s", "t_tol", "vib"), ORACLES)
def test_oracles(f, x_ss, x_tol, delta, d_tol, t_s, t_tol, vib):
    x = f(T)
    assert steady_value(T, x, 10.0) == pytest.approx(x_ss, abs=x_tol)
    band = settling_band(T, x, window=10.0)
    assert band.steady == pytest.approx(x_ss, abs=x_tol)
    assert band.delta == pytest.approx(delta, abs=d_tol)
    assert band.upper - band.lower == pytest.approx(2 * band.delta)
    result = settling_time(T, x, t0=0.0, window=10.0)
    assert result.settled
    assert result.time == pytest.approx(t_s, abs=t_tol)
    assert oscillation_count(T, x) == vib


def test_half_crossings_is_half_the_crossings():
    assert oscillation_count(T, step_like(T), mode="half_crossings") == 2.0
    assert oscillation_count(T, zero_mean(T), mode="half_crossings") == 1.5


def test_itae_oracle_and_convergence():
    # integral_0^60 t exp(-t/2) dt = 4 - 124 exp(-30); trapezoid at 100 Hz gives 3.999992.
    assert itae(T, np.exp(-T / 2.0)) == pytest.approx(3.999992, abs=1e-6)
    exact = 4.0 - 124.0 * np.exp(-30.0)
    coarse = np.linspace(0.0, 60.0, 601)
    err_coarse = abs(itae(coarse, np.exp(-coarse / 2.0)) - exact)
    err_fine = abs(itae(T, np.exp(-T / 2.0)) - exact)
    assert err_fine / err_coarse == pytest.approx(0.01, rel=0.05)  # second order in the step


def test_itae_uses_absolute_error_and_t0_weight():
    e = np.exp(-T / 2.0)
    assert itae(T, -e) == itae(T, e)
    t0 = 3.3333  # between samples: the edge sample is interpolated
    shifted = np.where(t0 <= T, np.exp(-(T - t0) / 2.0), 1.0)
    assert itae(T, shifted, t0=t0) == pytest.approx(4.0, abs=1e-4)


def test_constant_signal_settles_at_once_without_oscillation():
    x = np.full_like(T, 2.5)
    band = settling_band(T, x)
    assert band.steady == pytest.approx(2.5)
    assert band.delta == pytest.approx(0.125)
    assert settling_time(T, x).time == 0.0
    assert settling_time(T, x).settled
    assert oscillation_count(T, x) == 0.0
    zero = np.zeros_like(T)
    assert settling_band(T, zero).delta == 1e-6  # the floor
    assert settling_time(T, zero).time == 0.0
    assert oscillation_count(T, zero) == 0.0


def test_signal_never_settling_is_flagged():
    x = T.copy()  # ramp: still outside the band at the end
    result = settling_time(T, x, t0=5.0)
    assert not result.settled
    assert result.time == pytest.approx(55.0)
    undamped = np.sin(T)
    assert not settling_time(T, undamped).settled  # sin(60) = -0.305 is outside the band


@pytest.mark.parametrize("f", [step_like, zero_mean])
def test_nonuniform_sampling_matches_uniform(f):
    rng = np.random.default_rng(20220519)
    steps = rng.uniform(0.002, 0.018, size=8000)  # mean 10 ms, jittered
    t = np.concatenate(([0.0], np.cumsum(steps)))
    t = t[t < 60.0]
    t = np.append(t, 60.0)
    x, xu = f(t), f(T)
    assert steady_value(t, x, 10.0) == pytest.approx(steady_value(T, xu, 10.0), abs=1e-6)
    assert settling_time(t, x).time == pytest.approx(settling_time(T, xu).time, abs=1e-3)
    assert oscillation_count(t, x) == oscillation_count(T, xu)
    e, eu = np.exp(-t / 2.0), np.exp(-T / 2.0)
    assert itae(t, e) == pytest.approx(itae(T, eu), abs=1e-4)


def test_time_shift_and_t0_between_samples():
    t0 = 3.3333
    x = step_like(np.clip(T - t0, 0.0, None))  # at rest (0) until t0, then the oracle signal
    tail = (0.0, 60.0 - t0)  # the same signal on its own grid, shifted to start at 0
    t_ref = np.linspace(*tail, 6001)
    ref = settling_time(t_ref, step_like(t_ref))
    got = settling_time(T, x, t0=t0)
    assert got.time == pytest.approx(ref.time, abs=1e-3)
    assert oscillation_count(T, x, t0=t0) == oscillation_count(t_ref, step_like(t_ref)) == 4


@pytest.mark.parametrize("gain", [-3.0, 1e-3, 250.0])
def test_scale_and_sign_invariance(gain):
    x = step_like(T)
    assert settling_time(T, gain * x).time == pytest.approx(settling_time(T, x).time, abs=1e-9)
    assert oscillation_count(T, gain * x) == oscillation_count(T, x)


def test_band_bases():
    x = zero_mean(T)
    steady = settling_band(T, x, basis="steady")
    assert steady.delta == 1e-6  # 5 % of |x_ss| ~ 0, so only the floor is left
    excursion = settling_band(T, x, basis="excursion")
    assert excursion.delta == pytest.approx(settling_band(T, x).delta)
    y = step_like(T)
    assert settling_band(T, y, basis="steady").delta == pytest.approx(0.05, abs=1e-6)
    assert settling_band(T, y, fraction=0.02).delta == pytest.approx(0.02, abs=1e-6)


def test_precomputed_band_is_used():
    x = step_like(T)
    wide = settling_band(T, x, fraction=0.5)
    assert settling_time(T, x, band=wide).time < settling_time(T, x).time
    assert oscillation_count(T, x, band=wide) == 1.0  # only the first overshoot leaves +-50 %


def test_t_end_limits_the_window():
    x = step_like(T)
    short = settling_time(T, x, t_end=30.0)  # x_ss from [20, 30] s still carries ~1e-3 ripple
    assert short.time == pytest.approx(settling_time(T, x).time, abs=0.05)
    assert settling_time(T, x, t_end=12.0, window=5.0).settled is False


@pytest.mark.parametrize(
    ("t", "x", "match"),
    [
        pytest.param([], [], r"0 sample\(s\)", id="empty"),
        pytest.param([0.0], [1.0], r"1 sample\(s\), at least 2", id="one-sample"),
        pytest.param([0.0, 1.0, 2.0], [1.0, 2.0], "t has 3 samples but [xe] has 2", id="mismatch"),
        pytest.param(
            [0.0, 1.0, 2.0], [1.0, np.nan, 2.0], "[xe] is not finite at sample 1", id="nan"
        ),
        pytest.param([0.0, np.inf], [1.0, 2.0], "t is not finite at sample 1", id="inf-time"),
        pytest.param([0.0, 2.0, 1.0], [1.0, 2.0, 3.0], "strictly increasing", id="decreasing"),
        pytest.param([0.0, 1.0, 1.0], [1.0, 2.0, 3.0], "strictly increasing", id="repeated"),
        pytest.param(np.zeros((2, 2)), np.zeros((2, 2)), "must be 1-D", id="2-d"),
    ],
)
def test_invalid_signals(t, x, match):
    for call in (
        lambda: settling_time(t, x, window=0.5),
        lambda: oscillation_count(t, x, window=0.5),
        lambda: itae(t, x),
        lambda: steady_value(t, x, 0.5),
    ):
        with pytest.raises(SignalError, match=match):
            call()


def test_signal_error_is_a_value_error():
    assert issubclass(SignalError, ValueError)


def test_invalid_windows_and_options():
    x = step_like(T)
    with pytest.raises(SignalError, match=r"steady window 70\.0 s is longer"):
        steady_value(T, x, 70.0)
    with pytest.raises(SignalError, match="must be > 0"):
        settling_band(T, x, window=0.0)
    with pytest.raises(SignalError, match=r"scoring window \[-1.0, 60.0\] s is not inside"):
        settling_time(T, x, t0=-1.0)
    with pytest.raises(SignalError, match=r"scoring window \[0.0, 61.0\] s is not inside"):
        itae(T, x, t_end=61.0)
    with pytest.raises(SignalError, match=r"scoring window \[60.0, 60.0\] s"):
        itae(T, x, t0=60.0)
    with pytest.raises(SignalError, match="oscillation mode 'no_such_mode' is not one of"):
        oscillation_count(T, x, mode="no_such_mode")
    with pytest.raises(SignalError, match="band basis 'no_such_basis' is not one of"):
        settling_band(T, x, basis="no_such_basis")
    with pytest.raises(SignalError, match="need fraction > 0"):
        settling_band(T, x, fraction=0.0)
    with pytest.raises(SignalError, match="give a floor > 0"):
        settling_band(T, np.zeros_like(T), floor=0.0)


def test_inputs_are_not_mutated():
    x = step_like(T)
    before = x.copy()
    settling_time(T, x)
    oscillation_count(T, x)
    itae(T, x)
    np.testing.assert_array_equal(x, before)
