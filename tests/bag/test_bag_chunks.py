"""The chunk reader: same messages and order as the mcap package, CRC-checked chunks, tables,
and rosbag2 sqlite3 bags."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.records import ChunkIndex
from mcap.writer import CompressionType, IndexType, Writer
from mission_bags import joint_bytes
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Rosbag2Writer
from rosbags.typesys import Stores, get_typestore

from auv_bag import BagError, BagWriter, open_bag
from auv_bag.chunks import chunk_span
from auv_contract.convert import odometry_ned_bytes
from auv_contract.interface import FIN_STATE, ODOM_NED, REFERENCE

TICK_NS = 50_000_000


def write_bag(path: Path, ticks: int = 200, *, origin_ns: int = 0, **options: object) -> Path:
    """Odometry, fins and references per tick (references stamped one tick ahead)."""
    with BagWriter(path, **options) as writer:
        for name, topic in (("/odom_ned", ODOM_NED), ("/fins/state", FIN_STATE),
                            ("/guidance/reference", REFERENCE)):  # fmt: skip
            writer.add_topic(name, topic.msg_type, topic.qos)
        for k in range(ticks):
            t = origin_ns + k * TICK_NS
            state = (0.1 * k, 0.0, 0.02 * k, 0.0, 0.01, 0.003 * k, 1.5, 0, 0, 0, 0, 0.01)
            writer.write(
                "/guidance/reference",
                t + TICK_NS,
                joint_bytes(["depth", "yaw"], [0.02 * k, 0.003 * k], t + TICK_NS),
            )
            writer.write("/odom_ned", t, odometry_ned_bytes(state, t))
            writer.write("/fins/state", t, joint_bytes(["rudder", "stern_plane"], [0.01, -0.02], t))
    return path


def mcap_messages(path: Path) -> list[tuple[str, int, int, int, bytes]]:
    with path.open("rb") as stream:
        return [
            (c.topic, m.log_time, m.publish_time, m.sequence, bytes(m.data))
            for _, c, m in make_reader(stream).iter_messages(log_time_order=True)
        ]


def ours(path: Path) -> list[tuple[str, int, int, int, bytes]]:
    return [(t, lt, pt, seq, bytes(d)) for t, lt, pt, seq, d in open_bag(path).payloads()]


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
def test_payloads_equal_the_mcap_reader_in_log_time_order(tmp_path: Path, compression: str):
    bag = write_bag(tmp_path / "a.mcap", compression=compression, flush_every_ns=TICK_NS * 7)
    expected = mcap_messages(bag)
    assert len(expected) == 600
    assert ours(bag) == expected
    times = [m[1] for m in expected]
    assert times == sorted(times)


def _raw_writer(path: Path, index_types: IndexType, records: list[tuple[int, int]]) -> Path:
    """Messages ``(channel, log time)`` in that file order, small chunks."""
    with path.open("wb") as stream:
        writer = Writer(stream, chunk_size=200, compression=CompressionType.NONE,
                        index_types=index_types)  # fmt: skip
        writer.start(profile="ros2")
        sid = writer.register_schema("std_msgs/msg/Empty", "ros2msg", b"")
        ids = [writer.register_channel(f"/c{c}", "cdr", sid) for c in range(2)]
        for seq, (c, t) in enumerate(records):
            writer.add_message(ids[c], log_time=t, data=bytes(8) + seq.to_bytes(4, "little"),
                               publish_time=t, sequence=seq)  # fmt: skip
        writer.finish()
    return path


@pytest.mark.parametrize("index_types", [IndexType.ALL, IndexType.CHUNK], ids=["all", "chunk"])
def test_overlapping_out_of_order_chunks_and_chunks_without_message_indexes(
    tmp_path: Path, index_types: IndexType
):
    rng = np.random.default_rng(5)
    channels, times = rng.integers(0, 2, 300), rng.integers(0, 40, 300) * 1000
    records = [(int(c), int(t)) for c, t in zip(channels, times, strict=True)]
    bag = _raw_writer(tmp_path / "o.mcap", index_types, records)
    with bag.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert len(summary.chunk_indexes) > 10
    assert all(bool(c.message_index_offsets) == (index_types == IndexType.ALL)
               for c in summary.chunk_indexes)  # fmt: skip
    expected = mcap_messages(bag)
    assert ours(bag) == expected
    tables = open_bag(bag).tables(["/c0", "/c1"])
    for topic, table in tables.items():
        rows = [m for m in expected if m[0] == topic]
        assert [bytes(table.data(k)) for k in range(len(table))] == [m[4] for m in rows]
        assert table.log_times.tolist() == [m[1] for m in rows]


def test_tables_equal_payloads_per_topic(tmp_path: Path):
    bag = write_bag(tmp_path / "a.mcap", flush_every_ns=TICK_NS * 13)
    reader = open_bag(bag)
    topics = ["/odom_ned", "/fins/state", "/guidance/reference"]
    tables = reader.tables(topics)
    for topic in topics:
        rows = [(lt, bytes(d)) for _, lt, _, _, d in reader.payloads(topic)]
        table = tables[topic]
        assert [(int(table.log_times[k]), bytes(table.data(k))) for k in range(len(table))] == rows


def _chunks(path: Path) -> list[ChunkIndex]:
    with path.open("rb") as stream:
        return list(make_reader(stream).get_summary().chunk_indexes)


@pytest.mark.parametrize("compression", ["zstd", "none"])
def test_a_flipped_bit_in_a_chunk_is_an_error_naming_its_time_span(
    tmp_path: Path, compression: str
):
    bag = write_bag(tmp_path / "a.mcap", compression=compression)
    chunk = _chunks(bag)[3]
    data = bytearray(bag.read_bytes())
    data[chunk.chunk_start_offset + chunk.chunk_length - 40] ^= 0x10  # inside the chunk's data
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(bytes(data))
    span = chunk_span(chunk.message_start_time, chunk.message_end_time)
    assert span == "log time 3.000 .. 4.000 s"  # references are stamped a tick ahead
    reader = open_bag(broken)  # the summary is intact
    for read in (
        lambda: list(reader.payloads()),
        lambda: list(reader.messages(["/odom_ned"])),
        lambda: reader.tables(["/odom_ned", "/fins/state"]),
    ):
        with pytest.raises(BagError, match=rf"chunk at byte \d+ \({span}\) is corrupt"):
            read()


def test_a_flipped_bit_in_a_truncated_file_is_an_error_too(tmp_path: Path):
    bag = write_bag(tmp_path / "a.mcap", compression="none")
    chunk = _chunks(bag)[2]
    data = bytearray(bag.read_bytes()[: _chunks(bag)[5].chunk_start_offset])  # no summary
    data[chunk.chunk_start_offset + chunk.chunk_length - 40] ^= 0x01
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(bytes(data))
    with pytest.raises(BagError, match=r"chunk \(log time 2\.000 .. 3\.000 s\) is corrupt"):
        open_bag(cut)


def rosbags_copy(source: Path, out: Path, plugin: StoragePlugin) -> Path:
    """The bag re-written by rosbags (its own schema text, its own storage)."""
    store = get_typestore(Stores.ROS2_JAZZY)
    reader = open_bag(source)
    with Rosbag2Writer(out, version=9, storage_plugin=plugin) as writer:
        conns = {t.name: writer.add_connection(t.name, t.msg_type, typestore=store)
                 for t in reader.topics}  # fmt: skip
        for msg in reader.messages():
            writer.write(conns[msg.topic], msg.log_time_ns, msg.data)
    return out


def test_reads_rosbag2_sqlite3_bags(tmp_path: Path):
    source = write_bag(tmp_path / "a.mcap")
    db = rosbags_copy(source, tmp_path / "db", StoragePlugin.SQLITE3)
    assert sorted(p.suffix for p in db.iterdir()) == [".db3", ".yaml"]
    for path in (db, next(db.glob("*.db3"))):  # directory and bare file
        reader = open_bag(path)
        assert {t.name: t.message_count for t in reader.topics} == {
            t.name: t.message_count for t in open_bag(source).topics
        }
        assert reader.topic("/odom_ned").msg_type == "nav_msgs/msg/Odometry"
        assert "float64[36] covariance" in reader.definition("/odom_ned")
        got = [(m.topic, m.log_time_ns, m.data) for m in reader.messages()]
        assert got == [(m.topic, m.log_time_ns, m.data) for m in open_bag(source).messages()]
        odom = reader.decode(next(reader.messages("/odom_ned")))
        assert odom.child_frame_id == "base_link_fsd"


def test_an_sqlite_file_that_is_not_a_bag(tmp_path: Path):
    import sqlite3

    path = tmp_path / "other.db3"
    with sqlite3.connect(path) as db:
        db.execute("CREATE TABLE things(id INTEGER)")
    with pytest.raises(BagError, match="without rosbag2's topics/messages tables"):
        open_bag(path)


def _damaged(tmp_path: Path, damage: str) -> Path:
    bag = write_bag(tmp_path / "a.mcap")
    chunk = _chunks(bag)[1]
    data = bytearray(bag.read_bytes())
    start = chunk.chunk_start_offset
    if damage == "compression":  # the chunk's compression name: zstd -> zstx
        at = data.index(b"zstd", start)
        data[at + 3] = ord("x")
    elif damage == "size":  # the uncompressed size in the chunk header
        data[start + 9 + 16] ^= 0x01
    elif damage == "message index":  # opcode of the first message index after the chunk
        data[start + chunk.chunk_length] = 0x55
    else:  # the message index's first offset points elsewhere
        at = start + chunk.chunk_length + 15 + 8
        data[at] ^= 0x02
    out = tmp_path / f"{damage.replace(' ', '_')}.mcap"
    out.write_bytes(bytes(data))
    return out


@pytest.mark.parametrize(
    ("damage", "match"),
    [
        ("compression", "unknown compression 'zstx'"),
        ("size", "is corrupt: .*(decompress|bytes after decompression)"),
        ("message index", "bad message index record for channel"),
        ("index offset", "(no message of channel|no message record of channel)"),
    ],
)
def test_damaged_chunk_records_and_message_indexes(tmp_path: Path, damage: str, match: str):
    reader = open_bag(_damaged(tmp_path, damage))
    topics = [t.name for t in reader.topics]
    for read in (lambda: list(reader.payloads()), lambda: reader.tables(topics)):
        with pytest.raises(BagError, match=match):
            read()
