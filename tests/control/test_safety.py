"""No unsafe gains at runtime (auv_control_node.safety) and bumpless retunes (axis): the plant
file is the model, the shipped sets pass, zero / unstable changes are refused, the override
applies them, and a retune of an integrating law keeps its integral share."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import tuner.mission as mission
from auv_control_node.axis import AxisController
from auv_control_node.paramfile import packaged_param_file
from auv_control_node.registry import CONTROLLER_TYPES
from auv_control_node.safety import MIN_MODULUS_MARGIN, check_axis, review
from tuner.mission import axis_setup_from_files
from tuner.plant_model import packaged_path, text

PARAMS = packaged_param_file("sifoflc").parent
TUNED = Path(__file__).resolve().parents[2] / "docs" / "stability_output" / "study_tuning_params"
T_RETUNE, H = 100.0, 0.05


def _law(axis: str, *files: Path, **run: Any) -> AxisController:
    setup = axis_setup_from_files(*files, **run)
    return AxisController(axis, setup.cfg, setup.params)


def _sets() -> list[tuple[str, tuple[Path, ...]]]:
    out = []
    for t in CONTROLLER_TYPES:
        work = PARAMS / f"{t}_cascade.yaml"
        out += [(f"{t} working", (work,)), (f"{t} aided", (work, PARAMS / "aids_water.yaml"))]
        for a in ("none", "aids"):
            aids = (PARAMS / "aids.yaml",) if a == "aids" else ()
            out.append((f"{t} tuned {a}", (work, *aids, TUNED / f"{t}_cascade_{a}_best.yaml")))
    return out


def test_the_plant_file_is_the_model_regenerated():
    assert packaged_path().read_text(encoding="utf-8") == text()


def test_the_sampled_plant_is_scipys_zero_order_hold():
    from scipy.linalg import expm

    from auv_control_node.closed_loop import zoh
    from auv_control_node.safety import load_plant

    for p in load_plant():
        for a, b in ((p.a_lon, p.b_lon), (p.a_lat, p.b_lat)):
            for h in (0.01, 0.05, 1.0):
                big = np.zeros((a.shape[0] + 1, a.shape[0] + 1))
                big[:-1, :-1], big[:-1, -1:] = a, b
                ref = expm(big * h)
                ad, bd = zoh(a, b, h)
                np.testing.assert_allclose(ad, ref[:-1, :-1], rtol=1e-12, atol=1e-13)
                np.testing.assert_allclose(bd, ref[:-1, -1:], rtol=1e-12, atol=1e-13)


@pytest.mark.parametrize(("name", "files"), _sets(), ids=[n for n, _ in _sets()])
def test_every_shipped_and_tuned_set_passes_at_the_cruise(name: str, files: tuple[Path, ...]):
    for axis in ("heading", "depth"):
        law = _law(axis, *files)
        stages = {s: (law.active_type, law.config_of(s, law.active_type), law.integral_config(s))
                  for s in law.stages}  # fmt: skip
        check = check_axis(axis, law.cfg.structure if axis == "depth" else "direct", stages, H)
        assert check.safe, (name, axis, check.reason)
        assert check.modulus_margin >= 0.11 > MIN_MODULUS_MARGIN


def test_zero_and_near_zero_gains_are_refused_with_a_reason():
    law = _law("heading", PARAMS / "fopid_cascade.yaml")
    zero = review(law, {"heading.fopid.kp": 0.0, "heading.fopid.ki": 0.0, "heading.fopid.kd": 0.0})
    assert not zero.accepted and "near-zero gains in heading" in zero.reason
    assert "uncontrolled" in zero.reason and "unsafe_gains" in zero.reason
    tiny = review(law, {"heading.fopid.kp": 1e-5, "heading.fopid.ki": 0.0, "heading.fopid.kd": 0.0})
    assert not tiny.accepted and "near-zero" in tiny.reason
    ts = _law("heading", PARAMS / "ts_flc_cascade.yaml")
    assert "near-zero" in review(ts, {"heading.ts_flc.r": 0.0}).reason
    assert review(law, {"heading.ts_flc.r": 0.0}).accepted  # not the law that flies
    assert review(law, {"heading.fopid.kp": 7.5, "heading.fopid.kd": 1.0}).accepted


def test_an_unstable_retune_or_swap_is_refused_and_the_override_applies_it():
    law = _law("heading", PARAMS / "sifoflc_cascade.yaml", PARAMS / "fopid_cascade.yaml")
    hot = review(law, {"heading.fopid.kp": 300.0})
    assert not hot.accepted and "would be unstable at 1.5436 m/s" in hot.reason
    paper = review(law, {"controller_type": "sifoflc", "heading.sifoflc.r": 150.0,
                         "heading.sifoflc.alpha": 1.5})  # fmt: skip
    assert not paper.accepted and "sifoflc on the heading axis refused" in paper.reason
    depth = _law("depth", PARAMS / "sifoflc_cascade.yaml")
    flip = review(depth, {"cascade_pitch.sifoflc.r": 1.2})  # the wrong sign: unstable
    assert not flip.accepted and "depth closed loop would be unstable" in flip.reason
    expert = review(law, {"heading.fopid.kp": 300.0, "unsafe_gains": True})
    assert expert.accepted and expert.overridden and "unstable" in expert.reason


def _retune_mission(monkeypatch: pytest.MonkeyPatch, changes: dict[str, float], **run: Any):
    files = [PARAMS / "fopid_cascade.yaml"]
    setup = mission.axis_setup_from_files(*files, **run)
    spec = mission.MissionSpec(heading=setup, depth=setup, end_time=T_RETUNE + 10.0)

    class RetuneAt(AxisController):
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            self.steps = 0

        def step(self, *args: Any, **kwargs: Any) -> float:
            if self.axis == "heading" and self.steps == round(T_RETUNE / H):
                cfg = self.config_of("heading", "fopid")
                self.retune("heading", "fopid", dataclasses.replace(cfg, **changes))
            self.steps += 1
            return super().step(*args, **kwargs)

    monkeypatch.setattr(mission, "AxisController", RetuneAt)
    return mission.run_mission(spec)


def test_a_retune_of_an_integrating_law_keeps_its_integral_share(monkeypatch):
    rec = _retune_mission(monkeypatch, {"kp": 7.5, "kd": 1.0})
    k = round(T_RETUNE / H)
    steady = np.abs(np.diff(rec.rudder[round(50.0 / H) : k]))
    p99 = float(np.percentile(steady, 99))
    assert abs(rec.rudder[k] - rec.rudder[k - 1]) <= p99
    assert np.max(np.abs(np.diff(rec.rudder[k - 1 : k + 20]))) <= 2.0 * p99
    hard = _retune_mission(monkeypatch, {"kp": 7.5, "kd": 1.0}, swap_blend_time=0.0)
    assert abs(hard.rudder[k] - hard.rudder[k - 1]) > 10.0 * p99  # the integral share lost
    assert math.degrees(abs(hard.rudder[k - 1])) > 1.0
