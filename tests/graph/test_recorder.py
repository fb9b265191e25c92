"""The recorder node with real nodes and DDS: complete bags, sim-time log times, stops and kills."""

from __future__ import annotations

import os
import signal
import struct
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import pytest
import yaml
from builtin_interfaces.msg import Time
from graph_helpers import RESPONDER_SOURCES, Responder, odom_state, spin_until, wait_for_line
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import Range

from auv_bag import BagError, TruncatedBagWarning, open_bag, repair
from auv_bag.recorder_config import ALL_TOPICS, RecorderConfig, parse_topics
from auv_bag.ros.recorder_node import RecorderNode, cdr_stamp_ns
from auv_contract.errors import ConfigError
from auv_contract.interface import TOPICS
from auv_sim_node.ros.node import SimNode
from guidance_node.ros.node import GuidanceNode

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
TICK = 50_000_000  # 20 Hz [ns]
END = 2.0  # [s]
TICKS = [k * TICK for k in range(41)]  # 0 .. 2.0 s


def _p(**values: object) -> list[Parameter]:
    return [Parameter(k, value=v) for k, v in values.items()]


def _ns(stamp: Any) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


class Graph:
    """Sim + guidance + responder (+ an in-process recorder) on one EventsExecutor."""

    def __init__(
        self,
        ctx: object,
        *,
        subscribers: int,
        recorder: dict | None = None,
        responder: dict | None = None,
        **sim: object,
    ) -> None:
        sim = {"initial": "cruise", "min_subscribers": subscribers, **RESPONDER_SOURCES, **sim}
        self.sim = SimNode(context=ctx, parameter_overrides=_p(**sim))
        self.nodes: list[Any] = [self.sim, GuidanceNode(context=ctx)]
        self.resp = Responder(context=ctx, **(responder or {}))
        self.nodes.append(self.resp)
        self.rec = (
            None
            if recorder is None
            else RecorderNode(context=ctx, parameter_overrides=_p(**recorder))
        )
        if self.rec is not None:
            self.nodes.append(self.rec)
        self.ex = EventsExecutor(context=ctx)
        for node in self.nodes:
            self.ex.add_node(node)

    def spin_until(self, cond: Any, timeout: float = 30.0) -> bool:
        return spin_until(self.ex, cond, timeout)

    def shutdown(self) -> None:
        self.ex.shutdown(timeout_sec=0.1)
        for node in reversed(self.nodes):
            node.destroy_node()


def _rosbags(path: Path) -> tuple[dict[str, str], dict[str, list[tuple[int, Any]]]]:
    """Topic types and ``(log time, decoded message)`` per topic, read with rosbags."""
    out: dict[str, list[tuple[int, Any]]] = {}
    with AnyReader([path]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, reader.deserialize(raw, conn.msgtype)))
    return types, out


def _recorder_process(*params: str) -> subprocess.Popen:
    args = [a for p in params for a in ("-p", p)]
    return subprocess.Popen(
        [sys.executable, "-m", "auv_bag.ros.recorder_node", "--ros-args", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        env=os.environ.copy(),
    )


# -- a whole run -------------------------------------------------------------------------------
@pytest.mark.parametrize(("layout", "compression"), [("file", "zstd"), ("directory", "lz4")])
def test_whole_run_recorded_with_sim_time_and_the_final_tick(
    ros_context, tmp_path, layout, compression
):
    out = tmp_path / ("run.mcap" if layout == "file" else "run")
    g = Graph(
        ros_context,
        subscribers=5,
        end_time=END,
        recorder={"output": str(out), "layout": layout, "compression": compression},
    )
    try:
        assert g.spin_until(lambda: g.rec.done)
        assert g.sim.state == "finished" and g.rec.finished
    finally:
        g.shutdown()
    types, msgs = _rosbags(out)
    assert types == {"/" + t.name.lstrip("/"): t.msg_type for t in TOPICS}  # the whole contract
    counts = {topic: len(m) for topic, m in msgs.items()}
    assert counts.pop("/sim/status") >= 2  # running, finished (+ re-sent each wall second)
    ticks = round(END / 0.05) + 1  # ticks 0 .. END, each published once
    expected = {
        "/odom": ticks,
        "/odom_ned": ticks,
        "/clock": ticks,
        "/fins/state": ticks - 1,  # one per integrated interval
        "/fins/rudder_cmd": ticks,
        "/fins/stern_cmd": ticks,
        "/guidance/reference": ticks + 1,  # and the look-ahead past the last tick
    }
    assert {k: counts[k] for k in expected} == expected
    # log time = header stamp (clock stamp) everywhere; the final tick t = 2.0 s is in
    for topic, items in msgs.items():
        if topic == "/clock":
            assert [t for t, _ in items] == [_ns(m.clock) for _, m in items] == TICKS
        elif topic in ("/tf", "/tf_static"):  # stamped in the first transform
            assert [t for t, _ in items] == [_ns(m.transforms[0].header.stamp) for _, m in items]
        elif topic != "/sim/status":
            assert [t for t, _ in items] == [_ns(m.header.stamp) for _, m in items]
    assert [t for t, _ in msgs["/odom_ned"]] == [t for t, _ in msgs["/odom"]] == TICKS
    assert [t for t, _ in msgs["/fins/state"]] == TICKS[:-1]  # stamped at the interval start
    assert [t for t, _ in msgs["/fins/rudder_cmd"]] == TICKS  # the answers to the final tick too
    status = {kv.key: kv.value for kv in msgs["/sim/status"][-1][1].values}
    assert status["state"] == "finished" and float(status["t"]) == END
    assert msgs["/sim/status"][-1][0] == round(END * 1e9)  # headerless: the status's own t
    # decoded values are what the controller received
    assert [odom_state(m) for _, m in msgs["/odom_ned"]] == [odom_state(m) for m in g.resp.odom_ned]
    enu = {_ns(m.header.stamp): odom_state(m) for m in g.resp.odom_enu}
    assert [odom_state(m) for _, m in msgs["/odom"]] == [enu[t] for t in TICKS]
    assert [tuple(m.position) for _, m in msgs["/fins/state"]] == [
        tuple(m.position) for m in g.resp.fins
    ]
    # our reader agrees: finished, ros2 profile, publish time = log time, QoS from the interface
    bag = open_bag(out)
    assert not bag.truncated and bag.profile == "ros2"
    assert {t.name: t.message_count for t in bag.topics} == {
        **counts,
        "/sim/status": len(msgs["/sim/status"]),
        "/odom/truth": 0,  # published only while the simulator's sensor model is on
        "/odom_ned/truth": 0,
    }
    assert all(m.publish_time_ns == m.log_time_ns for m in bag.messages())
    assert "best_effort" in bag.topic("/clock").offered_qos_profiles
    assert "transient_local" in bag.topic("/sim/status").offered_qos_profiles
    last = [obj for _, obj in bag.decoded("/odom_ned")][-1]
    assert _ns(last.header.stamp) == round(END * 1e9)
    assert g.rec.topic_counts["/odom_ned"] == 41


def test_fault_ends_recording_and_subset_of_topics(ros_context, tmp_path):
    out = tmp_path / "fault.mcap"
    g = Graph(
        ros_context,
        subscribers=4,
        end_time=5.0,
        command_timeout=0.4,
        resend_after=0.1,
        responder={"stern": None},  # the sim waits for a stern command that never comes
        recorder={"output": str(out), "topics": ["/odom_ned", "fins/rudder_cmd"]},
    )
    try:
        assert g.spin_until(lambda: g.rec.done)
        assert g.sim.state == "fault"
    finally:
        g.shutdown()
    bag = open_bag(out)
    assert {t.name: t.message_count for t in bag.topics} == {"/odom_ned": 1, "/fins/rudder_cmd": 1}
    assert g.rec.repeats >= 2  # tick 0 re-sent (and answered again): recorded once


# -- stopped early ------------------------------------------------------------------------------
def test_close_mid_run_leaves_a_finished_bag(ros_context, tmp_path):
    out = tmp_path / "early.mcap"
    g = Graph(ros_context, subscribers=5, end_time=END, recorder={"output": str(out)})
    try:
        assert g.spin_until(lambda: len(g.resp.odom_ned) >= 15)
        g.rec.close()
        written = g.rec.topic_counts
        assert g.spin_until(lambda: g.sim.state == "finished")  # the graph is not disturbed
        g.rec.close()  # idempotent
        assert g.rec.topic_counts == written
    finally:
        g.shutdown()
    bag = open_bag(out)
    assert not bag.truncated
    stamps = [m.log_time_ns for m in bag.messages("/odom_ned")]
    assert len(stamps) == written["/odom_ned"] and 10 <= len(stamps) < 41
    assert stamps == TICKS[: len(stamps)]
    _, msgs = _rosbags(out)
    assert len(msgs["/odom_ned"]) == len(stamps)


def _start_recorder(*params: str) -> subprocess.Popen:
    proc = _recorder_process("stop_on_finish:=false", *params)
    assert wait_for_line(proc, "recording", timeout=30.0), "recorder did not start"
    return proc


def test_recorder_process_ends_by_itself_after_the_run(ros_context, tmp_path):
    out = tmp_path / "auto.mcap"
    proc = _recorder_process(f"output:={out}")  # stop_on_finish: true by default
    assert wait_for_line(proc, "recording", timeout=30.0), "recorder did not start"
    g = Graph(ros_context, subscribers=5, end_time=END)
    try:
        assert g.spin_until(lambda: proc.poll() is not None)
    finally:
        g.shutdown()
        if proc.poll() is None:
            proc.kill()
    _, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    bag = open_bag(out)
    assert not bag.truncated
    assert [m.log_time_ns for m in bag.messages("/odom")] == TICKS  # the final tick drained
    assert [m.log_time_ns for m in bag.messages("/odom_ned")] == TICKS


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_finishes_the_bag(ros_context, tmp_path, sig):
    out = tmp_path / "signal.mcap"
    proc = _start_recorder(f"output:={out}")
    g = Graph(ros_context, subscribers=5, end_time=60.0)
    try:  # stop it once it has flushed the first sim second (it may lag behind the graph)
        assert g.spin_until(lambda: bool(_recovered_odom(out)))
        proc.send_signal(sig)
        assert g.spin_until(lambda: proc.poll() is not None, 10.0)
    finally:
        g.shutdown()
        if proc.poll() is None:
            proc.kill()
    _, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    assert "wrote" in err and "Traceback" not in err and "rosout" not in err
    bag = open_bag(out)
    assert not bag.truncated
    odom = [(m.log_time_ns, odom_state(obj)) for m, obj in bag.decoded("/odom_ned")]
    assert len(odom) >= 20  # at least the flushed second
    assert [t for t, _ in odom] == [k * TICK for k in range(len(odom))]  # from tick 0, no gap
    assert [s for _, s in odom] == [odom_state(m) for m in g.resp.odom_ned[: len(odom)]]
    _, msgs = _rosbags(out)
    assert len(msgs["/odom_ned"]) == len(odom)


def _recovered_odom(path: Path) -> list[int]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncatedBagWarning)
        try:
            return [m.log_time_ns for m in open_bag(path).messages("/odom_ned")]
        except BagError:  # nothing flushed yet, or the topic's channel not yet on disk
            return []


def _kill_after_the_last_flush(
    g: Graph, proc: subprocess.Popen, out: Path, end: float, first: Any = None
) -> None:
    """Run the graph to its end, SIGKILL the recorder process once its file holds odometry up to
    ``end - 1`` s (the recorder flushes before the first message at or past each whole second),
    then tear the graph down. ``first``: a condition to assert before the run is awaited."""
    try:
        if first is not None:
            assert first()
        assert g.spin_until(lambda: g.sim.state == "finished")
        assert g.spin_until(lambda: (_recovered_odom(out) or [0])[-1] >= round((end - 1.0) * 1e9))
        proc.kill()
        proc.wait(timeout=10)
    finally:
        g.shutdown()
        if proc.poll() is None:
            proc.kill()
    proc.communicate(timeout=10)


def test_sigkill_leaves_a_truncated_bag_up_to_the_last_flush(ros_context, tmp_path):
    out, end = tmp_path / "killed.mcap", 3.0
    proc = _start_recorder(f"output:={out}", "flush_period:=1.0")
    g = Graph(ros_context, subscribers=5, end_time=end)
    _kill_after_the_last_flush(g, proc, out, end)
    with pytest.warns(TruncatedBagWarning, match="no footer"):
        bag = open_bag(out)
    assert bag.truncated
    odom = [(m.log_time_ns, odom_state(obj)) for m, obj in bag.decoded("/odom_ned")]
    assert [t for t, _ in odom] == [k * TICK for k in range(len(odom))]  # a gap-free prefix
    assert odom[-1][0] >= round((end - 1.0) * 1e9)  # at most flush_period (+ a tick) lost
    assert [s for _, s in odom] == [odom_state(m) for m in g.resp.odom_ned[: len(odom)]]
    # repaired into a finished file that rosbags reads: the same messages
    report = repair(out, tmp_path / "repaired.mcap")
    assert report.lost and "no footer" in report.lost[-1]
    _, msgs = _rosbags(tmp_path / "repaired.mcap")
    assert [(t, odom_state(m)) for t, m in msgs["/odom_ned"]] == odom
    assert sum(len(m) for m in msgs.values()) == bag.message_count == report.messages


# -- topics outside the contract ---------------------------------------------------------------
class ForeignPublisher(Node):
    """A sensor the project never uses (sensor_msgs/Range, best effort), appearing late, and a
    node stamping in wall-clock epoch time (std_msgs/Header-first messages)."""

    def __init__(self, **kw: Any) -> None:
        super().__init__("foreign_sensor", **kw)
        self.sent = 0
        self._range = self.create_publisher(Range, "sonar/range", qos_profile_sensor_data)
        self._wall = self.create_publisher(Range, "wall_stamped", 10)
        self.create_timer(0.02, self._send)

    def _send(self) -> None:
        msg = Range()
        msg.header.stamp = Time(sec=1_797_000_000, nanosec=0)  # epoch time: no sim clock
        msg.range = float(self.sent)
        self._wall.publish(msg)
        msg.header.stamp = Time(sec=0, nanosec=0)
        self._range.publish(msg)
        self.sent += 1


def test_any_topic_of_any_type_recorded_from_when_its_publisher_appears(ros_context, tmp_path):
    out = tmp_path / "run.mcap"
    topics = ["odom_ned", "/clock", "sonar/range", "wall_stamped", "never/published"]
    g = Graph(  # real time at 2x: the foreign node publishes during a second of wall time
        ros_context,
        subscribers=4,  # guidance, responder (odom, odom_ned), recorder (odom_ned)
        end_time=END,
        time_mode="realtime",
        real_time_factor=2.0,
        recorder={"output": str(out), "topics": topics},
    )
    late = ForeignPublisher(context=ros_context)
    g.ex.add_node(late)
    try:
        assert g.spin_until(lambda: g.rec.done)
    finally:
        late.destroy_node()
        g.shutdown()
    types, msgs = _rosbags(out)
    assert types["/sonar/range"] == "sensor_msgs/msg/Range"
    assert types["/wall_stamped"] == "sensor_msgs/msg/Range"
    assert "/never/published" not in types
    assert len(msgs["/sonar/range"]) > 10 and len(msgs["/wall_stamped"]) > 10
    assert len(msgs["/odom_ned"]) == 41  # nothing of the graph's own topics lost
    with open_bag(out) as bag:
        # the epoch-stamped messages were logged at the sim clock: the bag spans the run only
        assert bag.end_time_ns - bag.start_time_ns <= END * 1e9
        offered = yaml.safe_load(bag.topic("/sonar/range").offered_qos_profiles)
        assert offered[0]["reliability"] == "best_effort"  # like its publisher


# -- bad parameters -----------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("params", "match"),
    [
        ({}, "output = '': a bag path is required"),
        ({"output": ""}, "output"),
        ({"compression": "bzip2"}, "compression = 'bzip2' is not one of: zstd, lz4, none"),
        ({"layout": "folder"}, "layout"),
        ({"flush_period": -1.0}, "flush_period"),
        ({"topics": ["odom", "so nar!"]}, "'so nar!' is not a ROS topic name"),
        ({"topics": ["odom", "/sonar:not a type"]}, "is not a ROS topic name"),
        ({"topics": ["odom", "/odom"]}, "listed twice"),
    ],
)
def test_bad_parameters_are_clear_errors(ros_context, tmp_path, params, match):
    values = {"output": str(tmp_path / "x.mcap"), **params} if params != {} else {}
    with pytest.raises(ConfigError, match=match):
        RecorderNode(context=ros_context, parameter_overrides=_p(**values))
    assert not (tmp_path / "x.mcap").exists()


def test_existing_bag_is_not_overwritten_unless_asked(ros_context, tmp_path):
    out = tmp_path / "old.mcap"
    out.write_bytes(b"keep")
    with pytest.raises(ConfigError, match="file exists"):
        RecorderNode(context=ros_context, parameter_overrides=_p(output=str(out)))
    assert out.read_bytes() == b"keep"
    node = RecorderNode(
        context=ros_context, parameter_overrides=_p(output=str(out), overwrite=True)
    )
    node.close()
    node.destroy_node()
    assert open_bag(out, allow_empty=True).message_count == 0


def test_bad_parameter_on_the_command_line_exits_2(ros_domain, tmp_path):
    proc = _recorder_process(f"output:={tmp_path / 'x.mcap'}", "compression:=bzip2")
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 2
    assert "error:" in err and "compression" in err and "Traceback" not in err


# -- pure helpers -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("head", "fmt"), [(b"\x00\x01\x00\x00", "<iI"), (b"\x00\x00\x00\x00", ">iI")]
)
def test_stamp_read_from_raw_cdr_in_either_byte_order(head, fmt):
    data = head + struct.pack(fmt, 12, 345) + b"\x00" * 8
    assert cdr_stamp_ns(data) == 12_000_000_345
    assert cdr_stamp_ns(head + struct.pack(fmt, -1, 0) + b"\x00" * 8) is None  # before 1970
    assert cdr_stamp_ns(data[:10]) is None
    assert cdr_stamp_ns(b"\x00\x03\x00\x00" + data[4:]) is None  # parameter-list CDR


def test_topic_names_normalised_and_defaults():
    assert parse_topics("/odom, odom_ned clock") == ("odom", "odom_ned", "/clock")
    cfg = RecorderConfig(output="a.mcap", flush_period=0.5)
    assert cfg.topics == ALL_TOPICS and cfg.flush_every_ns == 500_000_000
    assert cfg.compression == "zstd" and cfg.stop_on_finish


# -- a stalled recorder -------------------------------------------------------------------------
@pytest.mark.parametrize("stall", [0.5, 2.0])
def test_stalled_recorder_process_loses_no_tick_with_wait_recorder(ros_context, tmp_path, stall):
    """SIGSTOP/SIGCONT of the recorder mid-run (any scheduling stall). Without the ack the
    publishers' keep_last(10) histories overwrite what the stopped reader has not acknowledged
    (ticks k+1 .. all but the last 10 are lost); with ``wait_recorder`` the run waits."""
    out, end = tmp_path / "stalled.mcap", 10.0
    proc = _recorder_process(f"output:={out}")
    assert wait_for_line(proc, "recording", timeout=30.0), "recorder did not start"
    g = Graph(ros_context, subscribers=5, end_time=end, wait_recorder=True)
    try:
        assert g.spin_until(lambda: len(g.resp.odom_ned) >= 50)
        os.kill(proc.pid, signal.SIGSTOP)
        try:
            stalled_at = len(g.resp.odom_ned)
            g.spin_until(lambda: False, stall)
            assert len(g.resp.odom_ned) <= stalled_at + 1  # the run waited for the recorder
        finally:
            os.kill(proc.pid, signal.SIGCONT)
        assert g.spin_until(lambda: proc.poll() is not None, 60.0)
        assert g.sim.state == "finished"
    finally:
        g.shutdown()
        if proc.poll() is None:
            proc.kill()
    _, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    ticks = [k * TICK for k in range(round(end / 0.05) + 1)]
    bag = open_bag(out)
    assert [m.log_time_ns for m in bag.messages("/odom_ned")] == ticks
    assert [m.log_time_ns for m in bag.messages("/odom")] == ticks
    assert [m.log_time_ns for m in bag.messages("/fins/state")] == ticks[:-1]
    assert [m.log_time_ns for m in bag.messages("/clock")] == ticks  # best effort, yet complete
    assert [m.log_time_ns for m in bag.messages("/fins/rudder_cmd")] == ticks
    expected = bag.metadata_record("auv_bag/expected")
    assert expected is not None and expected["tick_ns"] == str(TICK)
    assert {k: expected[k] for k in ("/odom", "/odom_ned", "/clock")} == dict.fromkeys(
        ("/odom", "/odom_ned", "/clock"), str(len(ticks))
    )
    assert expected["end_ns"] == str(ticks[-1]) and "finished" in expected["source"]
    assert "incomplete" not in err


def test_without_recorder_ack_the_simulator_faults_instead_of_running_ahead(ros_context, tmp_path):
    """wait_recorder with a recorder that never acknowledges: the run faults, naming the ack."""
    g = Graph(
        ros_context,
        subscribers=5,
        end_time=5.0,
        wait_recorder=True,
        command_timeout=0.5,
        recorder={"output": str(tmp_path / "noack.mcap"), "ack": False},
    )
    try:
        node = Node("silent_ack", context=ros_context)  # discovery sees an ack publisher
        node.create_publisher(Time, "recorder/ack", 10)
        g.ex.add_node(node)
        g.nodes.append(node)
        assert g.spin_until(lambda: g.sim.state == "fault")
        assert g.spin_until(lambda: "recorder/ack" in g.resp.last_status().get("message", ""))
        assert "no recorder/ack for tick 0" in g.resp.last_status()["message"]
    finally:
        g.shutdown()


class FutureStamper(Node):
    """Publishes Header-first messages stamped far in the future (year 2033)."""

    def __init__(self, **kw: Any) -> None:
        super().__init__("future_stamper", **kw)
        self.sent = 0
        self._pub = self.create_publisher(Range, "future", 10)
        self.create_timer(0.01, self._send)

    def _send(self) -> None:
        msg = Range()
        msg.header.stamp = Time(sec=2_000_000_000, nanosec=0)
        self._pub.publish(msg)
        self.sent += 1


def test_a_far_future_stamp_neither_stretches_the_bag_nor_stops_the_flushing(ros_context, tmp_path):
    """Then a killed recorder still loses less than about a second of the run."""
    out, end = tmp_path / "future.mcap", 20.0
    proc = _start_recorder(f"output:={out}", "topics:=[odom_ned, odom, future, sim/status]")
    g = Graph(ros_context, subscribers=5, end_time=end, wait_recorder=True)
    stamper = FutureStamper(context=ros_context)  # once the simulator is up (its status at t = 0)
    g.ex.add_node(stamper)
    g.nodes.append(stamper)
    _kill_after_the_last_flush(
        g, proc, out, end, first=lambda: wait_for_line(proc, "recording future (", timeout=30.0)
    )
    with pytest.warns(TruncatedBagWarning):
        bag = open_bag(out)
    odom = [m.log_time_ns for m in bag.messages("/odom_ned")]
    assert odom == [k * TICK for k in range(len(odom))]  # a gap-free prefix ...
    assert odom[-1] >= round((end - 1.0) * 1e9)  # ... up to the last whole second flushed
    future = [m.log_time_ns for m in bag.messages("/future")]
    assert future and all(0 <= t <= end * 1e9 for t in future)  # logged at the sim clock
    assert any(t < (end - 1.0) * 1e9 for t in future)  # ... also mid-run
    assert bag.end_time_ns <= end * 1e9
