"""BagWriter: records, channel metadata, QoS YAML, rosbag2 metadata, layouts, flushing, errors."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest
import yaml
from mcap.reader import make_reader
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock

from auv_bag import BagError, BagWriter, message_definition, open_bag, qos_profiles_yaml, type_hash
from auv_contract.interface import CLOCK, LATCHED, ODOM, RELIABLE, SIM_STATUS, Qos

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator

TICK_NS = 10_000_000  # 100 Hz
INF = {"sec": 9223372036, "nsec": 854775807}
NOTE_RELIABLE_YAML = (  # the text rosbag2 (Jazzy) writes for a default reliable publisher
    "- history: keep_last\n  depth: 10\n  reliability: reliable\n"
    "  durability: volatile\n  deadline:\n    sec: 9223372036\n    nsec: 854775807\n"
    "  lifespan:\n    sec: 9223372036\n    nsec: 854775807\n  liveliness: automatic\n"
    "  liveliness_lease_duration:\n    sec: 9223372036\n    nsec: 854775807\n"
    "  avoid_ros_namespace_conventions: false"
)
METADATA_KEYS = [
    "version",
    "storage_identifier",
    "duration",
    "starting_time",
    "message_count",
    "topics_with_message_count",
    "compression_format",
    "compression_mode",
    "relative_file_paths",
    "files",
    "custom_data",
    "ros_distro",
]


def odom_bytes(x: float) -> bytes:
    msg = Odometry()
    msg.header.frame_id = "odom"
    msg.pose.pose.position.x = x
    return serialize_message(msg)


def clock_bytes(t_ns: int) -> bytes:
    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = divmod(t_ns, 1_000_000_000)
    return serialize_message(msg)


def write_run(
    path: Path, ticks: int = 250, payload: list[bytes] | None = None, **options: object
) -> BagWriter:
    """Odometry + clock at 100 Hz from t = 0; returns the (closed) writer.

    ``payload`` replaces the odometry bytes (rclpy leaves CDR padding bytes uninitialised, so two
    serializations of one message may differ in padding).
    """
    with BagWriter(path, **options) as writer:
        writer.add_topic("/remus/odom", ODOM.msg_type, ODOM.qos)
        writer.add_topic("/clock", CLOCK.msg_type, CLOCK.qos)
        for k in range(ticks):
            data = payload[k] if payload else odom_bytes(0.1 * k)
            writer.write("/remus/odom", k * TICK_NS, data)
            writer.write("/clock", k * TICK_NS, clock_bytes(k * TICK_NS))
    return writer


def summary_and_messages(path: Path) -> tuple[Any, Any, list[tuple[str, Any]], dict[str, Any]]:
    """Header, summary, (topic, message) pairs and metadata records of a finished file."""
    with path.open("rb") as stream:
        reader = make_reader(stream)
        header, summary = reader.get_header(), reader.get_summary()
        messages = [(c.topic, m) for _, c, m in reader.iter_messages()]
        metadata = {r.name: r.metadata for r in reader.iter_metadata()}
    return header, summary, messages, metadata


@pytest.mark.parametrize(
    ("qos", "depth", "reliability", "durability"),
    [
        (RELIABLE, 10, "reliable", "volatile"),
        (LATCHED, 1, "reliable", "transient_local"),
        (CLOCK.qos, 1, "best_effort", "volatile"),
    ],
)
def test_qos_yaml_is_the_v9_list(qos: Qos, depth: int, reliability: str, durability: str) -> None:
    expected = {
        "history": "keep_last",
        "depth": depth,
        "reliability": reliability,
        "durability": durability,
        "deadline": INF,
        "lifespan": INF,
        "liveliness": "automatic",
        "liveliness_lease_duration": INF,
        "avoid_ros_namespace_conventions": False,
    }
    assert yaml.safe_load(qos_profiles_yaml(qos)) == [expected]


def test_qos_yaml_text_is_what_rosbag2_writes() -> None:
    assert qos_profiles_yaml(RELIABLE) == NOTE_RELIABLE_YAML


def test_header_schema_channel_and_messages(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    write_run(path, ticks=20)
    header, summary, messages, _ = summary_and_messages(path)
    assert header.profile == "ros2"
    assert header.library.startswith("remus-spiral-autopilot/")
    schemas = {s.name: s for s in summary.schemas.values()}
    assert set(schemas) == {ODOM.msg_type, CLOCK.msg_type}
    odom_schema = schemas[ODOM.msg_type]
    assert odom_schema.encoding == "ros2msg"
    assert odom_schema.data.decode() == message_definition(ODOM.msg_type)
    channels = {c.topic: c for c in summary.channels.values()}
    assert channels["/remus/odom"].message_encoding == "cdr"
    assert channels["/remus/odom"].metadata == {
        "offered_qos_profiles": NOTE_RELIABLE_YAML,
        "topic_type_hash": type_hash(ODOM.msg_type),
    }
    clock_qos = yaml.safe_load(channels["/clock"].metadata["offered_qos_profiles"])
    assert clock_qos[0]["reliability"] == "best_effort"
    assert summary.statistics.message_count == 40
    odom = [m for topic, m in messages if topic == "/remus/odom"]
    assert [m.log_time for m in odom] == [k * TICK_NS for k in range(20)]
    assert all(m.publish_time == m.log_time for _, m in messages)  # deterministic default
    assert [m.sequence for m in odom] == list(range(20))
    assert deserialize_message(odom[3].data, Odometry).pose.pose.position.x == 0.1 * 3


def test_rosbag2_metadata_record_is_a_complete_v9_bag_metadata(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    writer = write_run(path, ticks=150)
    _, _, _, records = summary_and_messages(path)
    meta = yaml.safe_load(records["rosbag2"]["serialized_metadata"])
    assert list(meta) == METADATA_KEYS
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap"
    assert meta["ros_distro"] == "jazzy"
    assert meta["message_count"] == 300 == writer.message_count
    assert meta["duration"] == {"nanoseconds": 149 * TICK_NS}
    assert meta["starting_time"] == {"nanoseconds_since_epoch": 0}
    assert meta["compression_format"] == "" and meta["compression_mode"] == ""
    assert meta["relative_file_paths"] == ["run.mcap"]
    assert meta["files"] == [
        {
            "path": "run.mcap",
            "starting_time": {"nanoseconds_since_epoch": 0},
            "duration": {"nanoseconds": 149 * TICK_NS},
            "message_count": 300,
        }
    ]
    assert meta["custom_data"] == {}
    odom = meta["topics_with_message_count"][0]
    assert odom["message_count"] == 150
    assert odom["topic_metadata"] == {
        "name": "/remus/odom",
        "type": ODOM.msg_type,
        "serialization_format": "cdr",
        "offered_qos_profiles": yaml.safe_load(NOTE_RELIABLE_YAML),
        "type_description_hash": type_hash(ODOM.msg_type),
    }


def test_directory_layout_writes_metadata_yaml(tmp_path: Path) -> None:
    bag = tmp_path / "spiral"
    write_run(bag, ticks=10, layout="directory", custom_data={"seed": "7"})
    assert sorted(p.name for p in bag.iterdir()) == ["metadata.yaml", "spiral_0.mcap"]
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    _, _, _, records = summary_and_messages(bag / "spiral_0.mcap")
    assert info == yaml.safe_load(records["rosbag2"]["serialized_metadata"])
    assert info["relative_file_paths"] == ["spiral_0.mcap"]
    assert info["custom_data"] == {"seed": "7"}


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_compression_per_chunk(tmp_path: Path, compression: str) -> None:
    path = tmp_path / "run.mcap"
    write_run(path, ticks=30, compression=compression)
    with path.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    expected = "" if compression == "none" else compression
    assert {c.compression for c in summary.chunk_indexes} == {expected}


def test_flush_closes_a_chunk_every_simulated_second(tmp_path: Path) -> None:
    write_run(tmp_path / "flushed.mcap", ticks=450)  # 4.5 s of sim time
    write_run(tmp_path / "unflushed.mcap", ticks=450, flush_every_ns=None)
    with (tmp_path / "flushed.mcap").open("rb") as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    # chunk boundaries fall between ticks: [0, 1 s), [1 s, 2 s), ...
    assert [(c.message_start_time, c.message_end_time) for c in chunks] == [
        (k * 100 * TICK_NS, min(k * 100 + 99, 449) * TICK_NS) for k in range(5)
    ]
    with (tmp_path / "unflushed.mcap").open("rb") as stream:
        assert len(make_reader(stream).get_summary().chunk_indexes) == 1


def test_a_clock_that_goes_back_does_not_stop_the_flushing(tmp_path: Path) -> None:
    """A first message far ahead (a recorder's wall clock before the simulator ticked) must not
    leave every later chunk in memory until close."""
    path = tmp_path / "back.mcap"
    with BagWriter(path) as writer:
        writer.add_topic("/clock", CLOCK.msg_type, CLOCK.qos)
        writer.write("/clock", 1_797_000_000 * 10**9, clock_bytes(0))
        for k in range(450):
            writer.write("/clock", k * TICK_NS, clock_bytes(k * TICK_NS))
    with path.open("rb") as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    assert len(chunks) >= 5  # still a chunk per simulated second


def test_metadata_records_are_written_on_close(tmp_path: Path) -> None:
    path = tmp_path / "meta.mcap"
    with BagWriter(path) as writer:
        writer.add_topic("/clock", CLOCK.msg_type, CLOCK.qos)
        writer.write("/clock", 0, clock_bytes(0))
        writer.add_metadata("auv_bag/expected", {"tick_ns": 50_000_000})
        with pytest.raises(BagError, match="'rosbag2' metadata record is the writer's own"):
            writer.add_metadata("rosbag2", {})
    assert open_bag(path).metadata_record("auv_bag/expected") == {"tick_ns": "50000000"}
    assert open_bag(path).metadata_record("nothing") is None


def test_identical_runs_give_identical_files(tmp_path: Path) -> None:
    payload = [odom_bytes(0.1 * k) for k in range(120)]
    write_run(tmp_path / "a" / "run.mcap", ticks=120, payload=payload)
    write_run(tmp_path / "b" / "run.mcap", ticks=120, payload=payload)
    assert (tmp_path / "a/run.mcap").read_bytes() == (tmp_path / "b/run.mcap").read_bytes()


def test_close_is_idempotent_and_counts_per_topic(tmp_path: Path) -> None:
    writer = BagWriter(tmp_path / "run.mcap")
    writer.add_topic("/sim/status", "diagnostic_msgs/DiagnosticStatus", SIM_STATUS.qos)
    writer.add_topic("/clock", CLOCK.msg_type, CLOCK.qos)
    writer.write("/clock", 5, clock_bytes(5), publish_time_ns=9)
    writer.close()
    size = (tmp_path / "run.mcap").stat().st_size
    writer.close()
    assert (tmp_path / "run.mcap").stat().st_size == size
    assert writer.closed and writer.topic_counts == {"/sim/status": 0, "/clock": 1}
    _, summary, messages, _ = summary_and_messages(tmp_path / "run.mcap")
    assert {s.name for s in summary.schemas.values()} == {SIM_STATUS.msg_type, CLOCK.msg_type}
    assert [(m.log_time, m.publish_time) for _, m in messages] == [(5, 9)]


def test_context_manager_finishes_the_file_on_error(tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    with pytest.raises(RuntimeError, match="boom"), BagWriter(path) as writer:
        writer.add_topic("/clock", CLOCK.msg_type, CLOCK.qos)
        writer.write("/clock", 0, clock_bytes(0))
        raise RuntimeError("boom")
    _, summary, _, _ = summary_and_messages(path)
    assert summary.statistics.message_count == 1


@pytest.fixture
def writer(tmp_path: Path) -> Iterator[BagWriter]:
    with BagWriter(tmp_path / "errors.mcap") as bag:
        bag.add_topic("/clock", CLOCK.msg_type, CLOCK.qos)
        yield bag


@pytest.mark.parametrize(
    ("action", "match"),
    [
        (lambda w: w.write("/nope", 0, b""), "topic '/nope' was not added"),
        (lambda w: w.add_topic("/clock", CLOCK.msg_type), "registered twice"),
        (lambda w: w.add_topic("/x", "nope_msgs/msg/X"), "unknown message type"),
        (lambda w: w.add_topic("/x", "std_msgs/msg/Empty", Qos(depth=0)), "cannot be recorded"),
        (lambda w: w.add_topic("/x", CLOCK.msg_type, Qos("unknown")), "cannot be recorded"),
        (lambda w: w.write("/clock", -1, b""), r"log_time_ns = -1 ns is outside"),
        (lambda w: w.write("/clock", 0.5, b""), "log_time_ns must be integer ns"),
        (lambda w: w.write("/clock", 0, b"", publish_time_ns=2**63), "publish_time_ns"),
    ],
)
def test_write_errors(writer: BagWriter, action: Callable[[BagWriter], None], match: str) -> None:
    with pytest.raises(BagError, match=match):
        action(writer)


def test_write_after_close_raises(tmp_path: Path) -> None:
    writer = write_run(tmp_path / "run.mcap", ticks=1)
    with pytest.raises(BagError, match=r"run\.mcap: bag writer is closed"):
        writer.write("/clock", 1, clock_bytes(1))


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"compression": "bz2"}, "compression 'bz2' is not one of"),
        ({"layout": "zip"}, "layout 'zip' is not"),
        ({"chunk_size": 0}, "chunk_size must be"),
    ],
)
def test_option_errors(tmp_path: Path, options: dict, match: str) -> None:
    with pytest.raises(BagError, match=match):
        BagWriter(tmp_path / "run.mcap", **options)


def test_existing_bags_are_not_overwritten_unless_asked(tmp_path: Path) -> None:
    write_run(tmp_path / "run.mcap", ticks=1)
    with pytest.raises(BagError, match=r"run\.mcap: file exists"):
        BagWriter(tmp_path / "run.mcap")
    write_run(tmp_path / "run.mcap", ticks=2, overwrite=True)
    write_run(tmp_path / "dir", ticks=1, layout="directory")
    with pytest.raises(BagError, match="bag directory exists and is not empty"):
        BagWriter(tmp_path / "dir", layout="directory")
    write_run(tmp_path / "dir", ticks=2, layout="directory", overwrite=True)
    info = yaml.safe_load((tmp_path / "dir" / "metadata.yaml").read_text())
    assert info["rosbag2_bagfile_information"]["message_count"] == 4
