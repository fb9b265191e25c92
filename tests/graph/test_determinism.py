"""Determinism: a graph run equals the plain-loop run of the same cores, and two graph runs give
bags with identical message payloads."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from auv_bag import open_bag
from auv_control_node.paramfile import packaged_param_file
from auv_launch import load_description
from auv_launch.launch import launch
from auv_score.bagdata import load_run
from tuner.mission import MissionSpec, axis_setup_from_files, run_mission

pytestmark = pytest.mark.graph

GRAPH = Path(__file__).resolve().parents[2] / "auv_launch" / "graphs" / "spiral_dive.yaml"
END = 20.0


def _graph_run(tmp: Path, mode: str) -> Path:
    result = launch(
        load_description(GRAPH),
        mode=mode,
        run_dir=tmp,
        overrides={"auv_sim.end_time": END},
        timeout=120,
    )
    assert result.ok, result.message
    return tmp / "spiral_dive.mcap"


def _payloads(bag: Path) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    reader = open_bag(bag)
    for msg in reader.messages():
        if msg.topic not in ("/sim/status", "/diagnostics"):  # wall-clock dependent counters
            out.setdefault(msg.topic, []).append((msg.log_time_ns, bytes(msg.data)))
    return out


@pytest.mark.parametrize("mode", ["composed", "process"])
def test_graph_trajectory_equals_plain_loop(tmp_path: Path, mode: str):
    run = load_run(_graph_run(tmp_path, mode))
    f = packaged_param_file("sifoflc").with_name("sifoflc_cascade.yaml")  # the graph's default
    ref = run_mission(
        MissionSpec(heading=axis_setup_from_files(f), depth=axis_setup_from_files(f), end_time=END)
    )
    assert run.t.shape == ref.t.shape == (401,)
    assert np.array_equal(
        run.state[:, [0, 1, 2, 6, 7, 8, 9, 10, 11]], ref.state[:, [0, 1, 2, 6, 7, 8, 9, 10, 11]]
    )
    assert np.allclose(run.state[:, 3:6], ref.state[:, 3:6], atol=1e-12, rtol=0)
    assert np.array_equal(run.stern[:-1], ref.stern[:-1])
    assert np.array_equal(run.rudder[:-1], ref.rudder[:-1])


def test_two_graph_runs_give_identical_payloads(tmp_path: Path):
    a = _payloads(_graph_run(tmp_path / "a", "composed"))
    b = _payloads(_graph_run(tmp_path / "b", "process"))
    assert sorted(a) == sorted(b)
    assert len(a["/odom_ned"]) == 401
    for topic in a:
        if topic == "/clock":  # best effort by design (ClockQoS): a sample may be dropped
            same = dict(a[topic]).keys() & dict(b[topic]).keys()
            assert len(same) > 300
            assert all(dict(a[topic])[k] == dict(b[topic])[k] for k in same)
            continue
        assert a[topic] == b[topic], topic


def test_graph_with_the_structural_aids_equals_plain_loop(tmp_path: Path):
    """Feed-forward (reference rates, measured speed) and integral paths take the same values
    on the nodes as in the plain loop: the node path of the aids is the core's."""
    params = Path(__file__).resolve().parents[2] / "auv_control_node" / "params"
    files = [params / "sifoflc_cascade.yaml", params / "aids.yaml"]
    desc = load_description(GRAPH)
    for node in ("heading_controller", "depth_controller"):
        desc = desc.with_param_files(node, files)
    result = launch(
        desc, mode="composed", run_dir=tmp_path, overrides={"auv_sim.end_time": END}, timeout=120
    )
    assert result.ok, result.message
    run = load_run(tmp_path / "spiral_dive.mcap")
    spec = MissionSpec(
        heading=axis_setup_from_files(*files), depth=axis_setup_from_files(*files), end_time=END
    )
    ref = run_mission(spec)
    assert spec.depth.cfg.feedforward and "integral" in spec.depth.params["cascade_depth"]
    assert np.array_equal(run.state[:, [0, 1, 2, 6, 7, 8]], ref.state[:, [0, 1, 2, 6, 7, 8]])
    assert np.array_equal(run.stern[:-1], ref.stern[:-1])
    assert np.array_equal(run.rudder[:-1], ref.rudder[:-1])
