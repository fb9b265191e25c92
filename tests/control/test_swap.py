"""Bumpless swaps of the pure axis law: the blend, integrator tracking, limits, refusal reasons."""

from __future__ import annotations

import dataclasses
import itertools
import math

import pytest

from auv_control_node.axis import AxisConfig, AxisController, Measurement
from auv_control_node.fopid import Fopid, FopidConfig
from auv_control_node.registry import CONTROLLER_TYPES
from auv_control_node.swap import RATE_PEAK, StageTransfer, missing_fields, refusal
from auv_studies.missions import param_file
from tuner.mission import axis_setup_from_files

H = 0.05
DEG = math.radians(1.0)
LIM = math.radians(13.8)


def _cascade(first: str, **run) -> AxisController:
    """The depth axis with all three shipped cascade sets, ``first`` active."""
    files = [param_file(f"{t}_cascade") for t in CONTROLLER_TYPES if t != first]
    setup = axis_setup_from_files(*files, param_file(f"{first}_cascade"), **run)
    return AxisController("depth", setup.cfg, setup.params)


def _dive(k: int) -> tuple[Measurement, float]:
    """A descending, slightly wavy state and its depth reference (error ~0.1 m)."""
    z = 0.1 * k * H
    return Measurement(psi=0.0, z=z, theta=math.radians(-4.0 + math.sin(0.3 * k * H))), z + 0.1


def _run(law: AxisController, k: int) -> float:
    meas, z_ref = _dive(k)
    return law.step(meas, z_ref, 0.0)


@pytest.mark.parametrize("tau", [0.5, 2.0])
def test_offset_is_critically_damped_with_tau(tau):
    """o(t) = o0 (1 + t/tau) exp(-t/tau), on top of any incoming output, from the swap tick."""
    blend = StageTransfer(H, tau)
    u_in = [0.01 * math.sin(0.2 * k) for k in range(400)]
    first = blend.start(0.1, LIM, u_in[0], object(), LIM)
    assert first == 0.1  # the outgoing command at the swap tick
    for k in range(1, 400):
        s = k * H / tau
        expected = u_in[k] + (0.1 - u_in[0]) * (1.0 + s) * math.exp(-s)
        assert blend.apply(u_in[k], LIM) == pytest.approx(expected, abs=1e-12)
    at_tau = StageTransfer(H, tau)
    at_tau.start(1.0, 10.0, 0.0, object(), 10.0)
    values = [at_tau.apply(0.0, 10.0) for _ in range(round(5 * tau / H))]
    assert values[round(tau / H) - 1] == pytest.approx(2.0 / math.e, rel=1e-9)  # 74 % at tau
    assert values[-1] == pytest.approx(6.0 / math.e**5, rel=1e-9)  # 4 % at 5 tau
    assert max(abs(b - a) for a, b in itertools.pairwise([1.0, *values])) <= H / (math.e * tau)


def test_the_tick_after_the_swap_continues_the_outgoing_slope():
    """Rate matching: the command's slope is continuous through the swap (second order in h),
    whatever the incoming law's own slope; a huge mismatch is capped (RATE_PEAK)."""
    blend = StageTransfer(H, 2.0)
    for k in range(10):
        blend.apply(0.0002 * k, LIM)  # outgoing: +0.0002 rad per tick
    u_swap = blend.start(0.002, LIM, -0.05, object(), LIM)
    assert u_swap == pytest.approx(0.002)
    u_next = blend.apply(-0.05 - 0.0005, LIM)  # incoming: -0.0005 rad per tick
    assert u_next - u_swap == pytest.approx(0.0002, abs=0.06 * (H / 2.0) ** 2)
    r0, a = 0.0007 / H, 1.0 / 2.0  # the rate continuing the slope, then one exact step
    assert blend.rate == pytest.approx((r0 - a * H * (r0 + a * 0.052)) * math.exp(-a * H))
    capped = StageTransfer(H, 2.0)
    capped.apply(-LIM, LIM)
    capped.start(LIM, LIM, 0.0, object(), LIM)  # a chattering outgoing: 27.6 deg in one tick
    capped.apply(0.0, LIM)
    peak = max(
        abs(capped.apply(0.0, 10.0) - (LIM * (1 + k * H / 2) * math.exp(-k * H / 2)))
        for k in range(2, 200)
    )
    assert peak <= RATE_PEAK * 1.01


def test_offset_is_clipped_and_keeps_its_sign():
    blend = StageTransfer(H, 2.0)
    assert blend.start(-0.2, LIM, 0.1, object(), LIM) == pytest.approx(-0.2)  # negative offset -0.3
    assert blend.apply(-0.2, LIM) == -LIM  # -0.2 - 0.3 (1 + ...) is beyond the limit
    assert blend.offset < 0.0
    high = StageTransfer(H, 2.0)
    assert high.start(0.5, 1.0, 0.0, object(), LIM) == LIM  # an outgoing command beyond the limit
    assert high.apply(0.0, LIM) == pytest.approx(LIM * (1 + H / 2) * math.exp(-H / 2))


def test_blend_time_zero_is_the_hard_switch():
    blend = StageTransfer(H, 0.0)
    assert blend.start(0.1, LIM, -0.1, object(), LIM) == -0.1
    assert blend.apply(-0.05, LIM) == -0.05


def test_integrating_fopid_takes_over_through_its_integrator():
    fopid = Fopid(FopidConfig(kp=-1.5, ki=-0.1, lam=1.0), H)
    fopid.step(0.05)
    blend = StageTransfer(H, 2.0)
    assert blend.start(0.03, LIM, fopid.output, fopid, LIM) == pytest.approx(0.03, abs=1e-15)
    assert abs(blend.offset) < 1e-15  # no blend: the integral holds the difference
    assert fopid.output == pytest.approx(0.03, abs=1e-15)


@pytest.mark.parametrize(("first", "second"), list(itertools.permutations(CONTROLLER_TYPES, 2)))
def test_axis_swap_tick_sends_the_outgoing_command(first, second):
    """Cascade depth axis, shipped sets: at the swap tick the stern and pitch command equal what
    the unswapped law sends; afterwards the change per tick stays below 1 deg."""
    law, ref = _cascade(first), _cascade(first)
    for k in range(400):
        meas, z_ref = _dive(k)
        stern = law.step(meas, z_ref, 0.0)
        assert stern == ref.step(meas, z_ref, 0.0)
    law.set_run_config(dataclasses.replace(law.cfg, controller_type=second))
    meas, z_ref = _dive(400)
    assert law.step(meas, z_ref, 0.0) == pytest.approx(ref.step(meas, z_ref, 0.0), abs=1e-12)
    assert law.pitch_command == pytest.approx(ref.pitch_command, abs=1e-12)
    assert law.active_type == second
    prev = law.output
    for k in range(401, 600):
        meas, z_ref = _dive(k)
        out = law.step(meas, z_ref, 0.0)
        assert abs(out - prev) < DEG and abs(out) < LIM
        prev = out


def test_hard_switch_uses_the_shadow_history():
    """swap_blend_time = 0: the incoming law's shadow output is used from the swap tick on."""
    small = {"sifoflc": {"r": 0.01}, "fopid": {"kp": 0.02}}
    law = AxisController("heading", AxisConfig(controller_type="fopid"), {"heading": small})
    ref = AxisController("heading", AxisConfig(), {"heading": small})
    level = Measurement(psi=0.0, z=0.0, theta=0.0)
    for k in range(20):
        law.step(level, 0.0, 0.01 * k)
        ref.step(level, 0.0, 0.01 * k)
    law.set_run_config(AxisConfig(controller_type="sifoflc", swap_blend_time=0.0))
    assert law.step(level, 0.0, 0.2) == ref.step(level, 0.0, 0.2)


def test_swap_back_within_one_boundary_changes_nothing_and_chained_swaps_continue():
    law, ref = _cascade("sifoflc"), _cascade("sifoflc")
    for k in range(200):
        _run(law, k)
        _run(ref, k)
    law.set_run_config(dataclasses.replace(law.cfg, controller_type="fopid"))
    law.set_run_config(dataclasses.replace(law.cfg, controller_type="sifoflc"))
    for k in range(200, 240):
        meas, z_ref = _dive(k)
        assert law.step(meas, z_ref, 0.0) == ref.step(meas, z_ref, 0.0)  # bit-identical
    law.set_run_config(dataclasses.replace(law.cfg, controller_type="ts_flc"))
    _run(law, 240)
    before = law.output
    law.set_run_config(dataclasses.replace(law.cfg, controller_type="fopid"))  # mid-blend
    prev = before
    for k in range(241, 300):
        meas, z_ref = _dive(k)
        out = law.step(meas, z_ref, 0.0)
        assert abs(out - prev) < DEG
        prev = out


def test_prime_mode_is_bumpless_too():
    law = _cascade("ts_flc", swap_init="prime")
    for k in range(300):
        _run(law, k)
    prev = law.output
    law.set_run_config(dataclasses.replace(law.cfg, controller_type="sifoflc"))
    for k in range(300, 400):
        out = _run(law, k)
        assert abs(out - prev) < DEG
        prev = out


def test_a_type_is_complete_only_with_every_gain_of_every_stage():
    """One field per stage does not make a set: FOPID needs kp, ki, kd, lam and mu everywhere."""
    fopid = ("kp", "ki", "kd", "lam", "mu")
    stages = ("cascade_depth", "cascade_pitch")
    one_each = {"cascade_depth.fopid.kp", "cascade_pitch.fopid.kp"}
    assert missing_fields(stages, "fopid", one_each) == dict.fromkeys(stages, fopid[1:])
    full = {f"{s}.fopid.{f}" for s in stages for f in fopid}
    assert missing_fields(stages, "fopid", full) == {}
    assert missing_fields(stages, "fopid", full - {"cascade_pitch.fopid.mu"}) == {
        "cascade_pitch": ("mu",)
    }
    assert missing_fields(("heading",), "sifoflc", {"heading.sifoflc.r"}) == {"heading": ("alpha",)}
    assert missing_fields(("depth",), "ts_flc", {"depth.ts_flc.r"}) == {}  # k_e, k_edot: real
    reason = refusal("fopid", missing_fields(stages, "fopid", one_each))
    assert "'fopid' refused" in reason and "placeholders" in reason
    assert "cascade_depth.fopid.{ki, kd, lam, mu}" in reason
    assert "--params-file auv_control_node/params/fopid_cascade.yaml" in reason
    direct = refusal("ts_flc", {"depth": ("r",)}, structure="direct")
    assert "params/ts_flc.yaml" in direct


def test_a_swap_waits_for_the_next_valid_step():
    """A held (non-finite) tick neither steps the law nor consumes the swap."""
    law, ref = _cascade("ts_flc"), _cascade("ts_flc")
    for k in range(100):
        _run(law, k)
        _run(ref, k)
    law.set_run_config(dataclasses.replace(law.cfg, controller_type="sifoflc"))
    held = law.step(Measurement(psi=0.0, z=math.nan, theta=0.0), 1.0, 0.0)
    assert held == ref.output and law.held == 1
    assert _run(law, 100) == pytest.approx(_run(ref, 100), abs=1e-12)  # the swap tick
    assert _run(law, 101) != _run(ref, 101)  # now blending towards the SIFOFLC
