"""Two-input T-S FLC core (paper Table 1): rate estimate, responses, saturation, NaN, swaps."""

from __future__ import annotations

import math

import pytest

from auv_contract.errors import ConfigError
from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_control_node.fuzzy import DEFAULT_PEAKS, Partition, toeplitz_table, ts_infer
from auv_control_node.ts_flc import TsFlc, TsFlcConfig

H = 0.1
PART = Partition(DEFAULT_PEAKS, "s_shaped")
TABLE = toeplitz_table()


def _u0(e: float, edot: float) -> float:
    return ts_infer(e, edot, PART, PART, TABLE, DEFAULT_PEAKS)


def test_first_sample_rate_is_zero_then_backward_difference():
    ctl = TsFlc(TsFlcConfig(r=0.2), H)
    assert ctl.step(0.3) == pytest.approx(0.2 * _u0(0.3, 0.0))
    assert ctl.step(0.32) == pytest.approx(0.2 * _u0(0.32, (0.32 - 0.3) / H))
    assert ctl.step(0.31) == pytest.approx(0.2 * _u0(0.31, -0.1))


def test_input_gains_and_measured_rate():
    ctl = TsFlc(TsFlcConfig(r=0.1, k_e=2.0, k_edot=0.5), H)
    ctl.step(0.1)
    assert ctl.step(0.12, 0.4) == pytest.approx(0.1 * _u0(0.24, 0.2))
    assert ctl.step(0.13, math.nan) == pytest.approx(0.1 * _u0(0.26, 0.05))  # falls back


def test_known_point_of_table1():
    """e = PS peak, e_dot = PS peak fires the single rule (PS, PS) -> PM."""
    ctl = TsFlc(TsFlcConfig(r=0.15), H)
    ctl.step(1 / 3 - H / 3)
    assert ctl.step(1 / 3) == pytest.approx(0.15 * 2 / 3)  # rate (H/3)/H = 1/3
    assert ctl.step(1 / 3) == pytest.approx(0.15 * 1 / 3)  # (PS, Z) -> PS


def test_saturation_sign_and_symmetry():
    cfg = TsFlcConfig(r=140.43)
    a, b = TsFlc(cfg, H), TsFlc(cfg, H)
    for k in range(100):
        e = 0.01 * math.sin(0.3 * k)
        u = a.step(e)
        assert abs(u) <= FIN_LIMIT_DEFAULT
        assert b.step(-e) == pytest.approx(-u, rel=1e-12, abs=1e-14)
    assert TsFlc(TsFlcConfig(r=-140.43), H).step(1.0) == -FIN_LIMIT_DEFAULT


def test_nan_holds_output_and_difference_memory():
    a, b = TsFlc(TsFlcConfig(r=0.2), H), TsFlc(TsFlcConfig(r=0.2), H)
    assert a.step(math.nan) == 0.0
    a.step(0.1)
    b.step(0.1)
    held = a.output
    assert a.step(math.inf) == held and a.step(-math.inf) == held
    assert a.step(0.15) == pytest.approx(b.step(0.15))  # as if the error had been held
    assert a.rejected == 3


def test_reset_and_prime():
    ctl = TsFlc(TsFlcConfig(r=0.2), H)
    errors = [0.2 * math.sin(0.2 * k) for k in range(50)]
    first = [ctl.step(e) for e in errors]
    ctl.reset()
    assert [ctl.step(e) for e in errors] == first
    primed = TsFlc(TsFlcConfig(r=0.2), H)
    assert primed.prime(0.2, 0.1) == pytest.approx(0.2 * _u0(0.2, 0.1))
    assert primed.step(0.21) == pytest.approx(0.2 * _u0(0.21, 0.1))  # the line continues
    with pytest.raises(ValueError, match="cannot prime"):
        primed.prime(0.0, math.inf)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"r": -2000.0}, "r = -2000.0 rad is outside"),
        ({"k_e": 0.0}, "k_e = 0.0 is outside"),
        ({"k_edot": -1.0}, "k_edot = -1.0 is outside"),
        ({"breakpoints": (1, 2, 3, 4, 5, 6, 6)}, "strictly increasing"),
        ({"end_sets": "bell"}, "end_sets = 'bell' is not one of"),
        ({"fin_limit": 3.0}, "fin_limit = 3.0 rad is outside"),
    ],
)
def test_config_errors(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        TsFlcConfig(**kwargs)
