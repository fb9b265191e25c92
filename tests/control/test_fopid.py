"""FOPID core (PI^lambda D^mu on the Oustaloup operator): branches, anti-windup, NaN, swaps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_contract.errors import ConfigError
from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_control_node.fopid import Fopid, FopidConfig
from auv_control_node.oustaloup import OustaloupFilter, operator_modal

H = 0.01


def test_proportional_only():
    ctl = Fopid(FopidConfig(kp=2.0), H)
    expected = [0.02, -0.1, FIN_LIMIT_DEFAULT]
    assert [ctl.step(e) for e in (0.01, -0.05, 0.5)] == pytest.approx(expected)


def test_derivative_branch_is_the_oustaloup_filter():
    ctl = Fopid(FopidConfig(kd=1e-5, mu=1.11), H)
    ref = OustaloupFilter(1.11, H)
    for k in range(300):
        e = 0.1 * math.sin(0.05 * k)
        assert ctl.step(e) == pytest.approx(1e-5 * ref.step(e), rel=1e-12, abs=1e-18)


def test_exact_integrator_lambda_one_is_the_trapezoidal_integral():
    ctl = Fopid(FopidConfig(ki=2.0, lam=1.0, integrator="exact"), H)
    u = [ctl.step(0.01 * k * H) for k in range(101)]
    assert u[-1] == pytest.approx(2.0 * 0.01 * 1.0**2 / 2.0, rel=1e-12)  # Ki * int_0^1 0.01 t dt


@pytest.mark.parametrize("lam", [0.1, 0.5, 1.5])
def test_exact_integrator_fractional_ramp(lam):
    """s^-lambda = s^-1 G(1 - lambda): discrete FOH output = continuous ramp response."""
    ctl = Fopid(FopidConfig(ki=0.01, lam=lam, integrator="exact"), H)
    u = [ctl.step(0.1 * k * H) for k in range(501)]
    _, modal = operator_modal(-lam, int_order=-1)
    ref = 0.01 * 0.1 * modal.ramp_response(np.array([1.0, 5.0]))
    assert [u[100], u[500]] == pytest.approx(list(ref), rel=1e-8)
    exact = 0.001 * 5.0 ** (1 + lam) / math.gamma(2 + lam)  # D^-lambda of 0.1 t, Ki = 0.01
    assert u[500] == pytest.approx(exact, rel=0.04)  # N = 4 ripple: 1.1-2.8 % at t = 5 s


def test_oustaloup_integral_has_finite_dc_gain():
    """FOTF-direct s^-lambda: constant e settles at Ki wb^-lambda e (no exact integral action)."""
    ctl = Fopid(FopidConfig(ki=1e-3, lam=0.5, fin_limit=1.5), 1.0)
    u = [ctl.step(0.01) for _ in range(20000)]
    assert u[-1] == pytest.approx(1e-3 * 1e-3**-0.5 * 0.01, rel=1e-9)
    exact = Fopid(FopidConfig(ki=1e-3, lam=0.5, fin_limit=1.5, integrator="exact"), 1.0)
    v = [exact.step(0.01) for _ in range(20000)]
    assert v[-1] > 10 * u[-1] and v[-1] - v[-2] > 0  # still growing


@pytest.mark.parametrize("integrator", ["exact", "oustaloup"])
def test_clamp_anti_windup_recovers_faster(integrator):
    def run(anti_windup: str) -> int:
        ctl = Fopid(
            FopidConfig(kp=0.1, ki=1.0, lam=0.9, integrator=integrator, anti_windup=anti_windup),
            H,
        )
        for _ in range(2000):  # 20 s of a large error: saturated high
            ctl.step(1.0)
        for k in range(20000):  # error reverses: ticks until the command leaves saturation
            if ctl.step(-0.05) < FIN_LIMIT_DEFAULT:
                return k
        return 20000

    assert run("clamp") < 5 and run("none") > 100


def test_paper_gains_saturate_and_keep_sign():
    heading = Fopid(FopidConfig(kp=19.88, ki=18.69, kd=2.96, lam=0.10, mu=1.11), H)
    depth = Fopid(FopidConfig(kp=-15.5, ki=0.0, kd=-50.0, lam=1.5, mu=1.12), H)
    for k in range(500):
        e = 0.02 * math.sin(0.01 * k)
        assert abs(heading.step(e)) <= FIN_LIMIT_DEFAULT
        assert abs(depth.step(e)) <= FIN_LIMIT_DEFAULT
    assert Fopid(FopidConfig(kp=-15.5), H).step(1.0) == -FIN_LIMIT_DEFAULT


def test_nan_holds_and_filters_advance_with_held_error():
    cfg = FopidConfig(kp=0.5, ki=0.2, kd=1e-4, lam=0.5, mu=1.1)
    a, b = Fopid(cfg, H), Fopid(cfg, H)
    assert a.step(math.nan) == 0.0
    errors = [0.01 * math.cos(0.1 * k) for k in range(40)]
    for k, e in enumerate(errors):
        if k == 25:
            assert a.step(math.nan) == a.output
            b.step(errors[24])
        else:
            assert a.step(e) == pytest.approx(b.step(e), rel=1e-12, abs=1e-15)
    assert a.rejected == 2
    assert a.step(1e308) == a.output and math.isfinite(a.step(0.0)) and a.rejected == 3


def test_reset_and_prime():
    cfg = FopidConfig(kp=0.5, ki=0.2, kd=1e-3, lam=0.5, mu=1.1)
    ctl = Fopid(cfg, H)
    errors = [0.05 * math.sin(0.03 * k) for k in range(100)]
    first = [ctl.step(e) for e in errors]
    ctl.reset()
    assert [ctl.step(e) for e in errors] == first
    primed = Fopid(cfg, H)
    d0 = OustaloupFilter(1.1, H).prime(0.05, 0.01)
    assert primed.prime(0.05, 0.01) == pytest.approx(
        0.5 * 0.05 + 0.2 * 1e3**-0.5 * 0.05 + 1e-3 * d0, rel=1e-12
    )  # integral starts empty: only its feedthrough wh^-lambda e0
    u0 = primed.output
    assert abs(primed.step(0.05 + 0.01 * H) - u0) < 1e-3  # continuing the line: no jump
    cold = Fopid(cfg, H).step(0.05)
    assert abs(cold) > 4 * abs(primed.output)  # the zero-state kick Kd wh^mu e0 = 0.0998


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"lam": 2.0}, r"lam = 2.0 is outside \[0.0, 1.99\]"),
        ({"mu": -0.1}, "mu = -0.1 is outside"),
        ({"kd": 1e4}, "kd = 10000.0 rad s\\^mu/E is outside"),
        ({"integrator": "euler"}, "integrator = 'euler' is not one of"),
        ({"anti_windup": "backcalc"}, "anti_windup = 'backcalc' is not one of"),
        ({"oustaloup_wh": 0.5}, "oustaloup_wh = 0.5 rad/s is outside"),
    ],
)
def test_config_errors(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        FopidConfig(**kwargs)


@pytest.mark.parametrize("integrator", ["exact", "oustaloup"])
def test_track_sets_the_integral_so_the_command_is_the_target(integrator):
    """Back-calculation: the command becomes the target at once, then the law continues linearly
    (the integral offset persists: exact integrator, or fades at wb = 0.001 rad/s)."""
    cfg = FopidConfig(kp=-1.5, ki=-0.1, lam=1.0, integrator=integrator, anti_windup="clamp")
    a, b = Fopid(cfg, 0.05), Fopid(cfg, 0.05)
    for k in range(200):  # 10 s, not saturated (-0.18 rad)
        e = 0.07 + 0.01 * math.sin(0.05 * k)
        a.step(e)
        b.step(e)
    assert a.output == b.output and a.can_track
    shift = -0.05 - a.output
    assert a.track(-0.05) == pytest.approx(-0.05, abs=1e-15)
    fade = math.exp(-1e-3 * 0.05) if integrator == "oustaloup" else 1.0
    for k in range(1, 100):
        e = 0.07 + 0.01 * math.sin(0.05 * (200 + k))
        assert a.step(e) == pytest.approx(b.step(e) + shift * fade**k, abs=1e-12)


def test_track_clips_to_the_limit_and_needs_an_integral():
    ctl = Fopid(FopidConfig(kp=1.0, ki=1.0), H)
    ctl.step(0.1)
    assert ctl.track(1.0) == FIN_LIMIT_DEFAULT
    no_integral = Fopid(FopidConfig(kp=1.0), H)
    assert not no_integral.can_track
    with pytest.raises(ValueError, match="cannot track"):
        no_integral.track(0.1)
