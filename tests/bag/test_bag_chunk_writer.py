"""auv_bag.chunk_writer: the bag writer's own MCAP records against the ``mcap`` library's writer.

The same BagWriter calls are made once on :class:`ChunkedMcapWriter` and once on ``mcap.writer
.Writer`` (through :class:`LibraryMcap`, the interface BagWriter drives, selected only here): the
files must be equal byte for byte, and every reader (mcap summary and streaming, rosbags,
auv_bag.reader) must read the same messages from both; so must a bag cut after a flush.
"""

from __future__ import annotations

import struct
import zlib
from collections import Counter
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import pytest
import zstandard
from mcap.reader import make_reader
from mcap.records import Message
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer
from rosbags.highlevel import AnyReader

import auv_bag.writer
from auv_bag import BagWriter, TruncatedBagWarning, open_bag, repair
from auv_bag.chunk_writer import ChunkedMcapWriter, McapChannel
from auv_bag.recovery import RepairReport
from auv_contract.interface import CLOCK, FIN_STATE, ODOM, ODOM_NED, Qos

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping

TICK_NS = 50_000_000  # 20 Hz
TICKS = 90  # 4.5 s: a flushed chunk per simulated second
MAIN = ("/remus/odom", "/remus/odom_ned", "/remus/fins/state", "/clock")
_LIBRARY_COMPRESSION = {
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
    "none": CompressionType.NONE,
}


class LibraryMcap:
    """:class:`ChunkedMcapWriter`'s interface on ``mcap.writer.Writer``: the reference."""

    def __init__(
        self, stream: IO[bytes], *, profile: str, library: str, compression: str, chunk_size: int
    ) -> None:
        self._writer = Writer(
            stream, chunk_size=chunk_size, compression=_LIBRARY_COMPRESSION[compression]
        )
        self._writer.start(profile=profile, library=library)
        self._channels: list[McapChannel] = []
        self._times: list[int] = []

    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        return self._writer.register_schema(name, encoding, data)

    def add_channel(
        self, topic: str, encoding: str, schema_id: int, metadata: Mapping[str, str]
    ) -> McapChannel:
        channel_id = self._writer.register_channel(topic, encoding, schema_id, dict(metadata))
        self._channels.append(McapChannel(channel_id, topic))
        return self._channels[-1]

    def add_message(
        self, channel: McapChannel, log_time: int, publish_time: int, sequence: int, data: bytes
    ) -> None:
        self._writer.add_message(channel.id, log_time, data, publish_time, sequence)
        channel.count += 1
        self._times.append(log_time)

    def add_metadata(self, name: str, metadata: Mapping[str, str]) -> None:
        self._writer.add_metadata(name, dict(metadata))

    def flush(self) -> None:
        self._writer.flush()

    def finish(self) -> None:
        self._writer.finish()

    @property
    def message_count(self) -> int:
        return len(self._times)

    @property
    def message_start(self) -> int | None:
        return min(self._times, default=None)

    @property
    def message_end(self) -> int:
        return max(self._times, default=0)


def payload(k: int, size: int) -> bytes:
    """``size`` bytes that identify tick ``k`` (compressible, like CDR floats)."""
    return (struct.pack("<d", 0.1 * k) * (size // 8 + 1))[:size]


def tick_run(writer: BagWriter, ticks: int = TICKS, cut: Path | None = None) -> None:
    """Graph-shaped ticks: odometry (two topics, one schema), fins, clock; a topic added mid-run,
    one never written, publish times apart from log times, a clock that goes back; metadata.
    ``cut``: where to copy the file as it is on disk half-way (a killed writer's file)."""
    writer.add_topic("/remus/odom", ODOM.msg_type, ODOM.qos)
    writer.add_topic("/remus/odom_ned", ODOM_NED.msg_type, ODOM_NED.qos)
    writer.add_topic("/remus/fins/state", FIN_STATE.msg_type, FIN_STATE.qos)
    writer.add_topic("/never", "std_msgs/msg/Empty", Qos(depth=1))
    writer.add_topic("/clock", CLOCK.msg_type, CLOCK.qos)
    for k in range(ticks):
        t = k * TICK_NS
        if k == ticks // 3:
            writer.add_topic("/late", "std_msgs/msg/String", Qos("best_effort"))
        if k == ticks // 2 and cut is not None:
            cut.write_bytes(writer.data_path.read_bytes())
        writer.write("/remus/odom", t, payload(k, 700))
        writer.write("/remus/odom_ned", t, payload(-k, 700), publish_time_ns=t + 123)
        writer.write("/remus/fins/state", t, bytearray(payload(k, 100)))
        writer.write("/clock", t, memoryview(payload(k, 12)))
        if k >= ticks // 3:
            writer.write("/late", t + 1, payload(k, 40))
    writer.write("/clock", TICK_NS, payload(-1, 12))  # back by more than two flush periods
    writer.add_metadata("auv_bag/expected", {"tick_ns": str(TICK_NS)})
    writer.add_metadata("notes", {"ü": "ß"})


def write_both(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    script: Callable[..., None] = tick_run,
    **options: Any,
) -> tuple[Path, Path]:
    """``(library bag, own bag)`` of the same script and options (same header library text)."""
    paths = []
    for name, backend in (("library", LibraryMcap), ("own", ChunkedMcapWriter)):
        monkeypatch.setattr(auv_bag.writer, "ChunkedMcapWriter", backend)
        path = tmp_path / name / "run.mcap"
        with BagWriter(path, library="test/1", **options) as writer:
            script(writer, cut=tmp_path / name / "cut.mcap")
        paths.append(path)
    monkeypatch.undo()
    return paths[0], paths[1]


def mcap_messages(path: Path) -> list[tuple[Any, ...]]:
    """Summary-based read (chunk CRCs checked): channel, topic, schema and the message fields."""
    with path.open("rb") as stream:
        reader = make_reader(stream, validate_crcs=True)
        return [
            (c.id, c.topic, s.name if s else None, m.log_time, m.publish_time, m.sequence, m.data)
            for s, c, m in reader.iter_messages(log_time_order=False)
        ]


def streamed_messages(path: Path) -> list[tuple[Any, ...]]:
    """Forward scan (chunk CRCs checked): the message fields in file order."""
    with path.open("rb") as stream:
        records = StreamReader(stream, validate_crcs=True).records
        return [
            (r.channel_id, r.log_time, r.publish_time, r.sequence, r.data)
            for r in records
            if isinstance(r, Message)
        ]


def rosbags_messages(path: Path) -> list[tuple[str, str, int, bytes]]:
    with AnyReader([path]) as reader:
        return [(c.topic, c.msgtype, t, bytes(raw)) for c, t, raw in reader.messages()]


def own_messages(path: Path) -> list[tuple[Any, ...]]:
    return [
        (m.topic, m.msg_type, m.log_time_ns, m.publish_time_ns, m.sequence, bytes(m.data))
        for m in open_bag(path).messages()
    ]


def expected_count() -> int:
    return 4 * TICKS + (TICKS - TICKS // 3) + 1


@pytest.mark.parametrize("compression", ["zstd", "lz4", "none"])
@pytest.mark.parametrize(
    "options",
    [{}, {"chunk_size": 3000}, {"flush_every_ns": None}],
    ids=["flushed", "small-chunks", "unflushed"],
)
def test_same_bytes_and_messages_as_the_library(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, compression: str, options: dict
) -> None:
    library, own = write_both(tmp_path, monkeypatch, compression=compression, **options)
    assert own.read_bytes() == library.read_bytes()
    assert (tmp_path / "own/cut.mcap").read_bytes() == (tmp_path / "library/cut.mcap").read_bytes()
    for read in (mcap_messages, streamed_messages, rosbags_messages, own_messages):
        messages = read(own)
        assert len(messages) == expected_count()
        assert messages == read(library), read.__name__
    stored = sorted(own_messages(own), key=lambda m: (m[0], m[4]))  # topic, sequence
    assert [m[5] for m in stored if m[0] == "/remus/fins/state"] == [  # bytearray in
        payload(k, 100) for k in range(TICKS)
    ]
    assert [m[5] for m in stored if m[0] == "/clock"] == [  # memoryview in
        *(payload(k, 12) for k in range(TICKS)),
        payload(-1, 12),
    ]
    assert {m[3] - m[2] for m in stored if m[0] == "/remus/odom_ned"} == {123}


def test_summary_statistics_and_chunk_crcs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    library, own = write_both(tmp_path, monkeypatch, chunk_size=3000)
    summaries = []
    for path in (library, own):
        with path.open("rb") as stream:
            summaries.append(make_reader(stream).get_summary())
    ref, summary = summaries
    stats = summary.statistics
    assert stats == ref.statistics
    assert stats.message_count == expected_count()
    assert stats.channel_message_counts == {1: TICKS, 2: TICKS, 3: TICKS, 5: TICKS + 1, 6: 60}
    assert (stats.message_start_time, stats.message_end_time) == (0, (TICKS - 1) * TICK_NS + 1)
    assert stats.chunk_count == len(summary.chunk_indexes) > 5  # full chunks and flushes
    assert summary.chunk_indexes == ref.chunk_indexes
    assert summary.channels == ref.channels and summary.schemas == ref.schemas
    data = own.read_bytes()
    for index in summary.chunk_indexes:
        at = index.chunk_start_offset + 9 + 24
        (crc,) = struct.unpack_from("<I", data, at)
        name_len = struct.unpack_from("<I", data, at + 4)[0]
        at += 8 + name_len
        (size,) = struct.unpack_from("<Q", data, at)
        records = zstandard.ZstdDecompressor().decompress(data[at + 8 : at + 8 + size])
        assert crc == zlib.crc32(records) != 0
        assert len(records) == index.uncompressed_size


def test_a_bag_cut_after_a_flush_reads_and_repairs_as_before(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    write_both(tmp_path, monkeypatch)
    cuts = [tmp_path / name / "cut.mcap" for name in ("library", "own")]
    reads = []
    for cut in cuts:
        with pytest.warns(TruncatedBagWarning):
            assert open_bag(cut).truncated
            messages = own_messages(cut)
        # the flush before tick 40 (2 s) is the last one before the cut at tick 45
        assert Counter(m[0] for m in messages) == {**dict.fromkeys(MAIN, 40), "/late": 10}
        assert cut.read_bytes() == cut.with_name("run.mcap").read_bytes()[: cut.stat().st_size]
        report = repair(cut, cut.with_name("fixed.mcap"))
        reads.append((messages, _report(report), rosbags_messages(cut.with_name("fixed.mcap"))))
    assert reads[1] == reads[0]
    assert len(reads[1][2]) == len(reads[1][0])


def _report(report: RepairReport) -> dict[str, Any]:
    out = report.as_dict()
    del out["source"], out["output"]
    return out


def test_empty_bags_are_the_same(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def topics_only(writer: BagWriter, cut: Path) -> None:
        writer.add_topic("/clock", CLOCK.msg_type, CLOCK.qos)
        writer.flush()

    library, own = write_both(tmp_path, monkeypatch, topics_only)
    assert own.read_bytes() == library.read_bytes()
    library, own = write_both(tmp_path / "none", monkeypatch, lambda writer, cut: None)
    assert own.read_bytes() == library.read_bytes()
    assert open_bag(own, allow_empty=True).message_count == 0


def test_unknown_compression_is_a_value_error(tmp_path: Path) -> None:
    with (tmp_path / "x.mcap").open("wb") as stream, pytest.raises(ValueError, match="bz2"):
        ChunkedMcapWriter(stream, profile="ros2", library="x", compression="bz2")
