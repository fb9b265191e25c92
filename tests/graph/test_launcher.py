"""The graph launcher with real nodes: sim + guidance + a test responder, both modes.

The graphs are 2 s of sim time at 20 Hz (41 ticks). The launcher allocates its own domain for
each graph, so the ``ros_domain`` fixture only keeps this test's ambient ROS_DOMAIN_ID away from
other sessions (and, in one test, is the busy domain the allocator must skip).
"""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import wait_for

from auv_launch import GraphStatus, allocate_domain, launch
from auv_launch.domains import domain_in_use

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
RESPONDER = Path(__file__).with_name("launcher_responder.py")
MODES = ("process", "composed")


def _graph(
    tmp: Path,
    *,
    sim: dict[str, Any] | None = None,
    responder: dict[str, Any] | None = None,
    responder_entry: dict[str, Any] | None = None,
    name: str = "graph.yaml",
) -> Path:
    """Write a sim + guidance + responder description into ``tmp`` and return its path."""
    sim_params = {"end_time": 2.0, "exit_on_finish": True, "discovery_timeout": 20.0}
    entry = {
        "class": "launcher_responder:LauncherResponder",
        "script": str(RESPONDER),
        "parameters": {"rudder": 0.05, "stern": 0.02, **(responder or {})},
        **(responder_entry or {}),
    }
    data = {
        "name": "test_graph",
        "nodes": {
            "auv_sim": {
                "class": "auv_sim_node.ros.node:SimNode",
                "module": "auv_sim_node",
                "parameters": {
                    "rudder_source": "responder",
                    "stern_source": "responder",
                    **sim_params,
                    **(sim or {}),
                },
                "ends_graph": True,
            },
            "guidance": {"class": "guidance_node.ros.node:GuidanceNode", "module": "guidance_node"},
            "responder": entry,
        },
    }
    path = tmp / name
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def _gone(pid: int) -> bool:
    """True if ``pid`` no longer exists (a zombie counts as gone: it runs nothing)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except (FileNotFoundError, ProcessLookupError):
        return True
    return stat.rpartition(")")[2].split()[0] in ("Z", "X")


_LAUNCHERS: list[subprocess.Popen[str]] = []


@pytest.fixture(autouse=True)
def _no_leftover_launchers() -> Iterator[None]:
    """Stop any launcher a failed test left running (its children follow it)."""
    yield
    while _LAUNCHERS:
        proc = _LAUNCHERS.pop()
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            try:
                proc.communicate(timeout=5)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.communicate()


def _cli(*args: str) -> subprocess.Popen[str]:
    """``python -m auv_launch *args`` with stdout and stderr piped."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "auv_launch", *args],
        cwd=ROOT,
        text=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    _LAUNCHERS.append(proc)
    return proc


def _child_pids(run_dir: Path) -> dict[str, int]:
    """``{node: pid}`` from the ``start <node> pid <pid>: ...`` lines of ``launcher.log``."""
    text = _read(run_dir / "launcher.log")
    return {m[1]: int(m[2]) for m in re.finditer(r"\bstart (\w+) pid (\d+):", text)}


def _read(path: Path) -> str:
    return path.read_text() if path.exists() else ""


# -- running graphs ----------------------------------------------------------------------------
@pytest.mark.parametrize("mode", MODES)
def test_graph_runs_to_end_time(ros_domain, tmp_path, mode):
    report = tmp_path / "ticks.txt"
    desc = _graph(tmp_path, responder={"report_file": str(report)})
    result = launch(desc, mode=mode, run_dir=tmp_path / "run", timeout=60.0)
    assert result.status is GraphStatus.FINISHED, result.message
    assert result.exit_code == 0 and result.ok
    assert result.mode == mode and 1 <= result.domain_id <= 101
    assert [n.name for n in result.nodes] == ["auv_sim", "guidance", "responder"]
    assert all(n.exit_code == 0 for n in result.nodes), result.nodes
    assert int(report.read_text()) >= 40  # ticks 0..40; the last may still be in flight
    assert (tmp_path / "run" / "launcher.log").is_file()
    if mode == "process":
        assert (tmp_path / "run" / "auv_sim.log").is_file()
        assert "answered tick 0" in (tmp_path / "run" / "responder.log").read_text()


@pytest.mark.parametrize("mode", MODES)
def test_required_node_exiting_stops_the_graph(ros_domain, tmp_path, mode):
    desc = _graph(tmp_path, responder={"exit_after": 5, "exit_code": 7})
    result = launch(desc, mode=mode, timeout=60.0)
    assert result.status is GraphStatus.NODE_DIED
    assert result.exit_code != 0 and result.failed_node == "responder"
    assert "'responder'" in result.summary and "code 7" in result.summary
    assert result.node_exit_codes()["responder"] == 7
    if mode == "process":
        assert "exiting on purpose" in result.message  # the tail of its output


def test_clean_exit_of_a_required_node_is_still_a_death(ros_domain, tmp_path):
    # exit 0 gets a grace period for the end node to exit too; the sim keeps running here
    desc = _graph(tmp_path, responder={"exit_after": 5, "exit_code": 0})
    result = launch(desc, mode="process", timeout=60.0)
    assert result.status is GraphStatus.NODE_DIED and result.failed_node == "responder"
    assert "exited with code 0" in result.summary


def test_exception_in_a_callback_names_the_node(ros_domain, tmp_path):
    desc = _graph(tmp_path, responder={"exit_after": 3, "raise_exception": True})
    result = launch(desc, mode="composed", timeout=60.0)
    assert result.status is GraphStatus.NODE_DIED and result.failed_node == "responder"
    assert "RuntimeError" in result.summary and "failing on purpose" in result.message


def test_bogus_command_is_a_dead_node(ros_domain, tmp_path):
    desc = _graph(tmp_path, responder_entry={"script": None, "module": "no_such_module_xyz"})
    result = launch(desc, mode="process", timeout=60.0)
    assert result.status is GraphStatus.NODE_DIED and result.failed_node == "responder"
    assert "exited with code 1" in result.summary
    assert "No module named no_such_module_xyz" in result.message


def test_unknown_class_in_composed_mode_is_a_dead_node(ros_domain, tmp_path):
    desc = _graph(tmp_path, responder_entry={"class": "launcher_responder:NoSuchClass"})
    result = launch(desc, mode="composed", timeout=60.0)
    assert result.status is GraphStatus.NODE_DIED and result.failed_node == "responder"
    assert "NoSuchClass" in result.summary
    assert result.node_exit_codes() == {"auv_sim": 0, "guidance": 0, "responder": 1}


def test_a_config_error_in_composed_mode_is_one_line_without_traceback(ros_domain, tmp_path):
    desc = _graph(tmp_path, sim={"tick_period": 5.0})  # outside the simulator's range
    result = launch(desc, mode="composed", timeout=60.0)
    assert result.status is GraphStatus.NODE_DIED and result.failed_node == "auv_sim"
    assert result.message.count("\n") == 0 and "traceback" not in result.message, result.message
    assert "could not be created: " in result.message and "tick_period" in result.message
    assert "ConfigError:" not in result.message  # the message names file/key; the type adds nothing


@pytest.mark.parametrize("mode", MODES)
def test_optional_node_leaving_lets_the_sim_fault(ros_domain, tmp_path, mode):
    desc = _graph(
        tmp_path,
        sim={"command_timeout": 0.3},
        responder={"exit_after": 5},
        responder_entry={"required": False},
    )
    result = launch(desc, mode=mode, timeout=60.0)
    assert result.status is GraphStatus.FAULT, result.message
    assert result.exit_code == 3
    assert result.node_exit_codes()["auv_sim"] == 3


def test_timeout(ros_domain, tmp_path):
    result = launch(_graph(tmp_path, sim={"end_time": 0.0}), mode="composed", timeout=1.0)
    assert result.status is GraphStatus.TIMEOUT and result.exit_code == 5
    assert "1.0 s" in result.message


@pytest.mark.parametrize("mode", MODES)
def test_stop_event_from_another_thread(ros_domain, tmp_path, mode):
    stop, out, run = threading.Event(), [], tmp_path / "run"
    desc = _graph(tmp_path, sim={"end_time": 0.0})
    worker = threading.Thread(
        target=lambda: out.append(launch(desc, mode=mode, stop=stop, run_dir=run))
    )
    worker.start()
    assert wait_for(
        lambda: re.search(r"(created|start) responder", _read(run / "launcher.log")), 30.0
    )
    stop.set()
    worker.join(timeout=10)
    assert not worker.is_alive()
    assert out[0].status is GraphStatus.INTERRUPTED and out[0].exit_code == 130
    assert all(n.stopped for n in out[0].nodes)


# -- the launcher owns its children ------------------------------------------------------------
def _start_long_graph(tmp_path: Path) -> tuple[subprocess.Popen[str], dict[str, int]]:
    run = tmp_path / "run"
    proc = _cli(str(_graph(tmp_path, sim={"end_time": 0.0})), "--run-dir", str(run))
    assert wait_for(lambda: "answered tick 0" in _read(run / "responder.log"), 30.0)
    pids = _child_pids(run)
    assert sorted(pids) == ["auv_sim", "guidance", "responder"]
    assert not any(_gone(p) for p in pids.values())
    return proc, pids


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=lambda s: s.name)
def test_signal_to_the_launcher_stops_every_child(ros_domain, tmp_path, sig):
    proc, pids = _start_long_graph(tmp_path)
    t0 = time.monotonic()
    proc.send_signal(sig)
    out, _ = proc.communicate(timeout=10)
    assert time.monotonic() - t0 < 3.0
    assert proc.returncode == 130 and out.startswith(f"interrupted: stopped: {sig.name}")
    assert all(_gone(p) for p in pids.values())


def test_killed_launcher_leaves_no_orphans(ros_domain, tmp_path):
    proc, pids = _start_long_graph(tmp_path)
    proc.kill()  # no chance to stop the children: PDEATHSIG does
    proc.communicate(timeout=10)
    assert wait_for(lambda: all(_gone(p) for p in pids.values()), 3.0)


STUBBORN = """\
import signal, sys, time
if sys.argv[1] == "deaf":
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
print("ready", flush=True)
while True:
    time.sleep(1.0)
"""


def test_child_ignoring_sigint_and_sigterm_is_killed_within_3s(tmp_path):
    script = tmp_path / "stubborn.py"
    script.write_text(STUBBORN)
    nodes = {
        "end": {"class": "stubborn:Node", "script": str(script), "args": ["polite"]},
        "deaf": {"class": "stubborn:Node", "script": str(script), "args": ["deaf"]},
    }
    nodes["end"]["ends_graph"] = True
    desc = tmp_path / "stubborn.yaml"
    desc.write_text(yaml.safe_dump({"nodes": nodes}))
    run = tmp_path / "run"
    proc = _cli(str(desc), "--run-dir", str(run))
    assert wait_for(lambda: all("ready" in _read(run / f"{n}.log") for n in nodes), 30.0)
    pids = _child_pids(run)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=10)
    assert time.monotonic() - t0 < 3.0
    assert proc.returncode == 130, out
    assert all(_gone(p) for p in pids.values())
    log = _read(run / "launcher.log")
    assert "SIGTERM to deaf" in log and "SIGKILL to deaf" in log
    assert "SIGKILL to end" not in log  # the polite one left at SIGINT


def test_sigint_to_a_composed_launcher(ros_domain, tmp_path):
    run = tmp_path / "run"
    proc = _cli(
        str(_graph(tmp_path, sim={"end_time": 0.0})), "--mode", "composed", "--run-dir", str(run)
    )
    assert wait_for(lambda: "created responder" in _read(run / "launcher.log"), 30.0)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=10)
    assert time.monotonic() - t0 < 3.0
    assert proc.returncode == 130 and out.startswith("interrupted: stopped: SIGINT"), out + err
    assert "Traceback" not in err


def test_concurrent_graphs_get_their_own_domains(ros_domain, tmp_path):
    procs = [
        _cli(str(_graph(tmp_path, name=f"g{i}.yaml")), "--mode", "composed", "--json")
        for i in range(2)
    ]
    results = [json.loads(p.communicate(timeout=60)[0]) for p in procs]
    assert [r["status"] for r in results] == ["finished", "finished"]
    assert results[0]["domain_id"] != results[1]["domain_id"]


def test_allocator_skips_held_and_busy_domains(ros_context, ros_domain, tmp_path):
    import rclpy

    node = rclpy.create_node("squatter", context=ros_context)  # a participant on ros_domain
    try:
        assert domain_in_use(ros_domain)
        seen = []
        with allocate_domain(lock_dir=tmp_path) as a, allocate_domain(lock_dir=tmp_path) as b:
            seen = [a.domain_id, b.domain_id]
        assert seen[0] != seen[1] and ros_domain not in seen
        with allocate_domain(
            lock_dir=tmp_path, first=ros_domain, last=ros_domain, probe=False
        ) as c:
            assert c.domain_id == ros_domain
    finally:
        node.destroy_node()


def test_cli_reports_a_bad_description_without_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("nodes:\n  sim: {}\n")
    proc = _cli(str(bad))
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 2
    assert err.startswith("error:") and "has no 'class'" in err and "Traceback" not in err
