"""BagReader, third-party readers on our bags, our reader on rosbags' bags, truncation, errors."""

from __future__ import annotations

import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from mcap.reader import make_reader
from mcap.writer import Writer
from mcap_ros2.decoder import DecoderFactory
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.highlevel import AnyReader
from rosbags.interfaces import Qos as RosbagsQos
from rosbags.interfaces import QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import Reader as Rosbag2Reader
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Rosbag2Writer
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from auv_bag import BagError, BagWriter, TruncatedBagWarning, message_definition, open_bag
from auv_contract.interface import CLOCK, FIN_STATE, ODOM, SIM_STATUS

TICK_NS = 10_000_000  # 100 Hz
TICKS = 120
TOPICS = {
    "/remus/odom": ODOM,
    "/remus/fins/state": FIN_STATE,
    "/remus/sim/status": SIM_STATUS,
    "/clock": CLOCK,
}


def tick_messages(k: int) -> list[tuple[str, object]]:
    """The messages of tick k (status only on tick 0), with values that identify the tick."""
    t_ns = k * TICK_NS
    odom = Odometry()
    odom.header.frame_id, odom.child_frame_id = "odom", "base_link"
    odom.header.stamp.sec, odom.header.stamp.nanosec = divmod(t_ns, 1_000_000_000)
    odom.pose.pose.position.x = 1.5 * k
    fins = JointState(name=["rudder", "stern_plane"], position=[0.01 * k, -0.02 * k])
    # rclpy leaves alignment bytes after an empty float64 sequence, which rosbags rejects
    # ("CDR message size mismatch"); see test_empty_float64_sequences_decode.
    fins.velocity, fins.effort = [0.0, 0.0], [0.0, 0.0]
    clock = Clock()
    clock.clock.sec, clock.clock.nanosec = divmod(t_ns, 1_000_000_000)
    out = [("/remus/odom", odom), ("/remus/fins/state", fins), ("/clock", clock)]
    if k == 0:
        status = DiagnosticStatus(level=DiagnosticStatus.OK, name="auv_sim", message="running")
        status.values = [KeyValue(key="tick", value="0")]
        out.insert(0, ("/remus/sim/status", status))
    return out


def write_sample(path: Path, **options: object) -> Path:
    with BagWriter(path, **options) as writer:
        for name, topic in TOPICS.items():
            writer.add_topic(name, topic.msg_type, topic.qos)
        for k in range(TICKS):
            for name, msg in tick_messages(k):
                writer.write(name, k * TICK_NS, serialize_message(msg))
    return path


EXPECTED_COUNTS = {
    "/remus/odom": TICKS,
    "/remus/fins/state": TICKS,
    "/remus/sim/status": 1,
    "/clock": TICKS,
}


@pytest.fixture
def bare(tmp_path: Path) -> Path:
    return write_sample(tmp_path / "run.mcap")


@pytest.fixture
def bag_dir(tmp_path: Path) -> Path:
    return write_sample(tmp_path / "spiral", layout="directory", compression="lz4")


# -- third-party readers on our bags -----------------------------------------------------------


@pytest.mark.parametrize("layout", ["file", "directory"])
def test_rosbags_anyreader_reads_and_decodes(bare: Path, bag_dir: Path, layout: str) -> None:
    path = bare if layout == "file" else bag_dir  # directory: AnyReader also checks the RIHS01 hash
    with AnyReader([path]) as reader:
        assert {c.topic: c.msgcount for c in reader.connections} == EXPECTED_COUNTS
        assert {c.topic: c.msgtype for c in reader.connections} == {
            n: t.msg_type for n, t in TOPICS.items()
        }
        assert reader.message_count == 3 * TICKS + 1
        assert reader.duration == (TICKS - 1) * TICK_NS + 1  # rosbags counts end - start + 1
        decoded = {}
        for connection, timestamp, raw in reader.messages():
            decoded.setdefault(connection.topic, []).append(
                (timestamp, reader.deserialize(raw, connection.msgtype))
            )
    t_ns, odom = decoded["/remus/odom"][7]
    assert t_ns == 7 * TICK_NS
    assert (odom.pose.pose.position.x, odom.header.frame_id, odom.child_frame_id) == (
        1.5 * 7,
        "odom",
        "base_link",
    )
    fins = decoded["/remus/fins/state"][10][1]
    assert fins.name == ["rudder", "stern_plane"]
    assert list(fins.position) == pytest.approx([0.1, -0.2])
    status = decoded["/remus/sim/status"][0][1]
    assert status.message == "running"
    assert (status.values[0].key, status.values[0].value) == ("tick", "0")
    last = decoded["/clock"][-1][1].clock
    assert last.sec * 1_000_000_000 + last.nanosec == (TICKS - 1) * TICK_NS


def test_rosbags_raw_reader_reads_directory_metadata(bag_dir: Path) -> None:
    with Rosbag2Reader(bag_dir) as reader:
        assert reader.message_count == 3 * TICKS + 1
        assert reader.ros_distro == "jazzy"
        odom = next(c for c in reader.connections if c.topic == "/remus/odom")
        assert odom.ext.offered_qos_profiles[0].reliability == QosReliability.RELIABLE
        assert odom.ext.offered_qos_profiles[0].depth == 10


def test_mcap_ros2_decoder_reads_bare_file(bare: Path) -> None:
    with bare.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        xs = [m.pose.pose.position.x for _, _, _, m in reader.iter_decoded_messages("/remus/odom")]
    assert xs == [1.5 * k for k in range(TICKS)]


# -- our reader ------------------------------------------------------------------------------


@pytest.mark.parametrize("layout", ["file", "directory"])
def test_reader_lists_topics_and_decodes(bare: Path, bag_dir: Path, layout: str) -> None:
    reader = open_bag(bare if layout == "file" else bag_dir)
    assert not reader.truncated and reader.profile == "ros2"
    assert {t.name: t.message_count for t in reader.topics} == EXPECTED_COUNTS
    odom = reader.topic("/remus/odom")
    assert odom.msg_type == ODOM.msg_type and odom.serialization_format == "cdr"
    assert yaml.safe_load(odom.offered_qos_profiles)[0]["depth"] == 10
    assert odom.type_hash.startswith("RIHS01_")
    assert (reader.start_time_ns, reader.end_time_ns) == (0, (TICKS - 1) * TICK_NS)
    assert reader.metadata["message_count"] == reader.message_count == 3 * TICKS + 1
    fins = [(m.log_time_ns, msg.position[1]) for m, msg in reader.decoded("/remus/fins/state")]
    assert fins == [(k * TICK_NS, pytest.approx(-0.02 * k)) for k in range(TICKS)]


def test_raw_bytes_roundtrip_through_rclpy_and_log_time_order(bare: Path) -> None:
    messages = list(open_bag(bare).messages(["/remus/odom", "/clock"]))
    assert len(messages) == 2 * TICKS
    times = [m.log_time_ns for m in messages]
    assert times == sorted(times)
    first = next(m for m in messages if m.topic == "/remus/odom" and m.log_time_ns == 3 * TICK_NS)
    assert first.publish_time_ns == first.log_time_ns and first.sequence == 3
    assert deserialize_message(first.data, Odometry).pose.pose.position.x == 4.5


def test_empty_float64_sequences_decode(tmp_path: Path) -> None:
    """rclpy pads after empty velocity/effort (8 bytes more than rosbags accepts); we decode it."""
    msg = JointState(name=["rudder"], position=[0.25])
    data = serialize_message(msg)
    with BagWriter(tmp_path / "fins.mcap") as writer:
        writer.add_topic("/fins", FIN_STATE.msg_type, FIN_STATE.qos)
        writer.write("/fins", 0, data)
    reader = open_bag(tmp_path / "fins.mcap")
    ((_, decoded),) = reader.decoded()
    assert decoded.name == ["rudder"]
    assert (list(decoded.position), list(decoded.velocity)) == ([0.25], [])
    assert next(reader.messages()).data == data  # stored as given, padding included


def kill_writer_script(path: Path, layout: str, ticks: int) -> str:
    return textwrap.dedent(
        f"""
        import os
        from rclpy.serialization import serialize_message
        from rosgraph_msgs.msg import Clock
        from auv_bag import BagWriter
        writer = BagWriter({str(path)!r}, layout={layout!r})
        writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        for k in range({ticks}):
            msg = Clock()
            msg.clock.sec, msg.clock.nanosec = divmod(k * {TICK_NS}, 1_000_000_000)
            writer.write("/clock", k * {TICK_NS}, serialize_message(msg))
        os._exit(0)  # killed: no close(), no finish()
        """
    )


@pytest.mark.parametrize("layout", ["file", "directory"])
def test_killed_writer_is_recovered_up_to_the_last_flush(tmp_path: Path, layout: str) -> None:
    path = tmp_path / ("killed.mcap" if layout == "file" else "killed")
    script = kill_writer_script(path, layout, ticks=350)  # 3.5 s; flushed at 1 s, 2 s, 3 s
    subprocess.run([sys.executable, "-c", script], check=True, timeout=60)
    with pytest.warns(TruncatedBagWarning, match="no footer"):
        reader = open_bag(path)
    assert reader.truncated and reader.metadata is None
    clocks = [msg.clock for _, msg in reader.decoded("/clock")]
    assert len(clocks) == 300 == reader.topic("/clock").message_count
    assert (clocks[-1].sec, clocks[-1].nanosec) == (2, 990_000_000)


def test_killed_before_first_flush_is_an_empty_bag(tmp_path: Path) -> None:
    path = tmp_path / "early.mcap"
    subprocess.run([sys.executable, "-c", kill_writer_script(path, "file", 50)], check=True)
    with (
        pytest.warns(TruncatedBagWarning),
        pytest.raises(BagError, match=r"no messages.*truncated"),
    ):
        open_bag(path)


def test_truncated_copy_of_a_flushed_file_mid_chunk(bare: Path, tmp_path: Path) -> None:
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(bare.read_bytes()[: bare.stat().st_size // 2])  # inside a chunk or summary
    with pytest.warns(TruncatedBagWarning):
        reader = open_bag(cut)
    assert reader.truncated and 0 < reader.message_count < 3 * TICKS + 1
    assert [m.log_time_ns for m in reader.messages("/clock")] == [
        k * TICK_NS for k in range(reader.topic("/clock").message_count)
    ]


def test_reads_bags_written_by_rosbags(tmp_path: Path) -> None:
    typestore = get_typestore(Stores.ROS2_JAZZY)
    inf = QosTime(sec=9223372036, nsec=854775807)
    qos = RosbagsQos(
        QosHistory.KEEP_LAST, 10, QosReliability.RELIABLE, QosDurability.VOLATILE, inf, inf,
        QosLiveliness.AUTOMATIC, inf, False,
    )  # fmt: skip
    path = tmp_path / "rosbags_bag"
    with Rosbag2Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(
            "/odom", ODOM.msg_type, typestore=typestore, offered_qos_profiles=[qos]
        )
        for k in range(25):
            odom = dict(tick_messages(k))["/remus/odom"]
            writer.write(conn, 1_000 + k, serialize_message(odom))
    for bag in (path, next(path.glob("*.mcap"))):
        reader = open_bag(bag)
        assert [(t.name, t.msg_type, t.message_count) for t in reader.topics] == [
            ("/odom", ODOM.msg_type, 25)
        ]
        assert reader.library.startswith("rosbags")
        qos_list = yaml.safe_load(reader.topic("/odom").offered_qos_profiles)
        assert qos_list[0]["history"] == "keep_last"
        xs = [msg.pose.pose.position.x for _, msg in reader.decoded()]
        assert xs == [1.5 * k for k in range(25)]
    assert open_bag(path).topic("/odom").type_hash == typestore.hash_rihs01(ODOM.msg_type)


def test_directory_with_two_files_is_merged_in_log_time_order(tmp_path: Path) -> None:
    bag = tmp_path / "split"
    for i in range(2):
        with BagWriter(bag / f"split_{i}.mcap") as writer:
            writer.add_topic("/clock", CLOCK.msg_type, CLOCK.qos)
            for k in range(i, 10, 2):
                writer.write("/clock", k, serialize_message(Clock()))
    info = {"storage_identifier": "mcap", "relative_file_paths": ["split_0.mcap", "split_1.mcap"]}
    (bag / "metadata.yaml").write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}))
    reader = open_bag(bag)
    assert reader.topic("/clock").message_count == 10
    assert [m.log_time_ns for m in reader.messages()] == list(range(10))
    table = reader.tables(["/clock"])["/clock"]
    assert table.log_times.tolist() == list(range(10))
    assert [bytes(table.data(k)) for k in range(10)] == [m.data for m in reader.messages()]


# -- errors ----------------------------------------------------------------------------------


def test_missing_path(tmp_path: Path) -> None:
    with pytest.raises(BagError, match=r"nope\.mcap: no such bag file or directory"):
        open_bag(tmp_path / "nope.mcap")


@pytest.mark.parametrize(
    ("content", "match"),
    [(b"", r"empty file \(0 bytes\)"), (b"#ROSBAG V2.0\n" + bytes(64), "not an MCAP file")],
)
def test_not_an_mcap_file(tmp_path: Path, content: bytes, match: str) -> None:
    (tmp_path / "x.mcap").write_bytes(content)
    with pytest.raises(BagError, match=match):
        open_bag(tmp_path / "x.mcap")


def test_bag_without_messages(tmp_path: Path) -> None:
    with BagWriter(tmp_path / "empty.mcap") as writer:
        writer.add_topic("/clock", CLOCK.msg_type, CLOCK.qos)
    with pytest.raises(BagError, match=r"empty\.mcap: bag contains no messages"):
        open_bag(tmp_path / "empty.mcap")
    assert open_bag(tmp_path / "empty.mcap", allow_empty=True).message_count == 0


def test_unknown_topic(bare: Path) -> None:
    reader = open_bag(bare)
    with pytest.raises(BagError, match=r"no topic '/odom' in the bag; topics: \['/clock'"):
        list(reader.messages(["/odom"]))
    with pytest.raises(BagError, match="no topic '/odom'"):
        reader.topic("/odom")


def raw_mcap(path: Path, schema_id: int | None, encoding: str = "cdr") -> Path:
    """A file with one channel; ``schema_id=None`` registers a real schema, else uses the id."""
    with path.open("wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2", library="test")
        if schema_id is None:
            text = message_definition(CLOCK.msg_type).encode()
            schema_id = writer.register_schema(CLOCK.msg_type, "ros2msg", text)
        channel = writer.register_channel("/clock", encoding, schema_id)
        writer.add_message(channel, log_time=1, data=b"{}", publish_time=1)
        writer.finish()
    return path


@pytest.mark.parametrize("schema_id", [0, 42])
def test_channel_without_schema(tmp_path: Path, schema_id: int) -> None:
    with pytest.raises(BagError, match=r"channel 1 \(topic '/clock'\) has no schema"):
        open_bag(raw_mcap(tmp_path / "noschema.mcap", schema_id))


def test_decoding_a_non_cdr_channel(tmp_path: Path) -> None:
    reader = open_bag(raw_mcap(tmp_path / "json.mcap", None, encoding="json"))
    message = next(reader.messages())
    assert message.data == b"{}"
    with pytest.raises(BagError, match=r"'/clock' is 'json'.*only cdr"):
        reader.decode(message)


def test_bad_cdr_bytes(tmp_path: Path) -> None:
    reader = open_bag(raw_mcap(tmp_path / "bad.mcap", None))
    with pytest.raises(BagError, match="cannot decode '/clock' at 1 ns"):
        reader.decode(next(reader.messages()))


def test_directory_errors(tmp_path: Path, bag_dir: Path) -> None:
    (tmp_path / "void").mkdir()
    with pytest.raises(BagError, match=r"neither metadata\.yaml nor a \.mcap or \.db3 file"):
        open_bag(tmp_path / "void")
    (tmp_path / "void" / "metadata.yaml").write_text("just: text\n")
    with pytest.raises(BagError, match="not a rosbag2 metadata file"):
        open_bag(tmp_path / "void")
    shutil.copy(bag_dir / "metadata.yaml", tmp_path / "void" / "metadata.yaml")
    with pytest.raises(BagError, match=r"data files are missing: \[.*spiral_0\.mcap"):
        open_bag(tmp_path / "void")
