"""Every ordered pair of controller types swapped mid-dive in the pure tick loop of the graph.

``tuner.mission.run_mission`` with both axes given the three shipped cascade files (the active
type's last) and one ``controller_type`` change at t = 100 s, applied before that tick's step as
the node applies it. Bounds: the fin moves <= 1 deg at the swap tick (measured: <= 0.002 deg,
``python -m auv_studies.swaps``), no fin at the 13.8 deg limit in the 10 s after (measured max |fin|
0.74 deg), pitch within 6 deg (measured peak 4.24 deg; 3.97 deg before the swap), depth error
below 0.15 m (measured 0.083 m). Before the bumpless transfer: 12.5 deg rudder and 13-14 deg stern
jumps, the stern at the limit for 1.1 s, pitch 15.8 deg after a swap to FOPID.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from typing import Any

import numpy as np
import pytest

import tuner.mission as mission
from auv_contract.interface import FIN_LIMIT_DEFAULT
from auv_control_node.axis import AxisController
from auv_control_node.registry import CONTROLLER_TYPES
from auv_studies.missions import param_file

T_SWAP, WINDOW, H = 100.0, 10.0, 0.05


def _swap_mission(monkeypatch: pytest.MonkeyPatch, first: str, second: str, **run: Any):
    files = [param_file(f"{t}_cascade") for t in CONTROLLER_TYPES if t != first]
    files.append(param_file(f"{first}_cascade"))
    setup = mission.axis_setup_from_files(*files, **run)
    spec = mission.MissionSpec(heading=setup, depth=setup, end_time=T_SWAP + WINDOW)

    class SwapAt(AxisController):
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            self.steps = 0

        def step(self, *args: Any, **kwargs: Any) -> float:
            if self.steps == round(T_SWAP / self.cfg.control_period):
                self.set_run_config(dataclasses.replace(self.cfg, controller_type=second))
            self.steps += 1
            return super().step(*args, **kwargs)

    monkeypatch.setattr(mission, "AxisController", SwapAt)
    return mission.run_mission(spec)


@pytest.mark.parametrize(("first", "second"), list(itertools.permutations(CONTROLLER_TYPES, 2)))
def test_swap_mid_dive_is_bumpless_and_safe(monkeypatch, first, second):
    rec = _swap_mission(monkeypatch, first, second)
    assert not rec.diverged
    k = round(T_SWAP / H)
    after = slice(k, k + round(WINDOW / H))
    for fin in (rec.rudder, rec.stern):
        assert abs(fin[k] - fin[k - 1]) <= math.radians(1.0)
        assert np.max(np.abs(fin[after])) < FIN_LIMIT_DEFAULT - 1e-6
        assert np.max(np.abs(np.diff(fin[k - 1 : k + round(WINDOW / H)]))) <= math.radians(1.0)
    assert np.degrees(np.max(np.abs(rec.state[after, 4]))) < 6.0
    assert np.max(np.abs(rec.depth_ref[k:] - rec.state[k:, 2])) < 0.15


def test_without_the_transfer_the_same_swap_saturates(monkeypatch):
    """swap_blend_time = 0 (hard switch): SIFOFLC -> FOPID drives the stern to the limit."""
    rec = _swap_mission(monkeypatch, "sifoflc", "fopid", swap_blend_time=0.0)
    k = round(T_SWAP / H)
    assert abs(rec.stern[k] - rec.stern[k - 1]) > math.radians(10.0)
    assert np.max(np.abs(rec.stern[k : k + round(WINDOW / H)])) >= FIN_LIMIT_DEFAULT - 1e-6
