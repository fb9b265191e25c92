"""One MCAP data file of a bag: its index (from the summary, or a forward scan of a truncated
file) and its messages.

A finished file is read through its summary (schemas, channels, statistics, chunk indexes) and its
messages chunk by chunk (:mod:`auv_bag.chunks`: CRC-checked, by log time). A file without footer
or summary (its writer was killed) is scanned forward with :class:`mcap.stream_reader.StreamReader`
(CRCs checked too); everything up to the last complete record is recovered, in file order, and the
file is ``truncated``. :func:`index_file` also recognises rosbag2's sqlite3 files
(:class:`~auv_bag.db3.Db3File`).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from mcap.exceptions import McapError
from mcap.reader import SeekingReader
from mcap.records import Channel, Chunk, ChunkIndex, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import CRCValidationError, StreamReader
from zstandard import ZstdError  # a dependency of mcap

from auv_bag.chunks import chunk_span, indexed_payloads, indexed_tables
from auv_bag.db3 import SQLITE_MAGIC, Db3File
from auv_bag.errors import BagError

if TYPE_CHECKING:
    from collections.abc import Iterator, Mapping
    from pathlib import Path

    from auv_bag.chunks import Payload
    from auv_bag.columns import MessageTable

__all__ = ["MCAP_MAGIC", "McapFile", "index_file"]

MCAP_MAGIC = b"\x89MCAP0\r\n"
_SCAN_ERRORS = (McapError, EOFError, struct.error, ValueError, RuntimeError, ZstdError)


_CHUNK_CRC_AT = 1 + 8 + 8 + 8 + 8  # opcode, length, start and end time, uncompressed size


@dataclass
class McapFile:
    """What one ``.mcap`` file holds (from its summary or a forward scan)."""

    path: Path
    header: Header | None = None
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    counts: dict[int, int] = field(default_factory=dict)
    start: int | None = None
    end: int | None = None
    rosbag2: str | None = None
    records: dict[str, dict[str, str]] = field(default_factory=dict)  # other Metadata records
    chunk_indexes: list[ChunkIndex] = field(default_factory=list)  # from the summary
    truncated: bool = False

    def add(self, record: object) -> None:
        if isinstance(record, Header):
            self.header = record
        elif isinstance(record, Schema):
            self.schemas[record.id] = record
        elif isinstance(record, Channel):
            self.channels[record.id] = record
        elif isinstance(record, Message):
            self.counts[record.channel_id] = self.counts.get(record.channel_id, 0) + 1
            self.start = record.log_time if self.start is None else min(self.start, record.log_time)
            self.end = record.log_time if self.end is None else max(self.end, record.log_time)
        elif isinstance(record, Metadata) and record.name == "rosbag2":
            self.rosbag2 = record.metadata.get("serialized_metadata")
        elif isinstance(record, Metadata):
            self.records[record.name] = dict(record.metadata)

    @property
    def indexed(self) -> bool:
        """Summary with chunk indexes: read chunk by chunk in log-time order."""
        return bool(self.chunk_indexes)

    def chunks_without_crc(self) -> int:
        """Chunks of an indexed file whose writer stored no CRC-32 (0: every chunk's records are
        checked when read); reads each chunk record's fixed header only."""
        missing = 0
        with self.path.open("rb") as stream:
            for index in self.chunk_indexes:
                stream.seek(index.chunk_start_offset + _CHUNK_CRC_AT)
                if stream.read(4) == b"\x00\x00\x00\x00":
                    missing += 1
        return missing

    def payloads(self, channels: Mapping[int, str]) -> Iterator[Payload]:
        """Messages of ``channels`` (id -> topic): by log time if indexed, else in file order.

        Raises:
            BagError: A damaged chunk (CRC) or, in a finished file, undecodable records.
        """
        with self.path.open("rb") as stream:
            if self.indexed:
                yield from indexed_payloads(stream, self.path, self.chunk_indexes, channels)
                return
            try:
                for record in StreamReader(stream, validate_crcs=True).records:
                    if isinstance(record, Message) and record.channel_id in channels:
                        yield (
                            channels[record.channel_id],
                            record.log_time,
                            record.publish_time,
                            record.sequence,
                            memoryview(record.data),
                        )
            except CRCValidationError as err:
                raise _crc_error(self.path, err) from err
            except _SCAN_ERRORS as err:
                if not self.truncated:
                    raise BagError(f"{self.path}: corrupt MCAP data: {err}") from err

    def tables(self, channels: Mapping[int, str]) -> dict[str, MessageTable]:
        """Messages of ``channels`` as one table per topic (indexed files only)."""
        with self.path.open("rb") as stream:
            return indexed_tables(stream, self.path, self.chunk_indexes, channels)


def _crc_error(path: Path, err: CRCValidationError) -> BagError:
    """A chunk CRC mismatch found by a forward scan, as a BagError naming the chunk."""
    record = err.record
    span = (
        f" ({chunk_span(record.message_start_time, record.message_end_time)})"
        if isinstance(record, Chunk)
        else ""
    )
    return BagError(f"{path}: {type(record).__name__.lower()}{span} is corrupt: {err}")


def index_file(path: Path) -> McapFile | Db3File:
    """Read the summary of a finished file, or scan what there is of an unfinished one."""
    try:
        size = path.stat().st_size
        stream = path.open("rb")
    except OSError as err:
        raise BagError(f"{path}: cannot open bag file: {err}") from err
    with stream:
        if size == 0:
            raise BagError(f"{path}: empty file (0 bytes), not an MCAP bag")
        head = stream.read(len(SQLITE_MAGIC))
        if head == SQLITE_MAGIC:
            return Db3File(path)
        if head[: len(MCAP_MAGIC)] != MCAP_MAGIC:
            raise BagError(
                f"{path}: not an MCAP file nor an SQLite database (bad magic {head[:8]!r})"
            )
        stream.seek(-len(MCAP_MAGIC), 2)
        if size > 2 * len(MCAP_MAGIC) and stream.read() == MCAP_MAGIC:
            stream.seek(0)  # SeekingReader starts by reading the leading magic
            info = _from_summary(path, stream)
            if info is not None:
                return info
        info = McapFile(path, truncated=True)
        stream.seek(0)
        try:
            for record in StreamReader(stream, validate_crcs=True).records:
                info.add(record)
                if isinstance(record, Footer):
                    info.truncated = False
        except CRCValidationError as err:
            raise _crc_error(path, err) from err
        except _SCAN_ERRORS:
            info.truncated = True
        return info


def _from_summary(path: Path, stream: Any) -> McapFile | None:
    """The file's index from its summary, or ``None`` if the summary is absent or incomplete."""
    try:
        reader = SeekingReader(stream)
        summary = reader.get_summary()
        if summary is None or summary.statistics is None or not summary.channels:
            return None
        info = McapFile(path, header=reader.get_header(), chunk_indexes=list(summary.chunk_indexes))
        for record in reader.iter_metadata():
            info.add(record)
    except _SCAN_ERRORS:
        return None
    stats = summary.statistics
    info.schemas, info.channels = dict(summary.schemas), dict(summary.channels)
    info.counts = {c: n for c, n in stats.channel_message_counts.items() if n}
    if stats.message_count:
        info.start, info.end = stats.message_start_time, stats.message_end_time
    return info
