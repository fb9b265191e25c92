"""The spiral-dive references (paper Sect. 4): ramps, rates, hold, unwrapped yaw."""

from __future__ import annotations

import math

import pytest

from auv_contract.errors import ConfigError
from guidance_node.profiles import GuidanceConfig, Ramp, SpiralReference


@pytest.mark.parametrize(
    ("t", "depth", "yaw_deg"),
    [
        (0.0, 0.0, 0.0),
        (75.0, 7.5, 180.0),
        (150.0, 15.0, 360.0),
        (300.0, 30.0, 720.0),
        (400.0, 30.0, 720.0),
    ],
)
def test_paper_mission_ramps(t, depth, yaw_deg):
    ref = SpiralReference(GuidanceConfig()).at(t)
    assert ref.depth == pytest.approx(depth)
    assert math.degrees(ref.yaw) == pytest.approx(yaw_deg)  # unwrapped: 720 deg, not 0


def test_rates_are_the_ramp_slopes_and_zero_in_the_hold():
    guide = SpiralReference(GuidanceConfig())
    assert guide.at(10.0).depth_rate == pytest.approx(0.1)
    assert math.degrees(guide.at(10.0).yaw_rate) == pytest.approx(2.4)
    assert guide.at(300.0).depth_rate == 0.0 and guide.at(350.0).yaw_rate == 0.0


def test_ramp_start_and_step():
    ramp = Ramp(start=5.0, end=10.0, t0=20.0, duration=10.0)
    assert (ramp.value(0.0), ramp.value(25.0), ramp.value(40.0)) == (5.0, 7.5, 10.0)
    step = Ramp(start=0.0, end=3.0, t0=1.0, duration=0.0)
    assert (step.value(1.0), step.value(1.0 + 1e-9)) == (0.0, 3.0)


def test_bad_guidance_values_are_refused():
    with pytest.raises(ConfigError, match=r"depth_ramp_duration = -1.0 s is outside"):
        GuidanceConfig(depth_ramp_duration=-1.0)
