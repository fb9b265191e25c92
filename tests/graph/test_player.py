"""``auv-play`` on DDS: an outside rclpy node receives every message of a bag written by the
rosbags writer, in order, as the recorded bytes, on the recorded QoS, with ``/clock`` equal to
the log times; the pause services step and resume, and so does the space key of a terminal;
SIGTERM ends a looping playback with exit 0.

Timing is measured by ``bench/bench_player.py``, not asserted here."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from conftest import wait_for
from foreign_bags import foreign_log_times, write_foreign_bag

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
TOPICS = {
    "/sonar/range": "sensor_msgs/msg/Range",
    "/note": "std_msgs/msg/String",
    "/heartbeat": "std_msgs/msg/String",
    "/clock": "rosgraph_msgs/msg/Clock",
}


class Listener:
    """Raw subscriptions to the played topics: reliable, transient local for /note, best effort
    for /heartbeat (as recorded: a reliable reader would not match)."""

    def __init__(self, ctx: Any) -> None:
        import rclpy
        from rclpy.experimental import EventsExecutor
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

        from auv_contract.ros.qos import msg_class

        self.node = rclpy.create_node("outside_listener", context=ctx)
        self.got: dict[str, list[bytes]] = {t: [] for t in TOPICS}
        self.order: list[str] = []
        reliable = QoSProfile(depth=1000)
        best_effort = QoSProfile(depth=1000, reliability=ReliabilityPolicy.BEST_EFFORT)
        latched = QoSProfile(depth=1000, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        qos = {"/sonar/range": reliable, "/note": latched, "/heartbeat": best_effort,
               "/clock": reliable}  # fmt: skip
        self.subs = {}
        for topic, msg_type in TOPICS.items():
            self.subs[topic] = self.node.create_subscription(
                msg_class(msg_type), topic, lambda d, t=topic: self._take(t, d), qos[topic],
                raw=True,
            )  # fmt: skip
        self.executor = EventsExecutor(context=ctx)
        self.executor.add_node(self.node)

    def _take(self, topic: str, data: bytes) -> None:
        self.got[topic].append(bytes(data))
        self.order.append(topic)

    def matched(self, *topics: str) -> bool:
        """Whether the subscriptions of ``topics`` have matched a publisher (on the readers'
        side too: a best-effort reader drops the data of a writer it does not know yet)."""
        return all(self.subs[t].get_publisher_count() for t in topics)

    def spin(self) -> None:
        self.executor.spin_once(timeout_sec=0.01)

    def count(self, *topics: str) -> int:
        return sum(len(self.got[t]) for t in topics or ("/sonar/range",))

    def call(self, service: str) -> Any:
        from std_srvs.srv import Trigger

        client = self.node.create_client(Trigger, service)
        assert wait_for(client.service_is_ready, 20.0, self.spin), service
        future = client.call_async(Trigger.Request())
        assert wait_for(future.done, 10.0, self.spin), service
        return future.result()

    def close(self) -> None:
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        self.executor.shutdown(timeout_sec=0.1)


@pytest.fixture
def bag(tmp_path: Path) -> tuple[Path, dict]:
    return tmp_path / "trial", write_foreign_bag(tmp_path / "trial")


def padded(data: bytes) -> bytes:
    """``data`` as a DDS reader gets it: the serialized payload padded to 4 bytes (Fast DDS adds
    the alignment bytes a CDR stream ends on; the recorded bytes are sent as they are)."""
    return data + b"\x00" * (-len(data) % 4)


def _player(bag: Path, *args: str, stdin: int | None = None) -> subprocess.Popen:
    keys = () if stdin is not None else ("--disable-keyboard-controls",)
    return subprocess.Popen(
        [sys.executable, "-m", "auv_bag.ros.player_node", str(bag), "--wait-for-subscribers",
         *keys, *args],
        cwd=ROOT, env=dict(os.environ), stdin=stdin, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


@contextlib.contextmanager
def _playing(
    ctx: Any, bag: Path, *args: str, stdin: int | None = None
) -> Iterator[tuple[subprocess.Popen, Listener]]:
    """The listener, then the player on ``bag``; both ended afterwards."""
    listener = Listener(ctx)
    proc = _player(bag, *args, stdin=stdin)
    try:
        yield proc, listener
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=5)
        listener.close()


def _finish(proc: subprocess.Popen, listener: Listener, timeout: float = 30.0) -> str:
    assert wait_for(lambda: proc.poll() is not None, timeout, listener.spin)
    _, err = proc.communicate(timeout=5)
    return err


def test_every_message_arrives_in_order_as_recorded(ros_context, bag):
    path, written = bag
    with _playing(ros_context, path, "--clock", "--rate", "4", "--start-paused") as (
        proc,
        listener,
    ):
        assert wait_for(lambda: listener.matched(*TOPICS), 20.0, listener.spin)
        node = listener.node
        played = ("/sonar/range", "/note", "/heartbeat")
        infos = [node.get_publishers_info_by_topic(t)[0] for t in played]
        assert listener.call("/player/resume").success
        total = len(written["/sonar/range"]) + len(written["/note"])
        reliable = ("/sonar/range", "/note")
        assert wait_for(lambda: listener.count(*reliable) >= total, 60.0, listener.spin)
        assert wait_for(lambda: len(listener.got["/clock"]) >= 40, 10.0, listener.spin)
        err = _finish(proc, listener)
    assert proc.returncode == 0, err
    assert listener.got["/sonar/range"] == [padded(d) for _, d in written["/sonar/range"]]
    assert listener.got["/note"] == [padded(d) for _, d in written["/note"]]
    assert any(padded(d) != d for _, d in written["/note"])  # the strings end off the 4 bytes
    beats = [padded(d) for _, d in written["/heartbeat"]]  # best effort: in order, maybe fewer
    assert listener.got["/heartbeat"] == [b for b in beats if b in listener.got["/heartbeat"]]
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy

    offered = [(i.qos_profile.reliability, i.qos_profile.durability) for i in infos]
    assert offered == [
        (ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE),
        (ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL),
        (ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE),
    ]  # the recorded offers (a history depth is not discovered)
    from auv_contract.cdr import decode_time

    assert [decode_time(d) for d in listener.got["/clock"]] == foreign_log_times()
    # a clock message goes out before the messages of its time: the first range comes after it
    assert listener.order[0] == "/clock" and listener.order[1] != "/clock"
    assert "skipped /acme/ping [acme_msgs/msg/Ping]: not installed" in err
    assert "finished: 52 messages published, 1 pass(es)" in err


def test_pause_services_step_and_resume(ros_context, bag):
    path, written = bag
    args = ("--start-paused", "--topics", "/sonar/range", "--rate", "4")
    with _playing(ros_context, path, *args) as (proc, listener):
        assert wait_for(lambda: listener.matched("/sonar/range"), 20.0, listener.spin)
        for _ in range(3):
            assert listener.call("/player/play_next").success
        assert wait_for(lambda: listener.count() == 3, 20.0, listener.spin)
        assert not listener.call("/player/pause").success  # already paused
        assert listener.call("/player/resume").success
        assert wait_for(lambda: listener.count() == 40, 30.0, listener.spin)
        err = _finish(proc, listener)
    assert proc.returncode == 0, err
    assert listener.got["/sonar/range"] == [padded(d) for _, d in written["/sonar/range"]]


def test_the_space_key_of_a_terminal_resumes(ros_context, bag):
    import pty

    path, written = bag
    master, slave = pty.openpty()
    args = ("--start-paused", "--topics", "/sonar/range", "--rate", "8")
    try:
        with _playing(ros_context, path, *args, stdin=slave) as (proc, listener):
            assert wait_for(lambda: listener.matched("/sonar/range"), 20.0, listener.spin)
            assert listener.call("/player/play_next").success  # paused: one message
            assert wait_for(lambda: listener.count() == 1, 20.0, listener.spin)
            os.write(master, b" ")
            assert wait_for(lambda: listener.count() == 40, 30.0, listener.spin)
            err = _finish(proc, listener)
    finally:
        os.close(master)
        os.close(slave)
    assert proc.returncode == 0, err
    assert "resumed" in err
    assert listener.got["/sonar/range"] == [padded(d) for _, d in written["/sonar/range"]]


def test_sigterm_ends_a_looping_playback_cleanly(ros_context, bag):
    path, written = bag
    args = ("--loop", "--topics", "/sonar/range", "--rate", "8", "--start-paused")
    with _playing(ros_context, path, *args) as (proc, listener):
        assert wait_for(lambda: listener.matched("/sonar/range"), 20.0, listener.spin)
        assert listener.call("/player/resume").success
        assert wait_for(lambda: listener.count() > 60, 60.0, listener.spin)  # a second pass
        proc.send_signal(signal.SIGTERM)
        err = _finish(proc, listener, timeout=10.0)
    assert proc.returncode == 0, err
    assert "stopped (SIGTERM received)" in err
    got, recorded = listener.got["/sonar/range"], [padded(d) for _, d in written["/sonar/range"]]
    assert got[:40] == recorded and got[40:60] == recorded[:20]
