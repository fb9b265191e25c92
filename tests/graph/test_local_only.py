"""Local means local: a ``local_only`` graph (the default) binds every DDS socket to loopback.

Checked on the socket table (``/proc/net/udp*`` joined with ``/proc/<pid>/fd``) of the launcher
and all its children while the spiral dive runs. Allowed: ``127.0.0.1`` and the discovery
multicast group ``239.255.0.1`` (Fast DDS binds its multicast receiver to the group address and
joins it on the whitelisted interface, i.e. on loopback). A graph with ``local_only: false`` binds
to all interfaces, as Fast DDS does by default.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import wait_for
from proc_sockets import Socket, children, sockets

pytestmark = [
    pytest.mark.graph,
    pytest.mark.skipif(not sys.platform.startswith("linux"), reason="/proc socket table"),
]

ROOT = Path(__file__).resolve().parents[2]
GRAPH = ROOT / "auv_launch" / "graphs" / "spiral_dive.yaml"
LOCAL = {"127.0.0.1", "239.255.0.1"}


def _udp_while_running(graph: Path, mode: str, run_dir: Path) -> list[Socket]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
    argv = [sys.executable, "-m", "auv_launch", str(graph), "--mode", mode, "--run-dir",
            str(run_dir), "-p", "auv_sim.end_time:=300.0", "--timeout", "120"]  # fmt: skip
    proc = subprocess.Popen(argv, cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)  # fmt: skip
    nodes = 5 if mode == "process" else 1

    def udp() -> list[Socket]:
        return [s for s in sockets(children(proc.pid)) if s.proto.startswith("udp")]

    def running() -> bool:  # every participant has its sockets, the recorder has its bag open
        per_pid = [s.pid for s in udp()]
        ready = sum(per_pid.count(p) >= 4 for p in set(per_pid)) >= nodes
        return ready and (run_dir / "spiral_dive.mcap").exists()

    try:
        assert wait_for(running, timeout=60.0), udp()
        return udp()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)


@pytest.mark.parametrize("mode", ["process", "composed"])
def test_a_local_only_graph_binds_dds_to_loopback(tmp_path: Path, mode: str):
    socks = _udp_while_running(GRAPH, mode, tmp_path / "run")
    assert len(socks) >= 4 * (5 if mode == "process" else 1), socks
    outside = [s for s in socks if s.host not in LOCAL]
    assert not outside, f"UDP sockets bound beyond loopback: {outside}"
    assert {s.host for s in socks} >= {"127.0.0.1"}


def test_local_only_false_binds_to_all_interfaces(tmp_path: Path):
    graph = tmp_path / "wide.yaml"
    graph.write_text("local_only: false\n" + GRAPH.read_text())
    socks = _udp_while_running(graph, "composed", tmp_path / "run")
    assert {s.host for s in socks} - LOCAL, socks  # 0.0.0.0 or the host's address
