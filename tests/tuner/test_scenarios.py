"""Off-nominal scenarios as data (tuner.scenarios): packaged sets, strict reading, references,
what a scenario does to a mission and to the simulator's parameters."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from auv_sim_node.vehicle import load_vehicle
from tuner.mission import MissionSpec
from tuner.robustness import HYDRODYNAMIC, perturb_vehicle
from tuner.scenarios import (
    PACKAGED_SETS,
    ScenarioError,
    load_scenario_set,
    parse_scenarios,
    resolve,
    resolve_one,
    scenario_run_overrides,
)


def _text(body: str) -> str:
    return f"source: a test\nscenarios:\n{body}"


def test_packaged_sets_load_and_held_out_is_apart_from_training():
    sets = {name: load_scenario_set(name) for name in PACKAGED_SETS}
    training, held = sets["training"], sets["held_out"]
    assert len(training.scenarios) == 8 and len(held.scenarios) == 8
    assert sets["nominal"].scenarios[0].nominal
    seeds = {
        name: {s.sensors.seed for s in ss.scenarios if s.sensors is not None}
        for name, ss in (("training", training), ("held_out", held))
    }
    assert seeds["training"].isdisjoint(seeds["held_out"])
    coef = {ss.name: {s.factors for s in ss.scenarios if s.factors} for ss in (training, held)}
    assert coef["training"].isdisjoint(coef["held_out"])  # other draws
    currents = {ss.name: {dict(s.physics).get("current_ned") for s in ss.scenarios} - {None}
                for ss in (training, held)}  # fmt: skip
    assert currents["training"].isdisjoint(currents["held_out"])  # other directions
    assert held.get("ballast_thesis").physics == (("ballast", "thesis"),)
    assert training.digest() != held.digest()


def test_a_draw_is_the_robustness_draw_and_respects_the_vehicle_bounds():
    sc = parse_scenarios(
        _text("  a:\n    coefficients:\n      draw: {spread: 0.2, seed: 7}\n"), where="x.yaml"
    ).get("a")
    expected = perturb_vehicle(load_vehicle(), 0.2, np.random.default_rng(7))
    assert sc.vehicle() == expected  # through the vehicle file's own parser, bit for bit
    assert {n for n, _ in sc.factors} == set(HYDRODYNAMIC)
    with pytest.raises(ScenarioError, match=r"bad.yaml: scenarios.b.coefficients.*'Xuu'.*bounds"):
        parse_scenarios(
            _text("  b:\n    coefficients:\n      scale: {Xuu: -1.0}\n"), where="bad.yaml"
        )


@pytest.mark.parametrize(
    ("body", "match"),
    [
        ("  a: {}\n  a: {}\n", "duplicate key 'a'"),
        ("  a:\n    wind: 3\n", r"scenarios.a: unknown key\(s\) wind"),
        ("  a:\n    physics: {dt: 0.02}\n", r"scenarios.a.physics: unknown key\(s\) dt"),
        ("  a:\n    physics: {ballast: heavy}\n", r"scenarios.a.physics.*ballast"),
        ("  a:\n    sensors: {depth_noise: -1.0}\n", r"scenarios.a.sensors.*depth_noise"),
        ("  a:\n    current: {speed: 0.3}\n", r"scenarios.a.current: expected"),
        ("  a:\n    coefficients:\n      scale: {W: 2.0}\n", r"scale.W: not a hydrodynamic"),
        ("  a b: {}\n", r"scenarios.a b: a name of letters"),
    ],
)
def test_errors_name_the_file_and_the_key(body: str, match: str):
    with pytest.raises(ScenarioError, match=match) as info:
        parse_scenarios(_text(body), where="my_set.yaml")
    assert "my_set.yaml" in str(info.value)


def test_references_sets_names_and_files(tmp_path: Path):
    assert [s.name for s in resolve("training")][:2] == ["nominal", "ballast_thesis"]
    assert resolve_one("held_out:fins_slow").source.endswith("held_out.yaml")
    assert resolve_one("noise_latency").name == "noise_latency"  # a packaged scenario's name
    f = tmp_path / "mine.yaml"
    f.write_text(_text("  deep:\n    physics: {initial_depth: 5.0}\n  x: {}\n"))
    assert resolve_one(f"{f}:deep").physics == (("initial_depth", 5.0),)
    with pytest.raises(ScenarioError, match="names 2 scenarios"):
        resolve_one(str(f))
    with pytest.raises(ScenarioError, match="not a packaged set"):
        resolve("no_such_thing")


def test_a_scenario_changes_the_mission_and_the_simulator_parameters(tmp_path: Path):
    sc = resolve_one("held_out:coefficients_noise_225")
    spec = sc.apply(MissionSpec())
    north, east, down = spec.physics.current_ned
    assert math.hypot(north, east) == pytest.approx(0.3) and down == 0.0
    assert spec.sensors is not None and spec.sensors.seed == 31
    assert spec.vehicle is not None and spec.vehicle != load_vehicle()
    assert dataclasses.replace(spec.physics, current_ned=(0.0, 0.0, 0.0)) == MissionSpec().physics
    over = scenario_run_overrides(sc, tmp_path)
    assert over["auv_sim.current_ned"] == list(spec.physics.current_ned)
    assert over["auv_sim.sensors.depth_noise"] == 0.03 and over["auv_sim.sensors.seed"] == 31
    assert load_vehicle(over["auv_sim.vehicle_file"]) == spec.vehicle  # the graph's copy
    record = json.loads(over["recorder.run_metadata"])
    assert record["scenario"] == sc.name and json.loads(record["scenario_spec"]) == json.loads(
        json.dumps(sc.to_dict())
    )
    assert resolve_one("nominal").apply(spec) is spec  # nominal changes nothing
