"""Messages of an indexed MCAP file, chunk by chunk: decompressed whole, CRC-checked, walked raw.

The ``mcap`` package builds a record object per message and does not check chunk CRCs unless
asked; scoring a 300 s bag needs 18,000 of its 42,000 messages, so this module reads each chunk
record named by the summary's chunk indexes (skipping chunks without a wanted channel), checks the
CRC-32 of its uncompressed records (when the writer stored one), and walks the records with
``struct``, yielding ``(topic, log_time, publish_time, sequence, data)`` tuples whose ``data`` is a
``memoryview`` into the decompressed chunk (no copy).

The chunk's message indexes locate the wanted messages, so unwanted ones are not even parsed.
Order: log time, ties in file order (as :meth:`mcap.reader.SeekingReader.iter_messages`); a chunk
is sorted on its own, and only chunks that overlap the next one go through a heap.

A damaged chunk (CRC mismatch, undecompressable data, a record running past the chunk's end) is a
:class:`~auv_bag.errors.BagError` naming the file, the chunk's byte offset and its log-time span,
never a silently different set of messages.
"""

from __future__ import annotations

import heapq
import operator
import struct
import zlib
from typing import IO, TYPE_CHECKING

import numpy as np
import zstandard

from auv_bag.columns import MessageTable
from auv_bag.errors import BagError

if TYPE_CHECKING:
    from collections.abc import Iterator, Mapping, Sequence
    from pathlib import Path

    from mcap.records import ChunkIndex

__all__ = ["Payload", "chunk_span", "indexed_payloads", "indexed_tables", "read_chunk"]

Payload = tuple[str, int, int, int, memoryview]
"""``(topic, log_time [ns], publish_time [ns], sequence, CDR bytes)`` of one message."""

_OP_CHUNK, _OP_MESSAGE = 0x06, 0x05
_RECORD = struct.Struct("<BQ")  # opcode, record length
_CHUNK = struct.Struct("<QQQII")  # start, end, uncompressed size, CRC, compression name length
_MESSAGE = struct.Struct("<HIQQ")  # channel id, sequence, log time, publish time
_MESSAGE_RECORD = struct.Struct("<BQHIQQ")  # both of the above
_MESSAGE_HEAD = _MESSAGE_RECORD.size
_OP_MESSAGE_INDEX = 0x07
_INDEX_HEAD = struct.Struct("<BQHI")  # opcode, length, channel id, byte length of the entries
_INDEX_ENTRY = struct.Struct("<QQ")  # log time, offset in the chunk's records
_U64, _U16 = struct.Struct("<Q"), struct.Struct("<H")
_log_time = operator.itemgetter(1)


def chunk_span(start_ns: int, end_ns: int) -> str:
    """A chunk's log-time span for messages, e.g. ``"log time 12.000 .. 12.950 s"``."""
    return f"log time {start_ns / 1e9:.3f} .. {end_ns / 1e9:.3f} s"


def _decompress(path: Path, index: ChunkIndex, compression: str, data: bytes, size: int) -> bytes:
    where = f"{path}: chunk at byte {index.chunk_start_offset} ({chunk_span(*_times(index))})"
    try:
        if compression == "zstd":
            out = zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
        elif compression == "lz4":
            import lz4.frame  # optional, as in the mcap package

            out = lz4.frame.decompress(data)
        elif compression == "":
            out = data
        else:
            raise BagError(f"{where}: unknown compression {compression!r}")
    except (zstandard.ZstdError, RuntimeError, ValueError) as err:
        if isinstance(err, BagError):
            raise
        raise BagError(
            f"{where} is corrupt: cannot decompress its {compression} data ({err})"
        ) from err
    if len(out) != size:
        raise BagError(
            f"{where} is corrupt: {len(out)} bytes after decompression, header says {size}"
        )
    return out


def _times(index: ChunkIndex) -> tuple[int, int]:
    return index.message_start_time, index.message_end_time


def _load_chunk(stream: IO[bytes], path: Path, index: ChunkIndex) -> tuple[bytes, bytes, str]:
    """``(chunk record + message indexes, uncompressed records, "<file>: chunk at ...")``.

    Raises:
        BagError: The chunk record is damaged (CRC, compression, framing).
    """
    where = f"{path}: chunk at byte {index.chunk_start_offset} ({chunk_span(*_times(index))})"
    stream.seek(index.chunk_start_offset)
    raw = stream.read(index.chunk_length + index.message_index_length)
    if len(raw) != index.chunk_length + index.message_index_length or raw[0] != _OP_CHUNK:
        raise BagError(f"{where} is corrupt: no chunk record where the summary's index points")
    start, end, size, crc, name_len = _CHUNK.unpack_from(raw, _RECORD.size)
    if (start, end) != _times(index):
        raise BagError(f"{where} is corrupt: its header times differ from the summary's index")
    at = _RECORD.size + _CHUNK.size
    compression = raw[at : at + name_len].decode("ascii", "replace")
    at += name_len
    (data_len,) = _U64.unpack_from(raw, at)
    at += _U64.size
    if at + data_len > index.chunk_length:
        raise BagError(f"{where} is corrupt: its data runs past the record")
    records = _decompress(path, index, compression, raw[at : at + data_len], size)
    if crc and zlib.crc32(records) != crc:
        raise BagError(
            f"{where} is corrupt: CRC-32 of its records is {zlib.crc32(records):#010x}, "
            f"the chunk stores {crc:#010x}"
        )
    return raw, records, where


def read_chunk(
    stream: IO[bytes], path: Path, index: ChunkIndex, channels: Mapping[int, str]
) -> list[Payload]:
    """The messages of ``channels`` (id -> topic) in one chunk, by log time (ties: file order).

    The chunk's message indexes (the records after it) locate the wanted messages; a chunk without
    them is walked record by record.

    Raises:
        BagError: The chunk record or its message indexes are damaged (CRC, compression, framing).
    """
    raw, records, where = _load_chunk(stream, path, index)
    view = memoryview(records)
    if index.message_index_offsets:
        offsets = _indexed_offsets(raw, index, channels, where)
    else:
        offsets = _walk(view, channels, where)
    out: list[Payload] = []
    unpack, n = _MESSAGE_RECORD.unpack_from, len(records)
    for off, cid in offsets:
        if off + _MESSAGE_HEAD > n:
            raise BagError(f"{where} is corrupt: a message index points past the chunk's end")
        op, length, mcid, seq, log, pub = unpack(view, off)
        nxt = off + _RECORD.size + length
        if op != _OP_MESSAGE or mcid != cid or nxt > n:
            raise BagError(f"{where} is corrupt: no message of channel {cid} at offset {off}")
        out.append((channels[cid], log, pub, seq, view[off + _MESSAGE_HEAD : nxt]))
    out.sort(key=_log_time)  # stable: ties keep file order
    return out


def _indexed_offsets(
    raw: bytes, index: ChunkIndex, channels: Mapping[int, str], where: str
) -> list[tuple[int, int]]:
    """``(offset in the records, channel id)`` of the wanted messages, from the message indexes."""
    found = [(int(off), cid) for cid in channels for off in _index_entries(raw, index, cid, where)]
    found.sort()
    return found


def _walk(view: memoryview, channels: Mapping[int, str], where: str) -> list[tuple[int, int]]:
    """``(offset, channel id)`` of the wanted messages, walking every record of the chunk."""
    found: list[tuple[int, int]] = []
    off, n = 0, len(view)
    while off < n:
        if off + _RECORD.size > n:
            raise BagError(f"{where} is corrupt: a record header runs past the chunk's end")
        op, length = _RECORD.unpack_from(view, off)
        if op == _OP_MESSAGE and off + _MESSAGE_HEAD <= n:
            (cid,) = _U16.unpack_from(view, off + _RECORD.size)
            if cid in channels:
                found.append((off, cid))
        off += _RECORD.size + length
    if off != n:
        raise BagError(f"{where} is corrupt: a record runs past the chunk's end")
    return found


def indexed_payloads(
    stream: IO[bytes],
    path: Path,
    indexes: Sequence[ChunkIndex],
    channels: Mapping[int, str],
) -> Iterator[Payload]:
    """Messages of ``channels`` (id -> topic) from the chunks of a finished file, in log-time order.

    Chunks whose index lists message indexes but none of ``channels`` are not read.

    Raises:
        BagError: A chunk is damaged (see :func:`read_chunk`).
    """
    wanted = set(channels)
    chunks = sorted(
        (
            c
            for c in indexes
            if not c.message_index_offsets or wanted & c.message_index_offsets.keys()
        ),
        key=lambda c: (c.message_start_time, c.chunk_start_offset),
    )
    heap: list[tuple[int, int, int, Payload]] = []
    for k, index in enumerate(chunks):
        while heap and heap[0][0] < index.message_start_time:
            yield heapq.heappop(heap)[3]
        items = read_chunk(stream, path, index, channels)
        if not items:
            continue
        next_start = chunks[k + 1].message_start_time if k + 1 < len(chunks) else None
        if not heap and (next_start is None or items[-1][1] <= next_start):
            yield from items
            continue
        for j, item in enumerate(items):
            heapq.heappush(heap, (item[1], index.chunk_start_offset, j, item))
    while heap:
        yield heapq.heappop(heap)[3]


def indexed_tables(
    stream: IO[bytes],
    path: Path,
    indexes: Sequence[ChunkIndex],
    channels: Mapping[int, str],
) -> dict[str, MessageTable]:
    """The messages of ``channels`` (id -> topic) of a finished file as one table per topic, in
    the order of :func:`indexed_payloads`, without a Python object per message: the chunks'
    records are concatenated and the message indexes give the offsets (checked with numpy).

    Raises:
        BagError: A chunk or a message index is damaged.
    """
    wanted = set(channels)
    chunks = sorted(
        (
            c
            for c in indexes
            if not c.message_index_offsets or wanted & c.message_index_offsets.keys()
        ),
        key=lambda c: c.chunk_start_offset,
    )
    parts: list[bytes] = []
    found: dict[int, list[np.ndarray]] = {cid: [] for cid in channels}
    ends: dict[int, list[np.ndarray]] = {cid: [] for cid in channels}
    base = 0
    for index in chunks:
        raw, records, where = _load_chunk(stream, path, index)
        walked = (
            None if index.message_index_offsets else _walk(memoryview(records), channels, where)
        )
        for cid in channels:
            if walked is not None:
                offsets = np.array([off for off, c in walked if c == cid], np.int64)
            else:
                offsets = _index_entries(raw, index, cid, where)
            if offsets.size:
                found[cid].append(offsets + base)
                ends[cid].append(np.full(offsets.size, base + len(records), np.int64))
        parts.append(records)
        base += len(records)
    buffer = np.frombuffer(b"".join(parts), np.uint8)
    out = {}
    for cid, topic in channels.items():
        offs = np.concatenate(found[cid]) if found[cid] else np.empty(0, np.int64)
        limit = np.concatenate(ends[cid]) if ends[cid] else np.empty(0, np.int64)
        out[topic] = _checked_table(topic, buffer, offs, limit, cid, path)
    return out


def _index_entries(raw: bytes, index: ChunkIndex, cid: int, where: str) -> np.ndarray:
    """Record offsets of one channel's messages in a chunk, from its message index (numpy)."""
    at = index.message_index_offsets.get(cid)
    if at is None:
        return np.empty(0, np.int64)
    rel = at - index.chunk_start_offset
    if not index.chunk_length <= rel <= len(raw) - _INDEX_HEAD.size:
        raise BagError(f"{where} is corrupt: message index of channel {cid} is out of place")
    op, _, icid, nbytes = _INDEX_HEAD.unpack_from(raw, rel)
    body = rel + _INDEX_HEAD.size
    if op != _OP_MESSAGE_INDEX or icid != cid or body + nbytes > len(raw) or nbytes % 16:
        raise BagError(f"{where} is corrupt: bad message index record for channel {cid}")
    entries = np.frombuffer(raw, "<u8", count=nbytes // 8, offset=body)
    return entries[1::2].astype(np.int64)


_HEADER_DTYPE = np.dtype(
    [("op", "u1"), ("length", "<u8"), ("channel", "<u2"), ("sequence", "<u4"),
     ("log_time", "<u8"), ("publish_time", "<u8")]
)  # fmt: skip
"""A message record's opcode, length and fixed fields, packed (31 bytes)."""


def _checked_table(
    topic: str, buffer: np.ndarray, offs: np.ndarray, limit: np.ndarray, cid: int, path: Path
) -> MessageTable:
    """Message records at ``offs`` checked (opcode, channel, length within the chunk) and sorted
    by log time, ties in file order."""
    if offs.size == 0:
        return MessageTable(topic, buffer, offs, offs, offs)
    bad = np.flatnonzero(offs + _MESSAGE_HEAD > limit)
    if not bad.size:
        head = buffer[offs[:, None] + np.arange(_MESSAGE_HEAD)].view(_HEADER_DTYPE).reshape(-1)
        length = head["length"].astype(np.int64)
        bad = np.flatnonzero(
            (head["op"] != _OP_MESSAGE)
            | (head["channel"] != cid)
            | (length < _MESSAGE.size)
            | (offs + _RECORD.size + length > limit)
        )
    if bad.size:
        raise BagError(
            f"{path}: corrupt message index for {topic!r}: no message record of channel {cid} "
            f"at record offset {int(offs[bad[0]])}"
        )
    log_times = head["log_time"].astype(np.int64)
    order = np.lexsort((offs, log_times))
    starts = offs + _MESSAGE_HEAD
    sizes = length - _MESSAGE.size
    return MessageTable(topic, buffer, starts[order], sizes[order], log_times[order])
