"""Repair a bag whose writer was killed: every readable message into a finished MCAP file.

A recorder killed before ``close()`` leaves an MCAP file without summary and footer (and,
since the recorder flushes every simulated second, usually without the open chunk). Our reader
recovers it by a forward scan, but readers that need the summary do not (``rosbags`` refuses a
file without footer). :func:`repair` walks the file record by record (its own framing, so a
damaged record does not end the walk), checks each chunk's CRC-32, and rewrites the schemas,
channels (with their metadata), messages (log time, publish time, sequence and bytes unchanged)
and metadata records into a new file with chunk indexes, statistics, summary and footer, plus a
``rosbag2`` metadata record that describes what was recovered and an ``auv_bag/repaired`` record
(:data:`REPAIRED_METADATA`) that marks the file as repaired, with what it lost. What could not
be read is reported, with its log-time span when the damaged chunk's header says it:

* a chunk whose CRC or compression is damaged is skipped (``damaged chunk at byte N (log time a
  .. b s)``) and the walk goes on after it;
* a file that ends inside a record loses that record (``truncated chunk at byte N (log time a ..
  b s)``, or ``file ends inside a record at byte N``);
* a file that ends after a complete record without footer lost whatever its writer had not
  flushed (``no footer: nothing after log time X s was flushed``).

The source is never written to; the output must not exist yet.
"""

from __future__ import annotations

import io
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml
from mcap.data_stream import ReadDataStream
from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk
from mcap.writer import CompressionType, Writer
from zstandard import ZstdError

from auv_bag.chunks import chunk_span
from auv_bag.errors import BagError
from auv_bag.mcapfile import MCAP_MAGIC
from auv_bag.writer import bag_metadata, yaml_text

if TYPE_CHECKING:
    from collections.abc import Iterator

__all__ = ["REPAIRED_METADATA", "RepairReport", "repair"]

REPAIRED_METADATA = "auv_bag/repaired"
"""The MCAP metadata record of a repaired file: its source, whether the source was finished, the
last log time recovered and what was lost (``; ``-separated sentences with their spans), so that
a reader knows the file is not a complete recording (``auv_score`` scores it as truncated)."""

_RECORD = struct.Struct("<BQ")  # opcode, length
_CHUNK_TIMES = struct.Struct("<QQ")  # message start, end time: the chunk record's first fields
_OP = {0x01: Header, 0x02: Footer, 0x03: Schema, 0x04: Channel, 0x05: Message, 0x06: Chunk,
       0x0C: Metadata}  # fmt: skip
_OP_DATA_END = 0x0F
_READ_ERRORS = (McapError, EOFError, struct.error, ValueError, RuntimeError, ZstdError, KeyError)


@dataclass(frozen=True)
class RepairReport:
    """What :func:`repair` recovered and what it could not."""

    source: Path
    output: Path
    messages: int
    """Messages written to ``output``."""
    topics: dict[str, int]
    """Messages written per topic."""
    finished: bool
    """The source had its footer (nothing was missing at the end)."""
    last_log_time_ns: int | None
    """Latest log time recovered [ns] (``None``: no message)."""
    lost: tuple[str, ...] = field(default=())
    """One sentence per damaged or missing part, with its byte offset and log-time span."""

    def as_dict(self) -> dict[str, Any]:
        return {"source": str(self.source), "output": str(self.output),
                "messages": self.messages, "topics": dict(self.topics),
                "finished": self.finished, "last_log_time_ns": self.last_log_time_ns,
                "lost": list(self.lost)}  # fmt: skip


def _records(data: bytes, lost: list[str]) -> Iterator[object]:
    """The records of the data section, chunks broken up; damage is appended to ``lost``."""
    off, n = len(MCAP_MAGIC), len(data)
    while off < n:
        if off + _RECORD.size > n:
            lost.append(f"file ends inside a record header at byte {off}")
            return
        op, length = _RECORD.unpack_from(data, off)
        body = off + _RECORD.size
        if op == _OP_DATA_END or op == 0x02:  # the summary follows; it is rebuilt
            return
        if body + length > n:
            if op == 0x06 and body + _CHUNK_TIMES.size <= n:
                span = chunk_span(*_CHUNK_TIMES.unpack_from(data, body))
                lost.append(f"truncated chunk at byte {off} ({span}): not readable")
            else:
                lost.append(f"file ends inside a record at byte {off} ({n - off} bytes lost)")
            return
        kind = _OP.get(op)
        if kind is not None:
            try:
                stream = ReadDataStream(io.BytesIO(data[body : body + length]))
                record = kind.read(stream, length) if kind is Message else kind.read(stream)
                if isinstance(record, Chunk):
                    yield from breakup_chunk(record, validate_crc=True)
                else:
                    yield record
            except _READ_ERRORS as err:
                what = "chunk" if op == 0x06 else kind.__name__.lower()
                span = f" ({chunk_span(*_CHUNK_TIMES.unpack_from(data, body))})" if op == 6 else ""
                lost.append(f"damaged {what} at byte {off}{span} skipped: {err}")
        off = body + length


def _qos(text: str) -> Any:
    try:
        profiles = yaml.safe_load(text) if text else None
    except yaml.YAMLError:
        return []
    return profiles if isinstance(profiles, list) else []


def repair(source: str | Path, output: str | Path) -> RepairReport:
    """Rewrite every readable message of an MCAP file (finished or not) into a finished file.

    Args:
        source: The damaged or truncated ``.mcap`` file (never modified).
        output: The new ``.mcap`` file; must not exist.

    Raises:
        BagError: ``source`` missing, not an MCAP file, or the same file as ``output``;
            ``output`` exists; nothing readable (no header).
    """
    src, out = Path(source), Path(output)
    if not src.is_file():
        raise BagError(f"{src}: no such bag file (repair takes one .mcap file)")
    if out.exists() or out.resolve() == src.resolve():
        raise BagError(f"{out}: exists; repair never overwrites (give a new file name)")
    data = src.read_bytes()
    if data[: len(MCAP_MAGIC)] != MCAP_MAGIC:
        raise BagError(f"{src}: not an MCAP file (bad magic {data[:8]!r})")
    finished = len(data) > 2 * len(MCAP_MAGIC) and data.endswith(MCAP_MAGIC)
    lost: list[str] = []
    records = _records(data, lost)
    header = next(records, None)
    if not isinstance(header, Header):
        raise BagError(f"{src}: no readable MCAP header; nothing to repair")
    out.parent.mkdir(parents=True, exist_ok=True)
    schemas: dict[int, int] = {}
    channels: dict[int, tuple[int, Channel, str]] = {}  # old id -> (new id, channel, type)
    counts: dict[int, int] = {}
    first = last = None
    extra: list[Metadata] = []
    orphans = 0  # messages of a channel whose record was lost
    with out.open("xb") as stream:
        writer = Writer(stream, compression=CompressionType.ZSTD)
        writer.start(profile=header.profile, library=header.library)
        names: dict[int, str] = {}
        for record in records:
            if isinstance(record, Schema) and record.id not in schemas:
                schemas[record.id] = writer.register_schema(
                    record.name, record.encoding, record.data
                )
                names[record.id] = record.name
            elif isinstance(record, Channel) and record.id not in channels:
                if record.schema_id not in schemas:
                    lost.append(f"channel {record.topic!r} has no schema: its messages skipped")
                    continue
                cid = writer.register_channel(
                    record.topic, record.message_encoding, schemas[record.schema_id],
                    dict(record.metadata),
                )  # fmt: skip
                channels[record.id] = (cid, record, names[record.schema_id])
            elif isinstance(record, Message) and record.channel_id not in channels:
                orphans += 1
            elif isinstance(record, Message):
                writer.add_message(
                    channels[record.channel_id][0], record.log_time, record.data,
                    record.publish_time, record.sequence,
                )  # fmt: skip
                counts[record.channel_id] = counts.get(record.channel_id, 0) + 1
                first = record.log_time if first is None else min(first, record.log_time)
                last = record.log_time if last is None else max(last, record.log_time)
            elif isinstance(record, Metadata) and record.name != "rosbag2":
                extra.append(record)
        if orphans:
            lost.append(f"{orphans} message(s) of channels without a readable channel record")
        if not finished and not any(s.startswith("truncated") for s in lost):
            until = f"log time {last / 1e9:.3f} s" if last is not None else "the header"
            lost.append(f"no footer: nothing after {until} was flushed by the writer")
        for record in extra:
            if record.name != REPAIRED_METADATA:  # an older repair's record: this one replaces it
                writer.add_metadata(record.name, dict(record.metadata))
        writer.add_metadata(
            REPAIRED_METADATA,
            {
                "source": src.name,
                "source_finished": "true" if finished else "false",
                "recovered_until_ns": "" if last is None else str(last),
                "lost": "; ".join(lost) or "nothing",
            },
        )
        meta = bag_metadata(topics=[], start_ns=first or 0, end_ns=last or 0, file_name=out.name)
        meta["message_count"] = meta["files"][0]["message_count"] = sum(counts.values())
        meta["topics_with_message_count"] = [
            {
                "topic_metadata": {
                    "name": ch.topic,
                    "type": msg_type,
                    "serialization_format": ch.message_encoding,
                    "offered_qos_profiles": _qos(ch.metadata.get("offered_qos_profiles", "")),
                    "type_description_hash": ch.metadata.get("topic_type_hash", ""),
                },
                "message_count": counts.get(old, 0),
            }
            for old, (_, ch, msg_type) in channels.items()
        ]
        meta["custom_data"] = {"repaired_from": src.name, "lost": "; ".join(lost)}
        writer.add_metadata("rosbag2", {"serialized_metadata": yaml_text(meta)})
        writer.finish()
    topics: dict[str, int] = {}
    for old, (_, ch, _) in channels.items():
        topics[ch.topic] = topics.get(ch.topic, 0) + counts.get(old, 0)
    return RepairReport(src, out, sum(counts.values()), topics, finished, last, tuple(lost))
