"""The fault suite: each failure a hostile tester found, repeated on real nodes, and shown fixed.

* one odometry or ``/clock`` message stamped 1e6 s neither moves the recorder's clock nor the
  bag's duration, expected span or gap check;
* a run that stalled on its recorder and faulted is refused by ``score``, naming why and when;
* a repaired bag scores as truncated, with what it lost and the gap;
* a controller cannot start on placeholder gains;
* a second publisher under the source's name faults the run (DDS and composed), and a foreign
  publisher that came and went is still counted at the end.

The inputs that must each be one ``error:`` line are in ``tests/cli/test_bad_inputs.py``; the
swap guard in ``tests/graph/test_swaps.py``; sqlite3 integrity in ``tests/score/test_bagdata.py``.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path
from typing import Any

import pytest
from graph_helpers import RESPONDER_SOURCES, Responder, spin_until
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from auv_bag import BagError, TruncatedBagWarning, open_bag, repair
from auv_bag.ros.recorder_node import RecorderNode
from auv_contract import convert
from auv_contract.cdr import decode_joint_state
from auv_contract.errors import ConfigError
from auv_contract.interface import CLOCK, FIN_RUDDER, ODOM, ODOM_NED, RUDDER_CMD, SIM_STATUS
from auv_contract.ros.qos import msg_class, qos_profile
from auv_control_node.ros.node import HeadingControllerNode
from auv_launch import GraphStatus, NodeSpec, launch, load_description
from auv_score import ScoringOptions
from auv_score.bagdata import load_run
from auv_score.command import score
from auv_sim_node.ros.node import EXIT_FAULT, SimNode
from guidance_node.ros.node import GuidanceNode

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
GRAPH = ROOT / "auv_launch" / "graphs" / "spiral_dive.yaml"
FAR = 1_000_000 * 1_000_000_000  # 1e6 s [ns]
SHORT = ScoringOptions(steady_window=0.5)  # runs of a few seconds
ONE_PER_TICK = {"/odom": ODOM, "/odom_ned": ODOM_NED, "/clock": CLOCK}


def _p(**values: object) -> list[Parameter]:
    return [Parameter(k, value=v) for k, v in values.items()]


class StampRogue(Node):
    """Publishes one message on a one-per-tick topic with a stamp of its choosing (its publisher
    made mid-run: a second /clock before the first tick is refused by the simulator)."""

    def __init__(self, **kw: Any) -> None:
        super().__init__("stamp_rogue", **kw)
        self.pubs: dict[str, Any] = {}

    def matched(self, topic: str) -> bool:
        if topic not in self.pubs:
            t = ONE_PER_TICK[topic]
            self.pubs[topic] = self.create_publisher(msg_class(t), t.name, qos_profile(t))
        return self.pubs[topic].get_subscription_count() > 0

    def send(self, topic: str, stamp_ns: int) -> None:
        data = (
            convert.clock_bytes(stamp_ns)
            if topic == "/clock"
            else convert.odometry_ned_bytes((0.0,) * 12, stamp_ns)  # a wrong state as well
        )
        self.pubs[topic].publish(data)


@pytest.mark.parametrize("topic", ["/odom", "/odom_ned", "/clock"])
def test_one_stamp_of_1e6_s_moves_neither_the_clock_nor_the_bag(ros_context, tmp_path, topic):
    """Before: every later command, reference and fin state was logged at 1e6 s, the bag lasted
    1e6 s and the recorder expected 20000001 ticks (``score``: a gap, exit 2)."""
    out, end = tmp_path / "run.mcap", 10.0
    sim = SimNode(
        context=ros_context,
        parameter_overrides=_p(
            end_time=end, min_subscribers=5, wait_recorder=True, **RESPONDER_SOURCES
        ),
    )
    resp = Responder(context=ros_context)
    rec = RecorderNode(context=ros_context, parameter_overrides=_p(output=str(out)))
    rogue = StampRogue(context=ros_context)
    nodes = [sim, GuidanceNode(context=ros_context), resp, rec, rogue]
    ex = EventsExecutor(context=ros_context)
    for node in nodes:
        ex.add_node(node)
    try:
        ready = lambda: len(resp.odom_ned) >= 10 and rogue.matched(topic)  # noqa: E731
        assert spin_until(ex, ready, 30.0)
        rogue.send(topic, FAR)
        assert spin_until(ex, lambda: rec.done, 30.0)
    finally:
        ex.shutdown(timeout_sec=0.1)
        for node in reversed(nodes):
            node.destroy_node()
    assert sim.state == "finished", resp.last_status().get("message")
    assert rec.out_of_line == {topic: 1}  # it arrived, was counted, and was not adopted
    bag = open_bag(out)
    assert bag.end_time_ns <= round((end + 0.05) * 1e9)  # (guidance's look-ahead), not 1e6 s
    expected = bag.metadata_record("auv_bag/expected")
    assert expected["end_ns"] == str(round(end * 1e9)) and expected["tick_ns"] == "50000000"
    assert topic in expected["out_of_line"] and str(FAR) in expected["out_of_line"]
    ticks = round(end / 0.05) + 1
    assert all(expected[t] == str(ticks) for t in ("/odom", "/odom_ned", "/clock"))
    commands = [m.log_time_ns for m in bag.messages("/fins/rudder_cmd")]
    assert max(commands) == round(end * 1e9)  # every command at its own tick, none at 1e6 s
    run = load_run(out)
    assert run.gaps == () and len(run.t) == ticks and run.t[-1] == pytest.approx(end)
    assert run.out_of_line == ((1, FAR) if topic == "/odom_ned" else (0, -1))
    assert run.verdict is not None and run.verdict.finished
    assert _score(out, options=SHORT)[0] == 0


def _child_with(marker: str) -> int:
    """The pid of the process (a child of this test) whose command line mentions ``marker``."""
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                args = (entry / "cmdline").read_bytes().split(b"\0")
            except OSError:
                continue
            if b"auv_bag" in args and any(marker.encode() in a for a in args):
                return int(entry.name)
    return -1


def _flushed_until(bag: Path) -> int:
    """The last odometry tick a recorder has flushed to ``bag`` so far [ns] (-1: none)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncatedBagWarning)
        try:
            return max((m.log_time_ns for m in open_bag(bag).messages("/odom_ned")), default=-1)
        except BagError:
            return -1


def _score(bag: Path, **options: Any) -> tuple[int, str, str]:
    """``auv-score BAG``'s exit code, stdout and stderr (in this process)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = score(bags=[str(bag)], **options)
    return code, out.getvalue(), err.getvalue()


def test_a_run_that_stalled_on_its_recorder_and_faulted_is_refused(tmp_path):
    """Process mode, the recorder stopped (SIGSTOP) longer than command_timeout: the run faults
    (exit 3). Before: the bag said ``source: sim/status (not finished)`` and ``score`` printed
    a fitness, exit 0. Now the bag's verdict and the launcher's say so, and ``score`` refuses."""
    box: dict[str, Any] = {}
    overrides = {"auv_sim.end_time": 300.0, "auv_sim.command_timeout": 1.0}  # time to stop it
    graph = threading.Thread(
        target=lambda: box.update(
            result=launch(GRAPH, overrides=overrides, run_dir=tmp_path, timeout=120.0)
        )
    )
    graph.start()
    bag = tmp_path / "spiral_dive.mcap"
    try:
        deadline = time.monotonic() + 60.0
        while _flushed_until(bag) < 1_000_000_000 and time.monotonic() < deadline:
            time.sleep(0.02)
        pid = _child_with(str(tmp_path))
        assert pid > 0, "no recorder process found"
        os.kill(pid, signal.SIGSTOP)
        stopped_at = _flushed_until(bag)
        try:
            time.sleep(0.2)
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
            assert state == "T", f"recorder {pid} is in state {state}, not stopped"
            time.sleep(2.8)  # three times command_timeout in all
        finally:
            os.kill(pid, signal.SIGCONT)
    finally:
        graph.join()
    result = box["result"]
    assert result.status is GraphStatus.FAULT and result.exit_code == EXIT_FAULT, (
        f"{result.message} (recorder {pid} stopped with {stopped_at / 1e9:.2f} s in its bag)"
    )
    assert json.loads((tmp_path / "spiral_dive.mcap.verdict.json").read_text())["state"] == "fault"
    run = load_run(bag)
    assert run.verdict is not None and run.verdict.state == "fault"
    code, out, err = _score(bag, options=SHORT)
    assert code == 2, out + err
    line = next((ln for ln in out.splitlines() if ln.startswith("unfinished:")), out)
    assert "fault at t = " in line and "timeout: no " in line, line  # why, and when
    # (the missing ack, or a controller's command: a reader stopped on the shared-memory
    # transport can hold up the simulator's other readers too)
    assert "not complete runs" in err
    assert _score(bag, options=SHORT, allow_unfinished=True, allow_gaps=True)[0] == 0


def test_a_repaired_bag_scores_as_truncated_with_its_gap(ros_domain, tmp_path):
    """Before: the repair of a killed recorder's bag scored like a complete run (exit 0, no
    truncation note, no gap)."""
    result = launch(
        GRAPH, mode="composed", run_dir=tmp_path / "run", timeout=120.0,
        overrides={"auv_sim.end_time": 20.0},
    )  # fmt: skip
    assert result.ok, result.message
    data = (tmp_path / "run" / "spiral_dive.mcap").read_bytes()
    killed = tmp_path / "killed.mcap"
    killed.write_bytes(data[: len(data) * 2 // 3])  # what a killed recorder leaves: no summary
    fixed = tmp_path / "repaired.mcap"
    report = repair(killed, fixed)
    assert report.lost and open_bag(fixed).metadata_record("auv_bag/repaired") is not None
    run = load_run(fixed)
    assert run.truncated and "log time" in run.repaired  # what was lost, with its span
    (gap,) = run.gaps  # the lost tail, up to the run's end time from its status
    assert gap.end_s == pytest.approx(20.0) and gap.start_s == pytest.approx(run.t[-1] + 0.05)
    code, text, _ = _score(fixed)
    assert code == 2, text
    label = f"{tmp_path.name}/repaired.mcap"
    assert f"truncated (scored on what they hold): {label}" in text
    assert f"repaired: {label}: rewritten by auv_bag.repair; lost: {run.repaired}" in text
    assert "gap: /odom_ned missing" in text and "carries no verdict" in text


def test_a_controller_cannot_start_on_placeholder_gains(ros_context):
    """Before: started with a type whose file was never loaded, it ran on code-default
    placeholders (zero FOPID gains, r = 1) with a warning."""
    with pytest.raises(ConfigError, match=r"heading\.sifoflc\.\{alpha, r\} never given"):
        HeadingControllerNode(context=ros_context)
    cascade = str(ROOT / "auv_control_node" / "params" / "sifoflc_cascade.yaml")
    res = subprocess.run(
        [sys.executable, "-m", "auv_control_node", "depth", "--ros-args", "--params-file",
         cascade, "-p", "controller_type:=fopid"],
        capture_output=True, text=True, timeout=60, cwd=ROOT,
    )  # fmt: skip
    assert res.returncode == 2, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: depth_controller: starting with ")
    assert "cascade_depth.fopid.{kp, ki, kd, lam, mu}" in lines[0]
    assert "--params-file auv_control_node/params/fopid_cascade.yaml" in lines[0]


class Twin(Node):
    """A second node named ``responder`` that answers every tick with its own rudder command."""

    def __init__(self, **kw: Any) -> None:
        super().__init__("responder", **kw)
        self.pub = self.create_publisher(
            msg_class(RUDDER_CMD), RUDDER_CMD.name, qos_profile(RUDDER_CMD)
        )
        self.create_subscription(
            msg_class(ODOM_NED), ODOM_NED.name, self._on_odom, qos_profile(ODOM_NED)
        )

    def _on_odom(self, msg: Any) -> None:
        self.pub.publish(convert.fin_command(FIN_RUDDER, 0.2, msg.header.stamp))


def test_a_second_publisher_under_the_sources_name_faults_the_run(ros_context):
    """Before: a node under the controller's name steered and the run said ``finished``."""
    sim = SimNode(
        context=ros_context,
        parameter_overrides=_p(end_time=3.0, min_subscribers=2, **RESPONDER_SOURCES),
    )
    resp = Responder(context=ros_context, rudder=0.05, stern=0.0)
    nodes = [sim, resp, Twin(context=ros_context)]
    ex = EventsExecutor(context=ros_context)
    for node in nodes:
        ex.add_node(node)
    try:
        spin_until(ex, lambda: sim.state in ("finished", "fault"), 30.0)
        spin_until(ex, lambda: False, 0.2)
    finally:
        ex.shutdown(timeout_sec=0.1)
        for node in reversed(nodes):
            node.destroy_node()
    status = resp.last_status()
    assert sim.state == "fault" and sim.exit_code == EXIT_FAULT
    message = status["message"]
    assert "fins/rudder_cmd has 2 publishers named 'responder'" in message, message
    assert message.count("/responder (gid ") == 2  # both listed
    assert not any(abs(m.position[0] - 0.2) < 1e-12 for m in resp.fins)  # it never steered


def test_in_a_composed_graph_a_node_under_the_controllers_name_faults(ros_domain, tmp_path):
    thief = NodeSpec(
        name="thief", cls="name_thief:NameThief", script=Path(__file__).with_name("name_thief.py"),
        required=False,
    )  # fmt: skip
    desc = load_description(GRAPH).with_node(thief)
    result = launch(
        desc, mode="composed", run_dir=tmp_path, timeout=60.0,
        overrides={"auv_sim.end_time": 10.0, "auv_sim.min_subscribers": 6},
    )  # fmt: skip
    assert result.status is GraphStatus.FAULT, result.message
    assert "publishers named 'heading_controller'" in result.message
    with open_bag(tmp_path / "spiral_dive.mcap", allow_empty=True) as bag:
        assert bag.metadata_record("auv_bag/verdict")["state"] == "fault"
        rudder = [m.data for m in bag.messages("/fins/state")] if bag.message_count else []
    assert all(abs(decode_joint_state(d)[2][0] - 0.2) > 1e-12 for d in rudder)  # never steered


class Visitor(Node):
    """An outside node that publishes rudder commands until the simulator's status shows that
    it was seen, then removes its publisher (and keeps reading)."""

    def __init__(self, **kw: Any) -> None:
        super().__init__("visitor", **kw)
        self.gone = False
        self.pub = self.create_publisher(
            msg_class(RUDDER_CMD), RUDDER_CMD.name, qos_profile(RUDDER_CMD)
        )
        self.create_subscription(msg_class(ODOM), ODOM.name, self._on_odom, qos_profile(ODOM))
        self.create_subscription(
            msg_class(SIM_STATUS), SIM_STATUS.name, self._on_status, qos_profile(SIM_STATUS)
        )

    def _on_odom(self, msg: Any) -> None:
        if not self.gone:
            self.pub.publish(convert.fin_command(FIN_RUDDER, 0.2, msg.header.stamp))

    def _on_status(self, msg: Any) -> None:
        values = {kv.key: kv.value for kv in msg.values}
        if not self.gone and values.get("foreign_publishers_seen", "0") != "0":
            self.gone = True
            self.destroy_publisher(self.pub)


def test_a_foreign_publisher_that_left_is_still_counted_at_the_end(
    ros_context, ros_domain, tmp_path
):
    """Composed mode: ``foreign_publishers`` is a gauge (0 once the publisher has gone from the
    DDS graph), so the final status also carries ``foreign_publishers_seen``, a count that
    survives it. Before: the final status said 0 once the rogue had left."""
    visitor = Visitor(context=ros_context)
    ex = EventsExecutor(context=ros_context)
    ex.add_node(visitor)
    box: dict[str, Any] = {}
    overrides = {"auv_sim.end_time": 600.0, "auv_sim.min_subscribers": 6}
    run = {"mode": "composed", "run_dir": tmp_path, "timeout": 60.0, "domain_id": ros_domain}
    graph = threading.Thread(
        target=lambda: box.update(result=launch(GRAPH, overrides=overrides, **run))
    )
    graph.start()
    try:
        while graph.is_alive():
            spin_until(ex, lambda: False, 0.05)
    finally:
        graph.join()
        ex.shutdown(timeout_sec=0.1)
        visitor.destroy_node()
    assert box["result"].ok, box["result"].message
    assert visitor.gone  # it left during the run (the status at ~1 s wall had counted it)
    with open_bag(tmp_path / "spiral_dive.mcap") as bag:
        final = [bag.decode(m) for m in bag.messages("/sim/status")][-1]
    values = {kv.key: kv.value for kv in final.values}
    assert values["state"] == "finished"
    assert values["foreign_publishers_seen"] == "1"  # the count survives its leaving (the gauge
    assert values["foreign_publishers"] in ("0", "1")  # says 0 once the graph has dropped it)
    assert values["rejected_foreign"] == "0"  # and not one of its commands was read
