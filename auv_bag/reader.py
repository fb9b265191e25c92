"""Read MCAP bags (bare ``.mcap`` or rosbag2 directories) without rclpy, including truncated ones.

One file's index and messages are in :mod:`auv_bag.mcapfile` (or :mod:`auv_bag.db3`); this module
merges the files of a bag, lists topics and decodes.

* A finished file is read through its summary (channels, schemas, statistics, chunk indexes);
  messages come in log-time order, merged across the files of a directory bag.
* A file without footer (the writer was killed before ``close()``) or without summary is scanned
  forward with :class:`mcap.stream_reader.StreamReader`; everything up to the last complete record
  (for chunked files: the last flushed chunk) is recovered, in file order, and the bag reports
  ``truncated=True`` (plus a :class:`~auv_bag.errors.TruncatedBagWarning`).
* A rosbag2 directory is resolved through ``metadata.yaml`` (``relative_file_paths``); without it
  (killed writer) every ``*.mcap`` (or ``*.db3``) in the directory is read.
* rosbag2's sqlite3 storage (``.db3`` files, bare or in a directory) is read too
  (:mod:`auv_bag.db3`, standard library ``sqlite3``).
* Messages of finished files come from :mod:`auv_bag.chunks` (chunks read whole, CRC-32 checked,
  messages located by the message indexes); a damaged chunk is a
  :class:`~auv_bag.errors.BagError` naming its log-time span. :meth:`BagReader.payloads` gives
  ``(topic, log time, publish time, sequence, bytes)`` tuples, :meth:`BagReader.messages` wraps
  them in :class:`BagMessage`, :meth:`BagReader.tables` gives one
  :class:`~auv_bag.columns.MessageTable` per topic without a Python object per message (the
  scorer's path).
* Decoding uses mcap-ros2-support's dynamic CDR decoder built from the schema text (``ros2msg``).
* Topics come from the channels as in rosbag2 (type = schema name, QoS = ``offered_qos_profiles``,
  hash = ``topic_type_hash``); counts and times from the data, never from stored metadata.
"""

from __future__ import annotations

import contextlib
import heapq
import warnings
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from mcap_ros2.decoder import DecoderFactory

from auv_bag.columns import MessageTable, merge_tables, table_of
from auv_bag.db3 import Db3File
from auv_bag.errors import BagError, TruncatedBagWarning
from auv_bag.mcapfile import McapFile, index_file
from auv_contract.yamlfile import YamlFileError, parse_yaml, read_text_file

if TYPE_CHECKING:
    from collections.abc import Callable, Iterable, Iterator

    from mcap.records import Schema

    from auv_bag.chunks import Payload

__all__ = ["BagMessage", "BagReader", "TopicInfo", "open_bag"]


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag."""

    name: str
    msg_type: str
    """Schema name, e.g. ``nav_msgs/msg/Odometry``."""
    message_count: int
    serialization_format: str
    """Channel message encoding (``cdr`` for ROS 2)."""
    offered_qos_profiles: str
    """The channel's QoS YAML text (``""`` if the writer stored none)."""
    type_hash: str
    """RIHS01 hash from the channel (or ``metadata.yaml``), ``""`` if unknown."""


@dataclass(frozen=True)
class BagMessage:
    """One message as stored: raw CDR bytes and times."""

    topic: str
    msg_type: str
    log_time_ns: int
    """Receive (sim) time [ns]; the order and pacing of playback."""
    publish_time_ns: int
    """Send time [ns] (equal to ``log_time_ns`` in bags of :class:`~auv_bag.writer.BagWriter`)."""
    sequence: int
    data: bytes = field(repr=False)


def _bag_files(path: Path) -> tuple[list[Path], dict[str, Any] | None]:
    """The data files of a bag path and its ``metadata.yaml`` content (``None`` if absent)."""
    if path.is_file():
        return [path], None
    if not path.is_dir():
        raise BagError(f"{path}: no such bag file or directory")
    meta_path = path / "metadata.yaml"
    if not meta_path.is_file():
        files = sorted(path.glob("*.mcap")) or sorted(path.glob("*.db3"))
        if not files:
            raise BagError(
                f"{path}: bag directory has neither metadata.yaml nor a .mcap or .db3 file"
            )
        return files, None
    try:
        metadata = parse_yaml(read_text_file(meta_path), where=str(meta_path))[
            "rosbag2_bagfile_information"
        ]
        storage = metadata["storage_identifier"]
        files = [path / Path(p).name for p in metadata["relative_file_paths"]]
    except (OSError, YamlFileError, KeyError, TypeError) as err:
        raise BagError(f"{meta_path}: not a rosbag2 metadata file ({err!r})") from err
    if storage not in ("mcap", "sqlite3") or metadata.get("compression_mode"):
        mode = metadata.get("compression_mode") or "uncompressed"
        raise BagError(
            f"{meta_path}: only uncompressed MCAP or sqlite3 bags, not {mode} {storage!r}"
        )
    if missing := [str(f) for f in files if not f.is_file()]:
        raise BagError(f"{meta_path}: data files are missing: {missing}")
    return files, metadata


class BagReader:
    """A read-only view of one bag; see :func:`open_bag`.

    Attributes:
        path: The bag as given (file or directory).
        files: The ``.mcap`` data files, in bag order.
        truncated: ``True`` if any file lacks its footer (recovered by a forward scan).
    """

    def __init__(self, path: str | Path, *, allow_empty: bool = False) -> None:
        self.path = Path(path)
        self.files, self._metadata = _bag_files(self.path)
        self._metadata_read = self._metadata is not None
        self._files: list[McapFile | Db3File] = [index_file(f) for f in self.files]
        self.truncated = any(f.truncated for f in self._files)
        for f in (f for f in self._files if f.truncated):
            message = f"{f.path}: no footer (writer killed?); read up to the last flush"
            warnings.warn(TruncatedBagWarning(message), stacklevel=3)
        self._topics = self._collect_topics()
        self._decoders: dict[str, Callable[[bytes], Any]] = {}
        if self.message_count == 0 and not allow_empty:
            hint = " (truncated: killed before the writer's first flush)" if self.truncated else ""
            raise BagError(f"{self.path}: bag contains no messages{hint}")

    @property
    def metadata(self) -> dict[str, Any] | None:
        """``metadata.yaml``'s ``rosbag2_bagfile_information``, else the last ``rosbag2`` record
        of the first file, else ``None`` (informational; counts come from the data). The record
        is parsed on first use."""
        if not self._metadata_read:
            self._metadata_read = True
            if self._files[0].rosbag2:
                with contextlib.suppress(YamlFileError):
                    loaded = parse_yaml(self._files[0].rosbag2, where=str(self.path))
                    self._metadata = loaded if isinstance(loaded, dict) else None
        return self._metadata

    def metadata_record(self, name: str) -> dict[str, str] | None:
        """The MCAP ``Metadata`` record ``name`` (string pairs) of the bag's files (the last file
        that has it wins), or ``None`` (e.g. a killed writer never wrote it; sqlite3 bags)."""
        found = None
        for f in self._files:
            records = getattr(f, "records", {})
            if name in records:
                found = dict(records[name])
        return found

    def _hashes(self) -> dict[str, str]:
        """Type hashes by topic from the metadata (for channels that carry none)."""
        return {
            t["topic_metadata"]["name"]: t["topic_metadata"].get("type_description_hash", "")
            for t in (self.metadata or {}).get("topics_with_message_count", [])
            if isinstance(t, dict) and isinstance(t.get("topic_metadata"), dict)
        }

    def _collect_topics(self) -> dict[str, tuple[TopicInfo, Schema]]:
        unhashed = any(
            not c.metadata.get("topic_type_hash") for f in self._files for c in f.channels.values()
        )
        hashes = self._hashes() if unhashed else {}  # parses the metadata only if needed
        topics: dict[str, tuple[TopicInfo, Schema]] = {}
        for f in self._files:
            for cid, channel in f.channels.items():
                schema = f.schemas.get(channel.schema_id)
                if schema is None:
                    raise BagError(
                        f"{f.path}: channel {cid} (topic {channel.topic!r}) has no schema "
                        f"(schema id {channel.schema_id}), so its message type is unknown"
                    )
                count = f.counts.get(cid, 0)
                if (old := topics.get(channel.topic)) is not None:
                    if old[0].msg_type != schema.name:
                        raise BagError(
                            f"{f.path}: topic {channel.topic!r} has two types, "
                            f"{old[0].msg_type!r} and {schema.name!r}"
                        )
                    info = replace(old[0], message_count=old[0].message_count + count)
                    topics[channel.topic] = (info, old[1])
                    continue
                info = TopicInfo(
                    name=channel.topic,
                    msg_type=schema.name,
                    message_count=count,
                    serialization_format=channel.message_encoding,
                    offered_qos_profiles=channel.metadata.get("offered_qos_profiles", ""),
                    type_hash=channel.metadata.get("topic_type_hash")
                    or hashes.get(channel.topic, ""),
                )
                topics[channel.topic] = (info, schema)
        return topics

    # -- summary ----------------------------------------------------------------------------

    @property
    def topics(self) -> tuple[TopicInfo, ...]:
        """Every topic, in order of first appearance."""
        return tuple(info for info, _ in self._topics.values())

    def topic(self, name: str) -> TopicInfo:
        """One topic by name. Raises :class:`BagError` if the bag has no such topic."""
        self._check_topics([name])
        return self._topics[name][0]

    def definition(self, name: str) -> str:
        """The ``ros2msg`` schema text of a topic (``""`` if the bag stores another encoding or
        none). Raises :class:`BagError` if the bag has no such topic."""
        self._check_topics([name])
        schema = self._topics[name][1]
        return schema.data.decode("utf-8", "replace") if schema.encoding == "ros2msg" else ""

    @property
    def message_count(self) -> int:
        """Messages in the bag (recovered ones, if truncated)."""
        return sum(sum(f.counts.values()) for f in self._files)

    @property
    def start_time_ns(self) -> int:
        """Earliest message log time [ns] (0 if empty)."""
        return min((f.start for f in self._files if f.start is not None), default=0)

    @property
    def end_time_ns(self) -> int:
        """Latest message log time [ns] (0 if empty)."""
        return max((f.end for f in self._files if f.end is not None), default=0)

    @property
    def duration_ns(self) -> int:
        """``end_time_ns - start_time_ns`` [ns], as rosbag2 metadata counts it."""
        return self.end_time_ns - self.start_time_ns

    @property
    def storage(self) -> str:
        """``mcap`` or ``sqlite3`` (rosbag2's storage plugin of the bag's files)."""
        return "sqlite3" if all(isinstance(f, Db3File) for f in self._files) else "mcap"

    @property
    def integrity(self) -> str:
        """What a reader can verify of this bag's bytes, in a sentence: MCAP chunks carry
        CRC-32s (checked whenever a chunk is read; a mismatch is a :class:`BagError`); rosbag2's
        sqlite3 storage has none, so a changed byte inside a message cannot be detected."""
        if self.storage == "sqlite3":
            return (
                "sqlite3: no checksums, cannot be verified (a changed byte in a message goes "
                "unseen); tables, counts and stamp order checked"
            )
        mcap = [f for f in self._files if isinstance(f, McapFile)]
        if any(not f.indexed for f in mcap):
            return "mcap (no summary, scanned): the CRC-32 of every chunk that stores one checked"
        chunks = sum(len(f.chunk_indexes) for f in mcap)
        bare = sum(f.chunks_without_crc() for f in mcap)
        if bare:
            return (
                f"mcap: CRC-32 of {chunks - bare} of {chunks} chunks checked; {bare} store none "
                "(their writer's choice) and cannot be verified"
            )
        return f"mcap: CRC-32 of all {chunks} chunks checked"

    @property
    def profile(self) -> str:
        """Header profile of the first file (``ros2`` for rosbag2-compatible bags)."""
        return self._files[0].header.profile if self._files[0].header else ""

    @property
    def library(self) -> str:
        """Header library of the first file (who wrote it)."""
        return self._files[0].header.library if self._files[0].header else ""

    # -- messages ---------------------------------------------------------------------------

    def messages(self, topics: Iterable[str] | str | None = None) -> Iterator[BagMessage]:
        """Iterate raw messages, optionally only some topics.

        Finished files yield in log-time order (merged across files); truncated or unindexed
        files in file order.

        Raises:
            BagError: A requested topic is not in the bag, or its data is damaged (a chunk whose
                CRC does not match, naming the chunk's log-time span).
        """
        types = {name: info.msg_type for name, (info, _) in self._topics.items()}
        for topic, log_time, publish_time, sequence, data in self.payloads(topics):
            yield BagMessage(topic, types[topic], log_time, publish_time, sequence, bytes(data))

    def payloads(self, topics: Iterable[str] | str | None = None) -> Iterator[Payload]:
        """Like :meth:`messages`, as ``(topic, log_time_ns, publish_time_ns, sequence, data)``
        tuples; ``data`` is a ``memoryview`` of the CDR bytes (valid while referenced)."""
        wanted = None if topics is None else ([topics] if isinstance(topics, str) else list(topics))
        if wanted is not None:
            self._check_topics(wanted)
        streams = [self._file_payloads(f, wanted) for f in self._files]
        if len(streams) == 1:
            yield from streams[0]
        else:
            yield from heapq.merge(*streams, key=lambda m: m[1])

    def decoded(
        self, topics: Iterable[str] | str | None = None
    ) -> Iterator[tuple[BagMessage, Any]]:
        """Iterate ``(message, decoded object)``; objects have the ``.msg`` fields as attributes."""
        for message in self.messages(topics):
            yield message, self.decode(message)

    def decode(self, message: BagMessage) -> Any:
        """Decode one message's CDR bytes with the schema stored in the bag (no rclpy).

        Raises:
            BagError: The topic is not CDR/``ros2msg``, the schema does not parse, or the bytes do
                not match it.
        """
        decoder = self.decoder(message.topic)
        try:
            return decoder(message.data)
        except Exception as err:  # the dynamic decoder raises struct/index/unicode errors alike
            raise BagError(
                f"{self.path}: cannot decode {message.topic!r} at {message.log_time_ns} ns as "
                f"{message.msg_type}: {err}"
            ) from err

    def decoder(self, topic: str) -> Callable[[bytes], Any]:
        """The dynamic CDR decoder of a topic (built once from its schema; no rclpy).

        Raises:
            BagError: Unknown topic, not CDR/``ros2msg``, or the schema does not parse.
        """
        if (decoder := self._decoders.get(topic)) is not None:
            return decoder
        self._check_topics([topic])
        info, schema = self._topics[topic]
        if info.serialization_format != "cdr" or schema.encoding != "ros2msg":
            raise BagError(
                f"{self.path}: topic {topic!r} is {info.serialization_format!r} with a "
                f"{schema.encoding!r} schema; only cdr with ros2msg schemas can be decoded"
            )
        try:
            decoder = DecoderFactory().decoder_for("cdr", schema)
        except Exception as err:  # the vendored .msg parser raises assorted errors
            raise BagError(f"{self.path}: schema of {info.msg_type} does not parse: {err}") from err
        self._decoders[topic] = decoder  # not None: cdr with a ros2msg schema always gets one
        return decoder

    def tables(self, topics: Iterable[str]) -> dict[str, MessageTable]:
        """The messages of some topics as one :class:`~auv_bag.columns.MessageTable` each, in the
        order of :meth:`payloads` (finished MCAP files without a Python object per message).

        Raises:
            BagError: As :meth:`payloads`.
        """
        wanted = list(topics)
        self._check_topics(wanted)
        parts: dict[str, list[MessageTable]] = {t: [] for t in wanted}
        for f in self._files:
            channels = {c.id: c.topic for c in f.channels.values() if c.topic in wanted}
            if isinstance(f, McapFile) and f.indexed:
                found = f.tables(channels)
            else:
                rows: dict[str, list[tuple[int, memoryview]]] = {t: [] for t in channels.values()}
                for topic, log_time, _, _, data in self._file_payloads(f, wanted):
                    rows[topic].append((log_time, data))
                found = {t: table_of(t, r) for t, r in rows.items()}
            for topic, table in found.items():
                parts[topic].append(table)
        return {t: merge_tables(p) if p else table_of(t, []) for t, p in parts.items()}

    def _file_payloads(self, f: McapFile | Db3File, wanted: list[str] | None) -> Iterator[Payload]:
        channels = {
            c.id: c.topic for c in f.channels.values() if wanted is None or c.topic in wanted
        }
        if channels:
            yield from f.payloads(channels)

    def _check_topics(self, names: Iterable[str]) -> None:
        if unknown := [n for n in names if n not in self._topics]:
            raise BagError(
                f"{self.path}: no topic {', '.join(map(repr, unknown))} in the bag; "
                f"topics: {sorted(self._topics)}"
            )

    def __enter__(self) -> BagReader:
        return self

    def __exit__(self, *exc: object) -> None:
        """Nothing to release: files are opened per iteration."""


def open_bag(path: str | Path, *, allow_empty: bool = False) -> BagReader:
    """Open a bare ``.mcap`` file or a rosbag2 bag directory for reading.

    Args:
        path: The ``.mcap`` file or the bag directory.
        allow_empty: Accept a bag without messages instead of raising.

    Raises:
        BagError: Missing path, not MCAP (bad magic), no messages, channel without schema, or an
            unusable ``metadata.yaml``.
    """
    return BagReader(path, allow_empty=allow_empty)
