"""Open-loop replay on real nodes: the main job's bag (20 s, composed mode) through the same
SIFOFLC set gives back every recorded fin command bit for bit; through the FOPID working set the
scored command difference is non-zero and equals the one computed from the two bags with the
rosbags reader; bad input is one error line."""

from __future__ import annotations

import json
import math
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import next_domain_id

from auv_launch import load_description
from auv_launch.launch import launch
from auv_score.replay import compare_replay
from tuner.replay import replay

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
GRAPH = ROOT / "auv_launch" / "graphs" / "spiral_dive.yaml"
FOPID = ROOT / "auv_control_node" / "params" / "fopid_cascade.yaml"
END = 20.0
COMMANDS = {"rudder": "/fins/rudder_cmd", "stern": "/fins/stern_cmd"}


@pytest.fixture(scope="module")
def main_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The main job's graph (SIFOFLC working set), 20 s, composed mode."""
    run = tmp_path_factory.mktemp("main_job")
    result = launch(
        load_description(GRAPH), mode="composed", run_dir=run, timeout=120,
        overrides={"auv_sim.end_time": END}, domain_id=next_domain_id(),
    )  # fmt: skip
    assert result.ok, result.message
    return run / "spiral_dive.mcap"


def _raw(bag: Path, topics: list[str]) -> dict[str, dict[int, bytes]]:
    """``{topic: {header stamp [ns]: raw bytes}}`` with the rosbags reader (first per stamp)."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    out: dict[str, dict[int, bytes]] = {t: {} for t in topics}
    ts = get_typestore(Stores.ROS2_JAZZY)
    with AnyReader([bag], default_typestore=ts) as reader:
        conns = [c for c in reader.connections if c.topic in topics]
        for conn, _, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            out[conn.topic].setdefault(stamp, bytes(raw))
    return out


def _positions(bag: Path, topics: list[str]) -> dict[str, dict[int, float]]:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    out: dict[str, dict[int, float]] = {t: {} for t in topics}
    with AnyReader([bag], default_typestore=ts) as reader:
        conns = [c for c in reader.connections if c.topic in topics]
        for conn, _, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            out[conn.topic].setdefault(stamp, float(msg.position[0]))
    return out


def _bits(value: float) -> bytes:
    return struct.pack("<d", value)


def test_the_same_set_reproduces_every_recorded_command_bit_for_bit(main_bag, tmp_path, capfd):
    out = tmp_path / "same.mcap"
    code = replay(bag=str(main_bag), controller="sifoflc", output=str(out),
                  domain_id=next_domain_id())  # fmt: skip
    assert code == 0, capfd.readouterr().err
    recorded = _raw(main_bag, list(COMMANDS.values()))
    replayed = _raw(out, [f"/replay{t}" for t in COMMANDS.values()])
    for topic in COMMANDS.values():
        assert len(recorded[topic]) == 401
        assert replayed[f"/replay{topic}"] == recorded[topic], topic
    copy = _raw(out, ["/odom_ned"])["/odom_ned"]
    assert copy == _raw(main_bag, ["/odom_ned"])["/odom_ned"]  # the source beside them
    comparison = compare_replay(out)
    assert comparison is not None and comparison.state == "finished"
    assert all(f.bit_for_bit and f.rms_deg == 0.0 for f in comparison.fins)
    printed = capfd.readouterr().out
    assert "rudder  401 ticks (bit for bit)" in printed and "source run: fitness" in printed


def test_the_nodes_of_a_graph_description_replay_too(main_bag, tmp_path, capfd):
    """``--graph``: the main job's own description (every controller type's file loaded, the
    simulator, guidance and recorder left out) gives the same commands."""
    out = tmp_path / "graph.mcap"
    code = replay(bag=str(main_bag), graph=str(GRAPH), output=str(out), domain_id=next_domain_id())
    assert code == 0, capfd.readouterr().err
    assert "heading_controller, depth_controller, composed mode" in capfd.readouterr().err
    comparison = compare_replay(out)
    assert comparison is not None and [f.bit_for_bit for f in comparison.fins] == [True, True]


def test_the_fopid_set_differs_as_the_two_bags_say(main_bag, tmp_path):
    out = tmp_path / "fopid.mcap"
    res = subprocess.run(
        [sys.executable, "-m", "tuner", "replay", str(main_bag), "--controller", "fopid",
         "--params", str(FOPID), "--out", str(out), "--mode", "process", "--json",
         "--threshold", "0.5", "--domain-id", str(next_domain_id())],
        capture_output=True, text=True, timeout=120, cwd=ROOT,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    fins = {f["fin"]: f for f in json.loads(res.stdout)["replay"]["fins"]}
    recorded = _positions(main_bag, list(COMMANDS.values()))
    replayed = _positions(out, [f"/replay{t}" for t in COMMANDS.values()])
    for fin, topic in COMMANDS.items():
        stamps = sorted(recorded[topic])
        assert sorted(replayed[f"/replay{topic}"]) == stamps
        diff = np.array([replayed[f"/replay{topic}"][s] - recorded[topic][s] for s in stamps])
        rms, peak = np.degrees(np.sqrt(np.mean(diff**2))), np.degrees(np.max(np.abs(diff)))
        above = np.count_nonzero(np.abs(diff) > math.radians(0.5)) * 0.05
        got = fins[fin]
        assert got["rms_deg"] > 0.1 and not got["bit_for_bit"]
        assert got["rms_deg"] == pytest.approx(rms, rel=1e-12)
        assert got["max_deg"] == pytest.approx(peak, rel=1e-12)
        assert got["above_s"] == pytest.approx(above, rel=1e-12)
        same = [_bits(replayed[f"/replay{topic}"][s]) == _bits(recorded[topic][s]) for s in stamps]
        assert got["ticks"] == len(stamps) and got["identical"] == sum(same)
    score = subprocess.run(
        [sys.executable, "-m", "auv_score", str(out), "--json"],
        capture_output=True, text=True, timeout=60, cwd=ROOT,
    )  # fmt: skip
    assert score.returncode == 0, score.stderr
    row = json.loads(score.stdout)[0]
    assert row["summary"]["fitness"] > 0  # the source run's Eq. 12 score beside the replay
    assert {f["fin"]: f["rms_deg"] for f in row["replay"]["fins"]} == pytest.approx(
        {fin: fins[fin]["rms_deg"] for fin in fins}
    )


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["no_such.mcap"], "no_such.mcap: no such bag file or directory"),
        (["{bag}", "--graph", str(GRAPH), "--node", "nobody"], "no node 'nobody'"),
        (["{bag}", "--threshold", "0"], "'0' must be a finite number > 0"),
    ],
)
def test_bad_replay_input_is_one_error_line(main_bag, args, match):
    argv = [a.replace("{bag}", str(main_bag)) for a in args]
    res = subprocess.run(
        [sys.executable, "-m", "tuner", "replay", *argv],
        capture_output=True, text=True, timeout=60, cwd=ROOT,
    )  # fmt: skip
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert lines[0].startswith("error: ") and match in lines[0]
