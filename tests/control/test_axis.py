"""One control axis as the nodes run it: signs, NaN hold, swap, retune, cascade."""

from __future__ import annotations

import math

import pytest

from auv_contract.errors import ConfigError
from auv_control_node.axis import AxisConfig, AxisController, Measurement

LEVEL = Measurement(psi=0.0, z=0.0, theta=0.0)
SMALL = {"sifoflc": {"r": 0.01}}


def test_heading_sign_turns_towards_the_reference():
    law = AxisController("heading", AxisConfig(), {"heading": SMALL})
    rudder = law.step(LEVEL, 0.0, 0.1)  # reference 0.1 rad to starboard
    assert rudder < 0.0  # Prestero: negative rudder turns the nose to starboard


def test_direct_depth_sign_dives_when_too_shallow():
    law = AxisController("depth", AxisConfig(), {"depth": {"sifoflc": {"r": -0.01}}})
    assert law.step(LEVEL, 1.0, 0.0) > 0.0  # positive stern plane: nose down


def test_cascade_commands_nose_down_pitch_and_stern_when_too_shallow():
    params = {"cascade_depth": {"sifoflc": {"r": -0.1}}, "cascade_pitch": {"sifoflc": {"r": -0.1}}}
    law = AxisController("depth", AxisConfig(structure="cascade"), params)
    stern = law.step(LEVEL, 1.0, 0.0)
    assert law.pitch_command < 0.0 and stern > 0.0
    assert abs(law.pitch_command) <= AxisConfig().pitch_limit


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_nan_measurement_or_reference_holds_the_output(bad):
    law = AxisController("heading", AxisConfig(), {"heading": SMALL})
    first = law.step(LEVEL, 0.0, 0.05)
    assert law.step(Measurement(psi=bad, z=0.0, theta=0.0), 0.0, 0.05) == first
    assert law.step(LEVEL, 0.0, bad) == first
    assert law.held == 2


def test_structure_cannot_change_and_unknown_axis_is_refused():
    law = AxisController("depth", AxisConfig(), {})
    with pytest.raises(ConfigError, match="cannot change during a run"):
        law.set_run_config(AxisConfig(structure="cascade"))
    with pytest.raises(ConfigError, match="axis = 'roll'"):
        AxisController("roll", AxisConfig(), {})
    with pytest.raises(ConfigError, match="stage 'cascade_pitch' is not used"):
        law.retune("cascade_pitch", "sifoflc", {})
