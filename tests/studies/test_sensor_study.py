"""The tuner's mission engine applies the simulator's sensors.* options (overrides or the graph
file), and the sensor study's helpers (conditions, overrides, aggregation, table)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest
import yaml

from auv_contract.yamlfile import read_yaml
from auv_score.summary import summarize
from auv_sim_node.sensors import SensorConfig
from auv_studies import sensor_runs as st
from auv_studies.missions import param_file
from tuner.mission import MissionSpec, axis_setup_from_files, run_mission
from tuner.search import EvaluationOptions, EvaluationTask, evaluate

GRAPH = Path(__file__).resolve().parents[2] / "auv_launch" / "graphs" / "spiral_dive.yaml"
END = 12.0
CFG = SensorConfig(depth_noise=0.03, yaw_noise=math.radians(0.5), seed=1)


def _fitness(tmp_path: Path, overrides: dict, graph: str = "") -> float:
    opts = EvaluationOptions(engine="mission", end_time=END, graph=graph)
    task = EvaluationTask(0, 0, (), {}, {"auv_sim.end_time": END, **overrides}, str(tmp_path),
                          opts)  # fmt: skip
    (rec,) = evaluate(task)
    assert rec.ok, rec.message
    return rec.fitness


def test_mission_engine_flies_the_simulators_sensor_options(tmp_path: Path):
    files = [param_file(f"{t}_cascade") for t in ("fopid", "ts_flc", "sifoflc")]  # the graph's
    spec = MissionSpec(heading=axis_setup_from_files(*files),
                       depth=axis_setup_from_files(*files), end_time=END)  # fmt: skip
    exact = summarize(run_mission(spec).to_run()).fitness
    noisy = summarize(run_mission(dataclasses.replace(spec, sensors=CFG)).to_run())
    assert _fitness(tmp_path, {}) == pytest.approx(exact, rel=1e-12)
    by_override = _fitness(tmp_path, st.sensor_overrides(CFG))
    assert by_override == pytest.approx(noisy.fitness, rel=1e-12) and by_override != exact
    desc = read_yaml(GRAPH)  # the same options in the graph file's simulator parameters
    desc["nodes"]["auv_sim"]["parameters"].update(
        {k.partition(".")[2]: v for k, v in st.sensor_overrides(CFG).items()}
    )
    variant = tmp_path / "noisy.yaml"
    variant.write_text(yaml.safe_dump(desc, sort_keys=False), encoding="utf-8")
    assert _fitness(tmp_path, {}, graph=str(variant)) == by_override


def test_sensor_overrides_name_only_the_options_that_are_on():
    assert st.sensor_overrides(SensorConfig()) == {}
    got = st.sensor_overrides(SensorConfig(depth_noise=0.02, rate_bias=(0.0, 0.1, 0.0), seed=5))
    assert got == {"auv_sim.sensors.depth_noise": 0.02,
                   "auv_sim.sensors.rate_bias": [0.0, 0.1, 0.0],
                   "auv_sim.sensors.seed": 5}  # fmt: skip


def test_conditions_seeds_aggregate_and_table():
    conds = st.study_conditions()
    names = [c.name for c in conds]
    assert names[0] == "exact" and "latency 2 tick (100 ms)" in names
    assert [c.random for c in conds if c.name.startswith("latency")] == [False, False]
    assert conds[1].with_seed(9).seed == 9 and conds[0].with_seed(9) is None
    runs = [
        st.SensorRun("s", "c", seed, d, 0.1, 1.0, 2.0, 0.5, 0.25, 10.0, False, 0.1)
        for seed, d in ((1, 0.2), (2, 0.4))
    ] + [st.SensorRun("s", "c", 3, math.nan, math.nan, 0, 0, 0, 0, math.nan, True, 0.1)]
    (agg,) = st.aggregate(runs)
    assert (agg.runs, agg.diverged) == (3, 1)
    assert agg.means["depth_rms_m"] == pytest.approx(0.3)
    assert agg.spread["depth_rms_m"] == pytest.approx(0.1)
    table = st.format_table([agg], spread=True).splitlines()
    assert table[2].startswith("| s | c | 3 | 1 | 0.3000 +- 0.1000 | 0.1000 +- 0.0000 |")
