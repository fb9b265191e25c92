"""A chunked MCAP file written record by record with ``struct``: the bag writer's hot path.

The records follow the MCAP spec (https://mcap.dev/spec) and are what ``mcap.writer.Writer``
(default options: chunked, every index, statistics, summary offsets, CRCs) writes, byte for byte,
at a fraction of its cost per message (no record object, no small stream writes):

* Data section: magic, Header, then chunks. Schema and Channel records go into the open chunk;
  each Message is packed onto the chunk's ``bytearray`` and its ``(log time, offset)`` onto its
  channel's message index. A chunk is closed when its records pass ``chunk_size`` bytes, on
  :meth:`ChunkedMcapWriter.flush` and on :meth:`~ChunkedMcapWriter.finish` (never without a
  message): Chunk record (``zstd``, ``lz4`` or uncompressed records, CRC-32 of the uncompressed
  records, message start and end time), then one Message Index record per channel in the order
  of the channels' first message in the chunk.
* Metadata records are written where the file is when they are added (the open chunk stays open).
* :meth:`~ChunkedMcapWriter.finish`: Data End (data section CRC 0, as ``mcap`` writes it), the
  summary (Schema, Channel, Statistics, Chunk Index, no Attachment Index, Metadata Index groups,
  then a Summary Offset per group) and the Footer with the summary CRC, then the magic.

Times are integer ns; nothing is validated here (the caller checks ranges; ``struct`` raises on a
field out of range).
"""

from __future__ import annotations

import struct
import zlib
from typing import IO, TYPE_CHECKING

import zstandard

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping

__all__ = ["COMPRESSIONS", "ChunkedMcapWriter", "McapChannel"]

MAGIC = b"\x89MCAP0\r\n"
COMPRESSIONS = ("zstd", "lz4", "none")
"""Chunk compressions: ``none`` stores the records as they are (compression name ``""``)."""

_OP_HEADER, _OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE = 0x01, 0x02, 0x03, 0x04, 0x05
_OP_CHUNK, _OP_MESSAGE_INDEX, _OP_CHUNK_INDEX, _OP_ATTACHMENT_INDEX = 0x06, 0x07, 0x08, 0x0A
_OP_STATISTICS, _OP_METADATA, _OP_METADATA_INDEX, _OP_SUMMARY_OFFSET = 0x0B, 0x0C, 0x0D, 0x0E
_OP_DATA_END = 0x0F

_RECORD = struct.Struct("<BQ")  # opcode, record length (after these 9 bytes)
_MESSAGE = struct.Struct("<BQHIQQ")  # record head, channel id, sequence, log time, publish time
_MESSAGE_FIELDS = _MESSAGE.size - _RECORD.size
_ENTRY = struct.Struct("<QQ")  # message index entry: log time, offset in the chunk's records
_INDEX_HEAD = struct.Struct("<BQHI")  # record head, channel id, byte length of the entries
_INDEX_FIELDS = _INDEX_HEAD.size - _RECORD.size
_CHUNK_HEAD = struct.Struct("<BQQQQI")  # record head, start, end, uncompressed size, its CRC
_CHANNEL_U64 = struct.Struct("<HQ")  # channel id and its index offset (chunk index) or count
_CHUNK_INDEX_HEAD = struct.Struct("<QQQQI")  # start, end, offset, length, byte length of offsets
_STATISTICS = struct.Struct("<QHIIIIQQI")  # counts, start, end, byte length of the channel counts
_SUMMARY_OFFSET = struct.Struct("<BQBQQ")  # record head, group opcode, group start, length
_SUMMARY_OFFSET_FIELDS = _SUMMARY_OFFSET.size - _RECORD.size
_FOOTER_HEAD = struct.Struct("<BQQQ")  # record head, summary start, summary offset start
_FOOTER_FIELDS = _FOOTER_HEAD.size - _RECORD.size + 4  # and the summary CRC (u32)
_U16, _U32, _U64 = struct.Struct("<H"), struct.Struct("<I"), struct.Struct("<Q")
_NO_TIME = 2**64  # above every u64 time: "no message yet"


def _text(value: str) -> bytes:
    """A length-prefixed UTF-8 string."""
    raw = value.encode()
    return _U32.pack(len(raw)) + raw


def _string_map(pairs: Mapping[str, str]) -> bytes:
    """A ``Map<string, string>``: its byte length, then each key and value as :func:`_text`."""
    body = b"".join(_text(k) + _text(v) for k, v in pairs.items())
    return _U32.pack(len(body)) + body


def _record(opcode: int, body: bytes) -> bytes:
    return _RECORD.pack(opcode, len(body)) + body


def _compressor(compression: str) -> tuple[str, Callable[[bytearray], bytes] | None]:
    """``(name in the chunk record, compress function or None)`` of one of :data:`COMPRESSIONS`."""
    if compression == "zstd":
        return "zstd", zstandard.ZstdCompressor(level=3).compress  # as zstandard.compress
    if compression == "lz4":
        import lz4.frame  # optional, as in the mcap package

        return "lz4", lz4.frame.compress
    if compression == "none":
        return "", None
    raise ValueError(f"compression {compression!r} is not one of {list(COMPRESSIONS)}")


class McapChannel:
    """A registered channel: its id, messages written (all chunks) and the open chunk's index."""

    __slots__ = ("count", "entries", "id", "listed", "topic")

    def __init__(self, channel_id: int, topic: str) -> None:
        self.id = channel_id
        self.topic = topic
        self.count = 0
        self.entries = bytearray()  # (log time, offset) per message in the open chunk
        self.listed = False  # in the statistics' per-channel counts (had a message in a chunk)


class ChunkedMcapWriter:
    """Writes one MCAP file to ``stream`` (left open by :meth:`finish`).

    Args:
        stream: Binary output, positioned where the file starts.
        profile: Header profile, e.g. ``"ros2"``.
        library: Header library text.
        compression: Chunk compression, one of :data:`COMPRESSIONS`.
        chunk_size: Uncompressed records that close a chunk once exceeded [bytes].

    Raises:
        ValueError: Unknown compression.
    """

    def __init__(
        self,
        stream: IO[bytes],
        *,
        profile: str,
        library: str,
        compression: str = "zstd",
        chunk_size: int = 1024 * 1024,
    ) -> None:
        self._compression, self._compress = _compressor(compression)
        self._stream = stream
        self._chunk_size = chunk_size
        self._chunk = bytearray()  # the open chunk's records
        self._chunk_channels: list[McapChannel] = []  # with messages in it, by first message
        self._chunk_start, self._chunk_end = _NO_TIME, 0
        self._schemas: list[bytes] = []  # records, repeated in the summary
        self._channels: list[tuple[McapChannel, bytes]] = []
        self._listed: list[McapChannel] = []  # by first message in the file
        self._chunk_indexes: list[bytes] = []
        self._metadata_indexes: list[bytes] = []
        self._messages = self._chunks = self._metadata = 0  # in closed chunks / written
        self._start, self._end = _NO_TIME, 0  # of the closed chunks' messages [ns]
        header = _record(_OP_HEADER, _text(profile) + _text(library))
        self._pos = stream.tell() + len(MAGIC) + len(header)
        stream.write(MAGIC + header)

    # -- records ----------------------------------------------------------------------------

    def add_schema(self, name: str, encoding: str, data: bytes) -> int:
        """Register a schema (written into the open chunk); returns its id (1, 2, ...)."""
        schema_id = len(self._schemas) + 1
        body = _U16.pack(schema_id) + _text(name) + _text(encoding) + _U32.pack(len(data)) + data
        self._schemas.append(_record(_OP_SCHEMA, body))
        self._to_chunk(self._schemas[-1])
        return schema_id

    def add_channel(
        self, topic: str, message_encoding: str, schema_id: int, metadata: Mapping[str, str]
    ) -> McapChannel:
        """Register a channel (written into the open chunk); ids count 1, 2, ..."""
        channel = McapChannel(len(self._channels) + 1, topic)
        body = (
            _U16.pack(channel.id)
            + _U16.pack(schema_id)
            + _text(topic)
            + _text(message_encoding)
            + _string_map(metadata)
        )
        self._channels.append((channel, _record(_OP_CHANNEL, body)))
        self._to_chunk(self._channels[-1][1])
        return channel

    def add_message(
        self, channel: McapChannel, log_time: int, publish_time: int, sequence: int, data: bytes
    ) -> None:
        """Append one message [ns] to the open chunk (closing the chunk once it is full)."""
        chunk, entries = self._chunk, channel.entries
        if not entries:
            self._chunk_channels.append(channel)
        entries += _ENTRY.pack(log_time, len(chunk))
        chunk += _MESSAGE.pack(
            _OP_MESSAGE, _MESSAGE_FIELDS + len(data), channel.id, sequence, log_time, publish_time
        )
        chunk += data
        channel.count += 1
        if log_time < self._chunk_start:
            self._chunk_start = log_time
        if log_time > self._chunk_end:
            self._chunk_end = log_time
        if len(chunk) > self._chunk_size:
            self._close_chunk()

    def add_metadata(self, name: str, metadata: Mapping[str, str]) -> None:
        """Write a Metadata record now (after the last closed chunk; the open one stays open)."""
        record = _record(_OP_METADATA, _text(name) + _string_map(metadata))
        index = _U64.pack(self._pos) + _U64.pack(len(record)) + _text(name)
        self._metadata_indexes.append(_record(_OP_METADATA_INDEX, index))
        self._metadata += 1
        self._write(record)

    # -- state ------------------------------------------------------------------------------

    @property
    def message_count(self) -> int:
        """Messages added so far."""
        return sum(channel.count for channel, _ in self._channels)

    @property
    def message_start(self) -> int | None:
        """Earliest log time added [ns] (``None``: no message yet)."""
        start = min(self._start, self._chunk_start)
        return None if start == _NO_TIME else start

    @property
    def message_end(self) -> int:
        """Latest log time added [ns] (0: no message yet)."""
        return max(self._end, self._chunk_end)

    # -- chunks and the end -----------------------------------------------------------------

    def flush(self) -> None:
        """Close the open chunk (if it holds a message) and flush the stream."""
        self._close_chunk()
        self._stream.flush()

    def finish(self) -> None:
        """Close the open chunk; write Data End, the summary, the Footer and the closing magic."""
        self._close_chunk()
        self._write(_record(_OP_DATA_END, _U32.pack(0)))
        start = self._pos
        summary = bytearray()
        offsets = []
        groups = (
            (_OP_SCHEMA, self._schemas),
            (_OP_CHANNEL, [record for _, record in self._channels]),
            (_OP_STATISTICS, [self._statistics()]),
            (_OP_CHUNK_INDEX, self._chunk_indexes),
            (_OP_ATTACHMENT_INDEX, []),
            (_OP_METADATA_INDEX, self._metadata_indexes),
        )
        for opcode, records in groups:
            at = len(summary)
            summary += b"".join(records)
            offsets.append(
                _SUMMARY_OFFSET.pack(
                    _OP_SUMMARY_OFFSET,
                    _SUMMARY_OFFSET_FIELDS,
                    opcode,
                    start + at,
                    len(summary) - at,
                )
            )
        offsets_start = start + len(summary)
        summary += b"".join(offsets)
        footer = _FOOTER_HEAD.pack(_OP_FOOTER, _FOOTER_FIELDS, start, offsets_start)
        crc = zlib.crc32(footer, zlib.crc32(summary))
        self._write(bytes(summary) + footer + _U32.pack(crc) + MAGIC)

    def _statistics(self) -> bytes:
        counts = b"".join(_CHANNEL_U64.pack(c.id, c.count) for c in self._listed)
        start = 0 if self._start == _NO_TIME else self._start
        body = _STATISTICS.pack(
            self._messages,
            len(self._schemas),
            len(self._channels),
            0,  # attachments
            self._metadata,
            self._chunks,
            start,
            self._end,
            len(counts),
        )
        return _record(_OP_STATISTICS, body + counts)

    def _to_chunk(self, record: bytes) -> None:
        self._chunk += record
        if len(self._chunk) > self._chunk_size:
            self._close_chunk()

    def _close_chunk(self) -> None:
        """Write the open chunk and its message indexes (nothing if it holds no message)."""
        if not self._chunk_channels:
            return
        records, name = self._chunk, _text(self._compression)
        data = records if self._compress is None else self._compress(records)
        length = _CHUNK_HEAD.size - _RECORD.size + len(name) + _U64.size + len(data)
        start, end = self._chunk_start, self._chunk_end
        head = _CHUNK_HEAD.pack(_OP_CHUNK, length, start, end, len(records), zlib.crc32(records))
        chunk_at, chunk_length = self._pos, _RECORD.size + length
        self._stream.write(b"".join((head, name, _U64.pack(len(data)), data)))
        indexes, offsets = self._message_indexes(chunk_at + chunk_length)
        self._stream.write(indexes)  # apart, as mcap does: the same bytes reach the OS unflushed
        self._pos = chunk_at + chunk_length + len(indexes)
        index = (
            _CHUNK_INDEX_HEAD.pack(start, end, chunk_at, chunk_length, len(offsets))
            + offsets
            + _U64.pack(len(indexes))
            + name
            + _U64.pack(len(data))
            + _U64.pack(len(records))
        )
        self._chunk_indexes.append(_record(_OP_CHUNK_INDEX, index))
        self._chunks += 1
        self._start, self._end = min(self._start, start), max(self._end, end)
        self._chunk = bytearray()
        self._chunk_channels = []
        self._chunk_start, self._chunk_end = _NO_TIME, 0

    def _message_indexes(self, at: int) -> tuple[bytes, bytes]:
        """The open chunk's Message Index records (written at file offset ``at``) and the chunk
        index's ``(channel id, offset)`` entries; the channels' entries start afresh."""
        parts, offsets = [], []
        for channel in self._chunk_channels:
            entries = channel.entries
            offsets.append(_CHANNEL_U64.pack(channel.id, at))
            fields = _INDEX_FIELDS + len(entries)
            parts += (
                _INDEX_HEAD.pack(_OP_MESSAGE_INDEX, fields, channel.id, len(entries)),
                entries,
            )
            at += _RECORD.size + fields
            self._messages += len(entries) // _ENTRY.size
            channel.entries = bytearray()
            if not channel.listed:
                channel.listed = True
                self._listed.append(channel)
        return b"".join(parts), b"".join(offsets)

    def _write(self, data: bytes) -> None:
        self._stream.write(data)
        self._pos += len(data)
