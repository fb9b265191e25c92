"""Oustaloup filter oracles: values of FOTF ``ousta_fod`` (Xue, *Fractional-Order Control Systems*,
De Gruyter 2017) for N = 4 on [1e-3, 1e3] rad/s, and closed forms."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy import signal

from auv_contract.errors import ConfigError
from auv_control_node.oustaloup import (
    OustaloupFilter,
    modal_form,
    operator_modal,
    oustaloup_response,
    oustaloup_zpk,
)

# note Table 1.2: alpha, zeros w'_k, poles w_k [rad/s], K, DC gain; 7 significant digits given.
ZPK_TABLE = [
    (0.5, (2.371374e-3, 7.498942e-2, 2.371374, 74.98942),
     (1.333521e-2, 0.4216965, 13.33521, 421.6965), 31.6228, 0.0316228),
    (1.08, (8.709636e-4, 2.754229e-2, 0.8709636, 27.54229),
     (3.630781e-2, 1.148154, 36.30781, 1148.154), 1737.80, 5.7544e-4),
    (1.21, (6.958250e-4, 2.200392e-2, 0.6958250, 22.00392),
     (4.544645e-2, 1.437143, 45.44645, 1437.143), 4265.80, 2.34423e-4),
]  # fmt: skip


@pytest.mark.parametrize(("alpha", "zeros", "poles", "gain", "dc"), ZPK_TABLE)
def test_pole_zero_table(alpha, zeros, poles, gain, dc):
    z, p, k = oustaloup_zpk(alpha)
    np.testing.assert_allclose(-np.array(z), zeros, rtol=1e-6)
    np.testing.assert_allclose(-np.array(p), poles, rtol=1e-6)
    assert k == pytest.approx(gain, rel=1e-5)
    assert modal_form(oustaloup_zpk(alpha)).response([0.0])[0].real == pytest.approx(dc, rel=1e-5)


@pytest.mark.parametrize("alpha", [-0.7, -0.3, 0.1, 0.5, 1.08, 1.21, 1.5, 2.5])
def test_exact_identities(alpha):
    w = np.logspace(-2, 2, 9)
    g = oustaloup_response(w, alpha)
    assert abs(oustaloup_response([1.0], alpha)[0]) == pytest.approx(1.0, rel=1e-12)
    assert abs(oustaloup_response([0.0], alpha)[0]) == pytest.approx(1e-3**alpha, rel=1e-12)
    assert abs(oustaloup_response([1e12], alpha)[0]) == pytest.approx(1e3**alpha, rel=1e-6)
    np.testing.assert_allclose(np.abs(g) * np.abs(g[::-1]), 1.0, rtol=1e-12)
    # the modal sum cancels down from K = wh^alpha at low frequency: absolute error ~ 1e-16 K
    modal = modal_form(oustaloup_zpk(alpha)).response(w)
    np.testing.assert_allclose(modal, g, rtol=1e-9, atol=1e-13 * 1e3**alpha)


# ousta_fod spot values at w = 0.01, 0.1, 1, 10, 100 rad/s: |G| [dB], phase [deg].
BODE = [
    (0.5, "direct", (-19.126, -10.8665, 0.0, 10.8665, 19.126),
     (46.236, 48.079, 38.409, 48.079, 46.236)),
    (1.21, "direct", (-48.8183, -23.692, 0.0, 23.692, 48.8183),
     (98.488, 105.96, 112.941, 105.96, 98.488)),
    (1.21, "split", (-47.8427, -24.7551, 0.0, 24.7551, 47.8427),
     (110.031, 110.732, 105.042, 110.732, 110.031)),
]  # fmt: skip


@pytest.mark.parametrize(("alpha", "form", "db", "deg"), BODE)
def test_bode_spot_values(alpha, form, db, deg):
    g = oustaloup_response([0.01, 0.1, 1.0, 10.0, 100.0], alpha, form=form)
    np.testing.assert_allclose(20 * np.log10(np.abs(g)), db, atol=1e-3)
    np.testing.assert_allclose(np.degrees(np.angle(g)), deg, atol=1e-3)


# note Table 1.3: max |magnitude error| [dB] / |phase error| [deg] vs (jw)^alpha on [0.01, 100].
BODE_ERRORS = [
    (0.1, "direct", 0.311, 2.12), (0.5, "direct", 1.006, 7.21),
    (1.08, "direct", 0.251, 7.46), (1.08, "split", 0.250, 1.71),
    (1.21, "direct", 0.617, 10.41), (1.21, "split", 0.616, 4.16),
    (1.5, "direct", 1.006, 16.99), (1.5, "split", 1.006, 7.21),
]  # fmt: skip


@pytest.mark.parametrize(("alpha", "form", "db_err", "deg_err"), BODE_ERRORS)
def test_bode_error_table(alpha, form, db_err, deg_err):
    w = np.logspace(-2, 2, 2001)
    g = oustaloup_response(w, alpha, form=form)
    assert np.max(np.abs(20 * np.log10(np.abs(g)) - 20 * alpha * np.log10(w))) == pytest.approx(
        db_err, abs=1e-3
    )
    assert np.max(np.abs(np.degrees(np.angle(g)) - 90 * alpha)) == pytest.approx(deg_err, abs=1e-2)


RAMP_T = (0.1, 1, 2, 5, 10, 20, 50, 100)
# note Table 1.3: continuous-filter response to e = t (zero state).
RAMP = [
    (0.5, "direct", (0.37152, 1.10234, 1.63689, 2.60800, 3.50561, 4.85858, 8.14710, 12.04261)),
    (1.21, "direct", (1.32943, 0.84142, 0.69531, 0.61581, 0.56124, 0.48458, 0.38942, 0.36964)),
    (1.21, "split", (1.43425, 0.86528, 0.77470, 0.60660, 0.49579, 0.44233, 0.39518, 0.34174)),
    (1.08, "direct", (1.12488, 0.95000, 0.88369, 0.83900, 0.81288, 0.77563, 0.72772, 0.72883)),
]


def _continuous_ramp(alpha: float, form: str, t: np.ndarray) -> np.ndarray:
    k_rate, modal = operator_modal(alpha, int_order=0 if form == "direct" else 1)
    return k_rate + modal.ramp_response(t)


@pytest.mark.parametrize(("alpha", "form", "values"), RAMP)
def test_continuous_ramp_table(alpha, form, values):
    np.testing.assert_allclose(_continuous_ramp(alpha, form, np.array(RAMP_T)), values, atol=6e-6)


@pytest.mark.parametrize("rate", [10, 20, 100, 1000])
@pytest.mark.parametrize(("alpha", "form", "values"), RAMP)
def test_discrete_foh_matches_continuous_ramp(rate, alpha, form, values):
    h = 1.0 / rate
    f = OustaloupFilter(alpha, h, form=form)
    n = np.arange(100 * rate + 1)
    y = np.array([f.step(k * h) for k in n])
    idx = [round(t * rate) for t in RAMP_T]
    ref = _continuous_ramp(alpha, form, n[idx] * h)
    np.testing.assert_allclose(y[idx], ref, rtol=1e-6)
    np.testing.assert_allclose(y[idx], values, atol=6e-6)


def test_step_response_oracle():
    modal = modal_form(oustaloup_zpk(1.21))
    y0, y1 = modal.step_response([0.0, 1.0])
    assert y0 == pytest.approx(4265.80, abs=0.005)
    assert y1 == pytest.approx(-0.263142, abs=1e-6)
    f = OustaloupFilter(1.21, 0.01)
    y = [f.step(1.0) for _ in range(101)]
    assert y[0] == pytest.approx(1e3**1.21, rel=1e-12)  # zero-state first-sample kick K e[0]
    assert y[100] == pytest.approx(y1, rel=1e-6)


def _grunwald_letnikov_ramp(alpha: float, h: float) -> float:
    n = round(1.0 / h)
    w = np.cumprod(np.r_[1.0, 1.0 - (alpha + 1.0) / np.arange(1, n + 1)])
    return float(h**-alpha * np.sum(w * (np.arange(n + 1) * h)[::-1]))


@pytest.mark.parametrize(("alpha", "gl_01", "gl_001"), [(0.5, 1.126970, 1.128238),
                                                        (1.21, 0.851674, 0.850698)])  # fmt: skip
def test_grunwald_letnikov_cross_check(alpha, gl_01, gl_001):
    exact = 1.0 / math.gamma(2.0 - alpha)  # D^alpha t at t = 1
    assert _grunwald_letnikov_ramp(alpha, 0.01) == pytest.approx(gl_01, abs=1e-6)
    gl = _grunwald_letnikov_ramp(alpha, 0.001)
    assert gl == pytest.approx(gl_001, abs=1e-6)
    assert gl == pytest.approx(exact, rel=2e-4)
    f = OustaloupFilter(alpha, 0.001)
    y = [f.step(k * 0.001) for k in range(1001)][-1]
    assert y == pytest.approx(gl, rel=0.025)  # N = 4 ripple: 2.3 % (0.5) and 1.1 % (1.21) at t=1


@pytest.mark.parametrize(("rate", "y1"), [(10, 426.0), (20, 212.33), (100, 40.824), (1000, 3.4769)])
def test_zoh_would_be_wrong(rate, y1):
    """ZOH of the same modes driven by ramp samples: the K(1 - z^-1) artifact (biproper filter)."""
    modal = modal_form(oustaloup_zpk(1.21))
    h, w, c = 1.0 / rate, np.array(modal.rates), np.array(modal.residues)
    x = np.zeros_like(w)
    for k in range(rate):
        x = np.exp(-w * h) * x - np.expm1(-w * h) / w * (k * h)
    assert modal.feedthrough * 1.0 + c @ x == pytest.approx(y1, rel=1e-3)
    foh = OustaloupFilter(1.21, h)
    assert [foh.step(k * h) for k in range(rate + 1)][-1] == pytest.approx(0.84142, abs=1e-5)


def test_equals_scipy_foh_for_zero_initial_sample():
    z, p, k = oustaloup_zpk(1.21)
    a, b, c, d, _ = signal.cont2discrete(signal.zpk2ss(z, p, k), 0.01, method="foh")
    u = np.sin(np.arange(300) * 0.01) * np.arange(300) * 0.01
    _, y_ref, _ = signal.dlsim((a, b, c, d, 0.01), u)
    f = OustaloupFilter(1.21, 0.01)
    np.testing.assert_allclose([f.step(v) for v in u], y_ref[:, 0], rtol=1e-9, atol=1e-9)


def _sine_response(rate: int) -> float:
    f = OustaloupFilter(0.5, 1.0 / rate)
    return [f.step(math.sin(k / rate)) for k in range(rate * 5 + 1)][-1]


def test_step_halving_converges_second_order():
    """FOH error on a smooth input is O(h^2) once the fastest mode is resolved (w h << 1)."""
    ref = _sine_response(12800)
    errs = [abs(_sine_response(rate) - ref) for rate in (25, 50, 100, 200, 400, 800)]
    assert all(b < a for a, b in itertools.pairwise(errs))
    assert errs[-3] / errs[-2] == pytest.approx(4.0, rel=0.1)
    assert errs[-2] / errs[-1] == pytest.approx(4.0, rel=0.1)


def test_linearity_and_sign_symmetry():
    a, b = OustaloupFilter(1.08, 0.05), OustaloupFilter(1.08, 0.05)
    for k in range(200):
        e = math.cos(0.3 * k) + 0.01 * k
        assert b.step(-e) == pytest.approx(-a.step(e), rel=1e-12, abs=1e-12)


def test_precharged_init_and_ramp_priming():
    f = OustaloupFilter(1.21, 0.1, init="precharged")
    dc, tol = 1e-3**1.21, 1e-15 * 1e3**1.21  # output = K e - sum: absolute error ~ 1e-16 K
    assert f.step(2.0) == pytest.approx(2.0 * dc, abs=tol)
    assert f.step(2.0) == pytest.approx(2.0 * dc, abs=tol)  # stays in steady state
    modal = modal_form(oustaloup_zpk(1.21))
    slope = -sum(c / w**2 for w, c in zip(modal.rates, modal.residues, strict=True))  # G'(0)
    g = OustaloupFilter(1.21, 0.1)
    e0, rate = 0.3, 0.05
    assert g.prime(e0, rate) == pytest.approx(dc * e0 + slope * rate, abs=tol)
    for k in range(1, 50):  # continuing the ramp keeps the steady ramp response exactly
        e = e0 + rate * 0.1 * k
        assert g.step(e) == pytest.approx(dc * e + slope * rate, abs=tol)


def test_integer_orders():
    w = np.logspace(-3, 3, 13)
    np.testing.assert_allclose(oustaloup_response(w, 0.0), 1.0, rtol=1e-12)
    s = 1j * w
    np.testing.assert_allclose(oustaloup_response(w, 1.0), 1e3 * (s + 1e-3) / (s + 1e3), rtol=1e-9)
    assert OustaloupFilter(1.0, 0.1, form="split").n_states == 0  # exact s: a backward difference
    f = OustaloupFilter(1.0, 0.1, form="split", init="precharged")
    assert [f.step(v) for v in (1.0, 1.5, 1.2)] == pytest.approx([0.0, 5.0, -3.0])
    integ = OustaloupFilter(-1.0, 0.1, form="split")  # exact 1/s: trapezoidal rule
    ys = [integ.step(0.1 * k) for k in range(11)]
    assert ys[-1] == pytest.approx(0.5, rel=1e-12)


def test_measured_rate_for_split_form():
    a = OustaloupFilter(1.21, 0.01, form="split")
    b = OustaloupFilter(1.21, 0.01, form="split")
    for k in range(100):
        assert b.step(0.02 * k, 2.0 if k else 0.0) == pytest.approx(a.step(0.02 * k), rel=1e-12)


def test_stable_at_any_step():
    f = OustaloupFilter(1.5, 2.0)
    ys = [f.step(1.0) for _ in range(200)]
    assert all(math.isfinite(y) for y in ys)
    assert ys[-1] == pytest.approx(1e-3**1.5, rel=1e-6)


def test_reset_repeats():
    f = OustaloupFilter(0.5, 0.01)
    first = [f.step(math.sin(k)) for k in range(20)]
    f.reset()
    assert [f.step(math.sin(k)) for k in range(20)] == first


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"n": 0}, "whole number >= 1"),
        ({"wb": 10.0, "wh": 1.0}, "0 < wb < wh"),
        ({"form": "zoh"}, "form 'zoh' is not one of"),
        ({"init": "warm"}, "init 'warm' is not one of"),
        ({"int_order": 2}, "expected -1, 0 or 1"),
        ({"h": 0.0}, "period h = 0.0"),
    ],
)
def test_errors(kwargs, match):
    args = {"alpha": 1.21, "h": 0.01, **kwargs}
    with pytest.raises(ConfigError, match=match):
        OustaloupFilter(args.pop("alpha"), args.pop("h"), **args)


def test_split_rejects_alpha_two_and_nan_order():
    with pytest.raises(ConfigError, match="split form covers orders in"):
        OustaloupFilter(2.3, 0.01, form="split")
    with pytest.raises(ConfigError, match="expected a finite number"):
        oustaloup_zpk(math.nan)


@pytest.mark.parametrize(("alpha", "int_order"), [(-1.0, 0), (-0.5, 0), (-0.5, -1)])
def test_shift_moves_the_output_through_the_slowest_mode(alpha, int_order):
    """A shift adds dy to the output and then fades with the slowest mode only (linearity)."""
    f = OustaloupFilter(alpha, 0.05, int_order=int_order)
    g = OustaloupFilter(alpha, 0.05, int_order=int_order)
    errors = [0.1 * math.sin(0.02 * k) for k in range(200)]
    for e in errors[:100]:
        y0 = f.step(e)
        g.step(e)
    f.shift(0.3)
    slow = f.memory_rate
    assert slow == min(r for r, c in zip(f.modal.rates, f.modal.residues, strict=True) if c)
    assert (slow == 0.0) == (int_order == -1)
    for k, e in enumerate(errors[100:], start=1):
        expected = g.step(e) + 0.3 * math.exp(-slow * 0.05 * k)
        assert f.step(e) == pytest.approx(expected, rel=1e-12, abs=1e-12)
    assert y0 is not None


def test_shift_needs_a_mode_and_a_finite_value():
    with pytest.raises(ValueError, match="no state to shift"):
        OustaloupFilter(0.0, 0.05).shift(1.0)
    with pytest.raises(ValueError, match="cannot shift"):
        OustaloupFilter(-1.0, 0.05).shift(math.nan)
