"""SIFOFLC core (paper Eq. 9, Table 2, Fig. 4): responses, equivalence, saturation, NaN, swaps."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from auv_contract.errors import ConfigError
from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_control_node.fuzzy import DEFAULT_PEAKS
from auv_control_node.sifoflc import Sifoflc, SifoflcConfig
from auv_control_node.ts_flc import TsFlc, TsFlcConfig

H = 0.01


def test_defaults():
    cfg = SifoflcConfig()
    assert (cfg.alpha, cfg.r, cfg.lam, cfg.input_gain) == (1.0, 1.0, 1.0, 1.0)
    assert cfg.breakpoints == DEFAULT_PEAKS and cfg.singletons == DEFAULT_PEAKS
    assert (cfg.oustaloup_n, cfg.oustaloup_wb, cfg.oustaloup_wh) == (4, 1e-3, 1e3)
    assert cfg.oustaloup_form == "direct" and cfg.filter_init == "zero"
    assert cfg.fin_limit == FIN_LIMIT_DEFAULT


def test_constant_error_precharged():
    """Steady state of a constant e0: D^alpha e0 = wb^alpha e0, d = (D + e0)/sqrt(2), u = r d."""
    ctl = Sifoflc(SifoflcConfig(alpha=1.21, r=0.2, filter_init="precharged"), H)
    d = (1e-3**1.21 * 0.1 + 0.1) / math.sqrt(2.0)
    for _ in range(5):
        assert ctl.step(0.1) == pytest.approx(0.2 * d, rel=1e-9)
    assert ctl.distance == pytest.approx(d, rel=1e-9)


def test_zero_state_first_sample_kick():
    """Zero state: D^alpha jumps to K e0 (4266 e0), so u0 saturates at the PL singleton."""
    ctl = Sifoflc(SifoflcConfig(alpha=1.21, r=0.2), H)
    assert ctl.step(0.1) == pytest.approx(0.2)
    assert ctl.distance == pytest.approx((1e3**1.21 + 1.0) * 0.1 / math.sqrt(2.0), rel=1e-9)


@pytest.mark.parametrize(("t", "frac"), [(1.0, 0.84142), (10.0, 0.56124), (20.0, 0.48458)])
def test_ramp_response_linear_region(t, frac):
    """e = 1e-3 t: D^1.21 e follows the filter's ramp response (ousta_fod), u = r d inside."""
    ctl = Sifoflc(SifoflcConfig(alpha=1.21, r=0.1), H)
    n = round(t / H)
    u = [ctl.step(1e-3 * k * H) for k in range(n + 1)][-1]
    assert u == pytest.approx(0.1 * 1e-3 * (frac + t) / math.sqrt(2.0), rel=2e-5)


def test_matches_two_input_ts_flc_where_theory_says():
    """alpha = 1 split (exact backward difference), input_gain sqrt(2): d_n = e + e_dot.

    Note Sect. 2.4: the T-S equals the SIFLC of e + e_dot exactly where |e + e_dot| <= 1/3.
    """
    sif = Sifoflc(
        SifoflcConfig(
            alpha=1.0, r=0.2, oustaloup_form="split", input_gain=math.sqrt(2.0),
            end_sets="linear", filter_init="precharged",
        ),
        0.1,
    )  # fmt: skip
    ts = TsFlc(TsFlcConfig(r=0.2, end_sets="linear"), 0.1)
    rng = np.random.default_rng(4)
    e_prev, inside, outside = None, [], []
    for e in np.cumsum(rng.normal(0.0, 0.02, 400)) * 0.5:
        s = e + (0.0 if e_prev is None else (e - e_prev) / 0.1)
        e_prev = e
        diff = abs(sif.step(e) - ts.step(e))
        (inside if abs(s) <= 1 / 3 else outside).append(diff)
    assert inside and max(inside) < 1e-15
    assert max(outside, default=0.0) <= 0.2 / 12 + 1e-12


def test_saturation_and_sign_symmetry():
    cfg = SifoflcConfig(alpha=1.08, r=131.02)
    pos, neg = Sifoflc(cfg, H), Sifoflc(cfg, H)
    for k in range(300):
        e = 0.5 * math.sin(0.02 * k)
        u = pos.step(e)
        assert abs(u) <= FIN_LIMIT_DEFAULT
        assert neg.step(-e) == pytest.approx(-u, rel=1e-12, abs=1e-14)
    assert Sifoflc(cfg, H).step(1.0) == FIN_LIMIT_DEFAULT
    depth = Sifoflc(SifoflcConfig(alpha=1.21, r=-102.5), H)
    assert depth.step(1.0) == -FIN_LIMIT_DEFAULT  # u = r u0 with r < 0: no plant sign applied


def test_nan_never_leaves_and_holds():
    cfg = SifoflcConfig(alpha=1.21, r=0.2)
    assert Sifoflc(cfg, H).step(math.nan) == 0.0
    a, b = Sifoflc(cfg, H), Sifoflc(cfg, H)
    errors = [0.01 * math.sin(0.1 * k) for k in range(60)]
    for k, e in enumerate(errors):
        if k in (20, 21, 40):
            held = a.output
            assert a.step(math.nan if k != 40 else math.inf) == held
            b.step(errors[19] if k != 40 else errors[39])  # the filter advances with e held
        else:
            assert a.step(e) == pytest.approx(b.step(e), abs=1e-15)
    assert a.rejected == 3 and b.rejected == 0
    assert a.step(1e308) == a.output  # overflowing filter: held, filter restarted
    assert [math.isfinite(a.step(0.01)) for _ in range(3)] == [True] * 3
    assert a.rejected == 4


def test_reset_repeats():
    ctl = Sifoflc(SifoflcConfig(alpha=1.08, r=0.3), H)
    errors = [0.05 * math.cos(0.07 * k) for k in range(100)]
    first = [ctl.step(e) for e in errors]
    ctl.reset()
    assert ctl.output == 0.0
    assert [ctl.step(e) for e in errors] == first


def _error(k: int) -> float:
    return 0.3 * math.sin(0.2 * k * H) + 0.1


def test_bumpless_shadow_mode_is_exact():
    cfg = SifoflcConfig(alpha=1.21, r=0.2)
    always, shadow = Sifoflc(cfg, H), Sifoflc(cfg, H)
    for k in range(3000):
        always.step(_error(k))
        shadow.step(_error(k))  # output discarded before the swap
    for k in range(3000, 3010):
        assert shadow.step(_error(k)) == always.step(_error(k))


def test_bumpless_priming_avoids_the_kick():
    cfg = SifoflcConfig(alpha=1.21, r=0.2)
    warm = Sifoflc(cfg, H)
    for k in range(3001):
        warm.step(_error(k))
    primed, cold = Sifoflc(cfg, H), Sifoflc(cfg, H)
    rate = 0.3 * 0.2 * math.cos(0.2 * 3000 * H)
    outputs = [primed.prime(_error(3000), rate)]
    outputs += [primed.step(_error(k)) for k in range(3001, 3011)]
    assert max(abs(b - a) for a, b in itertools.pairwise(outputs)) < 2e-4
    assert abs(outputs[1] - warm.step(_error(3001))) < 0.005  # memory of D^alpha is approximated
    assert cold.step(_error(3001)) == pytest.approx(0.2)  # the zero-state kick


def test_measured_rate_in_split_form():
    cfg = SifoflcConfig(alpha=1.21, r=0.1, oustaloup_form="split")
    a, b = Sifoflc(cfg, H), Sifoflc(cfg, H)
    for k in range(200):
        assert b.step(1e-3 * k * H, 1e-3 if k else 0.0) == pytest.approx(a.step(1e-3 * k * H))
    assert math.isfinite(b.step(0.2, math.nan))


def test_prime_rejects_non_finite():
    with pytest.raises(ValueError, match="cannot prime"):
        Sifoflc(SifoflcConfig(), H).prime(math.nan)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"alpha": 2.5}, r"alpha = 2.5 is outside \[0.0, 1.99\]"),
        ({"fin_limit": 0.0}, "fin_limit = 0.0 rad is outside"),
        ({"r": 5000.0}, "r = 5000.0 rad is outside"),
        ({"lam": -1.0}, "lam = -1.0 is outside"),
        ({"input_gain": 0.0}, "input_gain = 0.0 is outside"),
        ({"breakpoints": (0.0, 1.0, 2.0)}, "breakpoints has 3 elements, expected 7"),
        ({"breakpoints": (0, 1, 2, 3, 3, 5, 6)}, "strictly increasing"),
        ({"singletons": (0, 1, 2, 3, 4, 5, 60)}, "singletons = 60.0 is outside"),
        ({"oustaloup_wb": 1.0, "oustaloup_wh": 1.0}, "must be below"),
        ({"oustaloup_form": "tustin"}, "oustaloup_form = 'tustin' is not one of"),
        ({"filter_init": "warm"}, "filter_init = 'warm' is not one of"),
        ({"end_sets": "gauss"}, "end_sets = 'gauss' is not one of"),
        ({"oustaloup_n": 2.5}, "oustaloup_n = 2.5: expected a whole number"),
    ],
)
def test_config_errors(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        SifoflcConfig(**kwargs)
