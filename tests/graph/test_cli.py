"""The auv-tuner command line: the main job end to end, and scoring bad input without tracebacks."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.graph


def _tuner(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "tuner", *args], capture_output=True, text=True, timeout=300, cwd=cwd
    )


@pytest.fixture(scope="module")
def short_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("runs")
    res = _tuner(
        "run",
        "--mode",
        "composed",
        "--end-time",
        "10",
        "--out",
        str(out),
        "--name",
        "short",
        "--json",
        "--no-progress",
    )
    assert res.returncode == 0, res.stderr
    return out / "short", json.loads(res.stdout)


def test_run_records_summarizes_and_plots(short_run):
    folder, record = short_run
    assert record["graph_status"] == "finished"
    assert record["param_file"].endswith("sifoflc_robust.yaml")  # the robust set by default
    assert Path(record["bag"]).is_file()
    assert {Path(p).name for p in record["plots"]} == {
        "spiral_dive_trajectory.png",
        "spiral_dive_states.png",
        "spiral_dive_rates.png",
        "spiral_dive_fins.png",
        "spiral_dive_errors.png",
    }
    assert all(Path(p).stat().st_size > 10_000 for p in record["plots"])
    summary = record["summary"]
    assert summary["duration_s"] == pytest.approx(10.0)
    assert abs(summary["final_depth_error_m"]) < 0.5
    assert 1.4 < summary["cruise_speed_mps"] < 1.6
    assert set(summary["metrics"]) == {
        "p_vibration",
        "q_vibration",
        "r_vibration",
        "p_ts",
        "q_ts",
        "r_ts",
        "z_itae",
        "psi_itae",
    }
    assert json.loads((folder / "summary.json").read_text()) == record


def test_score_reads_our_bag_in_both_frame_conventions(short_run):
    folder, record = short_run
    ned = json.loads(_tuner("score", str(folder / "spiral_dive.mcap"), "--json").stdout)
    enu = json.loads(
        _tuner(
            "score",
            str(folder / "spiral_dive.mcap"),
            "--json",
            "--odom-topic",
            "/odom",
            "--frame",
            "enu",
        ).stdout
    )
    assert ned[0]["summary"]["fitness"] == pytest.approx(record["summary"]["fitness"])
    assert enu[0]["summary"]["fitness"] == pytest.approx(ned[0]["summary"]["fitness"], rel=1e-9)
    profile = json.loads(
        _tuner("score", str(folder / "spiral_dive.mcap"), "--json", "--no-reference-topic").stdout
    )
    assert profile[0]["references"] == "profile"
    assert profile[0]["summary"]["fitness"] == pytest.approx(ned[0]["summary"]["fitness"])


@pytest.mark.parametrize(
    ("content", "match"),
    [(b"", "empty"), (b"not an mcap file at all", "not an MCAP"), (None, "no such bag")],
)
def test_score_bad_input_is_a_clear_error(tmp_path: Path, content, match):
    bag = tmp_path / "bad.mcap"
    if content is not None:
        bag.write_bytes(content)
    res = _tuner("score", str(bag))
    assert res.returncode == 2
    assert "Traceback" not in res.stdout + res.stderr
    assert "error:" in res.stdout
    assert match.lower() in res.stdout.lower()


def test_score_missing_topic_is_a_clear_error(short_run):
    folder, _ = short_run
    res = _tuner("score", str(folder / "spiral_dive.mcap"), "--odom-topic", "/nav/odom")
    assert res.returncode == 2
    assert "no topic '/nav/odom'" in res.stdout and "Traceback" not in res.stderr


def test_run_rejects_a_missing_parameter_file(tmp_path: Path):
    res = _tuner("run", "--params", str(tmp_path / "nope.yaml"), "--out", str(tmp_path))
    assert res.returncode == 2
    assert "error:" in res.stderr and "nope.yaml" in res.stderr


def test_score_flags_a_truncated_bag_and_scores_what_it_holds(short_run, tmp_path: Path):
    folder, _ = short_run
    data = (folder / "spiral_dive.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * 0.7)])  # as if the recorder had been killed
    res = _tuner("score", str(cut), "--json", "--steady-window", "2")
    assert res.returncode == 2, res.stdout + res.stderr  # the lost tail is a gap
    (row,) = json.loads(res.stdout)
    assert row["summary"]["truncated"] is True
    assert 0.0 < row["summary"]["duration_s"] < 10.0
    (gap,) = row["gaps"]  # up to the run's end time, from the simulator's status in the bag
    assert gap["end_s"] == pytest.approx(10.0) and gap["start_s"] > row["summary"]["duration_s"]
    assert row["verdict"] is None  # the cut removed the records written on close
    res = _tuner("score", str(cut), "--steady-window", "2", "--allow-gaps")
    assert res.returncode == 0, res.stdout + res.stderr


def test_score_reads_a_bag_written_by_another_writer(short_run, tmp_path: Path):
    """Re-write our odometry with the rosbags library's writer (no references: the profile)."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from auv_bag import open_bag

    folder, record = short_run
    store = get_typestore(Stores.ROS2_JAZZY)
    out = tmp_path / "other_writer"
    with Writer(out, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection("/nav/odometry", "nav_msgs/msg/Odometry", typestore=store)
        for msg in open_bag(folder / "spiral_dive.mcap").messages(["/odom_ned"]):
            writer.write(conn, msg.log_time_ns, bytes(msg.data))
    res = _tuner("score", str(out), "--odom-topic", "/nav/odometry", "--json")
    assert res.returncode == 0, res.stdout + res.stderr
    row = json.loads(res.stdout)[0]
    assert row["references"] == "profile"
    assert row["summary"]["fitness"] == pytest.approx(record["summary"]["fitness"])


def test_score_with_a_reference_profile_file(short_run, tmp_path: Path):
    folder, _ = short_run
    bag = str(folder / "spiral_dive.mcap")
    paper = Path(__file__).resolve().parents[2] / "guidance_node" / "params" / "guidance.yaml"
    same = json.loads(
        _tuner("score", bag, "--json", "--no-reference-topic", "--profile", str(paper)).stdout
    )
    default = json.loads(_tuner("score", bag, "--json").stdout)
    assert same[0]["summary"]["fitness"] == pytest.approx(default[0]["summary"]["fitness"])
    shallow = tmp_path / "shallow.yaml"
    shallow.write_text("/**:\n  ros__parameters:\n    time_mode: lockstep\n    depth_end: 3.0\n")
    other = json.loads(
        _tuner("score", bag, "--json", "--no-reference-topic", "--profile", str(shallow)).stdout
    )
    assert other[0]["summary"]["final_depth_error_m"] < same[0]["summary"]["final_depth_error_m"]
    bad = tmp_path / "bad.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    depth_end: -50.0\n")
    res = _tuner("score", bag, "--profile", str(bad))
    assert res.returncode == 2 and "depth_end" in res.stderr and "Traceback" not in res.stderr


def test_fixed_layout_decoding_is_bit_identical_on_a_recorded_bag(short_run):
    """The fast path (fields straight from the CDR bytes) against the bag's own schema."""
    import numpy as np

    from auv_score.bagdata import load_run
    from auv_score.summary import summarize

    folder, record = short_run
    bag = folder / "spiral_dive.mcap"
    for topic, frame in (("/odom_ned", "ned"), ("/odom", "enu")):
        fast = load_run(bag, odom_topic=topic, frame=frame)
        slow = load_run(bag, odom_topic=topic, frame=frame, generic=True)
        assert fast.t.shape == (201,) and fast.reference_source == "/guidance/reference"
        for name in ("t", "state", "depth_ref", "yaw_ref", "rudder", "stern"):
            assert np.array_equal(getattr(fast, name), getattr(slow, name), equal_nan=True), name
        assert summarize(fast).fitness == summarize(slow).fitness
    assert summarize(load_run(bag)).fitness == record["summary"]["fitness"]


def test_score_reports_a_corrupt_chunk_with_its_time_span(short_run, tmp_path: Path):
    from mcap.reader import make_reader

    folder, _ = short_run
    bag = folder / "spiral_dive.mcap"
    with bag.open("rb") as stream:
        chunk = make_reader(stream).get_summary().chunk_indexes[4]
    data = bytearray(bag.read_bytes())
    data[chunk.chunk_start_offset + chunk.chunk_length // 2] ^= 0x04  # one bit inside the chunk
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(bytes(data))
    res = _tuner("score", str(broken))
    assert res.returncode == 2 and "Traceback" not in res.stdout + res.stderr
    start, end = chunk.message_start_time / 1e9, chunk.message_end_time / 1e9
    assert f"(log time {start:.3f} .. {end:.3f} s) is corrupt" in res.stdout


def _free_port() -> int:
    import socket

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def test_run_live_serves_foxglove_during_the_run(tmp_path: Path):
    """``run --live PORT`` (process mode): a Foxglove client connected during the run gets the
    vehicle's frames; the run records and summarizes as without it."""
    import time

    from foxglove_client import FoxgloveClient

    port = _free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "tuner", "run", "--live", str(port), "--end-time", "20",
         "--out", str(tmp_path), "--name", "live", "--no-plots", "--no-progress"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    client = None
    try:
        deadline = time.monotonic() + 60.0
        while client is None and proc.poll() is None and time.monotonic() < deadline:
            try:
                client = FoxgloveClient(f"ws://127.0.0.1:{port}", timeout=1.0)
            except OSError:
                time.sleep(0.05)
        assert client is not None, "the live view never answered"
        while client.channel("/tf") is None and time.monotonic() < deadline:
            time.sleep(0.01)
        client.subscribe(["/tf", "/tracking"])
        out, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        if client is not None:
            client.close()
    assert proc.returncode == 0, err
    assert f"live view: open ws://127.0.0.1:{port} in Foxglove" in err
    assert "start live_view pid" in (tmp_path / "live" / "launcher.log").read_text()
    layout = tmp_path / "live" / "foxglove_layout.json"
    assert f"Foxglove layout (import once): {layout}" in err
    assert json.loads(layout.read_text())["content"]["type"] == "split"
    assert client.received("/tf") and client.received("/tracking")
    assert "final depth error" in out


def test_run_live_on_a_busy_port_is_an_error_before_the_graph_starts(tmp_path: Path):
    import socket

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        res = _tuner("run", "--live", str(port), "--end-time", "10", "--out", str(tmp_path))
    assert res.returncode == 2
    assert f"error: cannot serve the live view on 127.0.0.1:{port}" in res.stderr
    assert "Traceback" not in res.stderr
    assert not any(tmp_path.iterdir())  # no run folder, no graph


def test_score_plot_writes_the_figures_of_any_bag(short_run, tmp_path: Path):
    folder, _ = short_run
    res = _tuner("score", str(folder / "spiral_dive.mcap"), "--plot", str(tmp_path / "figs"))
    assert res.returncode == 0, res.stderr
    stem = f"{folder.name}_spiral_dive"
    for figure in ("trajectory", "states", "rates", "fins", "errors"):
        png = tmp_path / "figs" / f"{stem}_{figure}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
        assert f"wrote {png}" in res.stderr


def test_run_reports_the_failing_nodes_own_error_line(tmp_path: Path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(  # a complete set with a run setting only the node checks
        "/**:\n  ros__parameters:\n    controller_type: sifoflc\n    control_period: 5.0\n"
        "    heading:\n      sifoflc: {alpha: 1.08, r: 131.02}\n"
        "    depth:\n      sifoflc: {alpha: 1.21, r: -102.5}\n"
    )
    res = _tuner(
        "run", "--params", str(bad), "--end-time", "10", "--out", str(tmp_path), "--no-plots",
        "--no-progress",
    )  # fmt: skip
    assert res.returncode == 4  # node_died
    assert re.search(r"required node '(heading|depth)_controller' exited with code 2", res.stderr)
    assert "control_period out of range" in res.stderr and "5.0" in res.stderr  # its own words
    assert "no topic" not in res.stderr and "Traceback" not in res.stderr


def test_score_flags_a_faulted_run(tmp_path: Path):
    """A depth controller that stops answering: the simulator faults (command timeout), the
    bag holds the record up to the fault, and ``score`` says so instead of a plain fitness."""
    from auv_launch import GraphStatus, NodeSpec, launch, load_description

    graph = Path(__file__).resolve().parents[2] / "auv_launch" / "graphs" / "spiral_dive.yaml"
    quitter = NodeSpec(
        name="quitter",
        cls="launcher_responder:LauncherResponder",
        script=Path(__file__).with_name("launcher_responder.py"),
        parameters={"stern": 0.0, "rudder": 0.0, "exit_after": 300},
        required=False,
    )
    desc = load_description(graph).without(["depth_controller", "heading_controller"])
    desc = desc.with_node(quitter)
    overrides = {
        "auv_sim.end_time": 60.0,
        "auv_sim.command_timeout": 0.5,
        "auv_sim.min_subscribers": 3,
        "auv_sim.rudder_source": "quitter",  # the one node that answers
        "auv_sim.stern_source": "quitter",
    }
    result = launch(desc, overrides=overrides, run_dir=tmp_path, timeout=120)
    assert result.status is GraphStatus.FAULT, result.message
    bag = tmp_path / "spiral_dive.mcap"
    res = _tuner("score", str(bag), "--json")
    assert res.returncode == 2, res.stderr  # refused: not a complete run
    (row,) = json.loads(res.stdout)
    status, verdict = row["run_status"], row["verdict"]
    assert status["state"] == "fault" and "timeout" in status["message"]
    assert verdict["state"] == "fault" and verdict["t"] == pytest.approx(15.0)
    assert "timeout" in verdict["reason"] and "launcher: fault" in verdict["reason"]
    launcher = json.loads((tmp_path / "spiral_dive.mcap.verdict.json").read_text())
    assert launcher["state"] == "fault" and launcher["source"] == "launcher"
    res = _tuner("score", str(bag))
    assert res.returncode == 2
    assert "unfinished: short" not in res.stdout  # the label is the run folder's
    assert f"unfinished: {tmp_path.name}/spiral_dive.mcap: fault at t = 15.000 s" in res.stdout
    assert "not complete runs (--allow-unfinished to accept)" in res.stderr
    assert _tuner("score", str(bag), "--allow-unfinished").returncode == 0


def test_truncated_bag_is_reported_in_the_table_not_as_a_python_warning(short_run, tmp_path):
    folder, _ = short_run
    data = (folder / "spiral_dive.mcap").read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) * 2 // 3])
    res = _tuner("score", str(cut), "--steady-window", "2")
    assert "truncated (scored on what they hold)" in res.stdout
    assert "Warning" not in res.stderr and "warnings.warn" not in res.stderr


def test_recorder_with_an_output_folder_it_cannot_create_is_one_line():
    res = subprocess.run(
        [sys.executable, "-m", "auv_bag", "--ros-args", "-p", "output:=/proc/no/such/x.mcap"],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert res.returncode == 2
    assert "cannot create the bag folder" in res.stderr and "Traceback" not in res.stderr
