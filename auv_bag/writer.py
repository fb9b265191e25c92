"""Write rosbag2-compatible (Jazzy, metadata version 9) MCAP bags from serialized CDR messages.

What is written, per record (rosbag2 ``mcap_storage.cpp`` is the model; the records are packed by
:mod:`auv_bag.chunk_writer`, byte for byte what ``mcap.writer.Writer`` would write):

* Header: profile ``ros2`` (rosbags refuses anything else), library ``remus-spiral-autopilot/<v>``.
* Schema per message type: name ``pkg/msg/Type``, encoding ``ros2msg``, the full dependency closure
  from :func:`auv_bag.schema.message_definition`.
* Channel per topic: encoding ``cdr``; metadata ``offered_qos_profiles`` (Jazzy v9 YAML list, from
  the graph's :class:`~auv_contract.interface.Qos`) and ``topic_type_hash`` (RIHS01 or ``""``).
* Messages: ``log_time`` = sim time [ns]; ``publish_time`` defaults to ``log_time`` so that bags of
  the same run are byte-identical; ``sequence`` counts per topic from 0.
* On :meth:`BagWriter.close`: a ``rosbag2`` metadata record (``serialized_metadata`` = complete v9
  ``BagMetadata`` YAML), then summary and footer. ``layout="directory"`` also writes
  ``<dir>/metadata.yaml`` next to ``<dir>/<dir>_0.mcap`` (needed by ``ros2 bag play <dir>``).

Crash safety: chunks are closed and flushed every ``flush_every_ns`` of *log* time (sim time), so a
writer killed before ``close()`` loses at most that much of the run; :mod:`auv_bag.reader`
recovers the rest (``truncated=True``).
"""

from __future__ import annotations

import functools
import importlib.metadata
import operator
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, Literal

import yaml

from auv_bag.chunk_writer import COMPRESSIONS, ChunkedMcapWriter, McapChannel
from auv_bag.errors import BagError
from auv_bag.schema import SCHEMA_ENCODING, message_definition, normalize_type, type_hash
from auv_contract.interface import Qos

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping
    from types import TracebackType

__all__ = ["BagWriter", "bag_metadata", "qos_profile", "qos_profiles_yaml", "yaml_text"]

INFINITE_DURATION = {"sec": 9223372036, "nsec": 854775807}
"""``RMW_DURATION_INFINITE`` as rosbag2 writes it (deadline, lifespan, lease) [s, ns]."""
_RELIABILITY = ("reliable", "best_effort")
_DURABILITY = ("volatile", "transient_local")
_MAX_TIME_NS = 2**63 - 1  # rosbag2 stores int64 time points
_NO_FLUSH = 2**64  # above every log time: flushing disabled


@functools.cache
def _default_library() -> str:
    try:
        version = importlib.metadata.version("remus-spiral-autopilot")
    except importlib.metadata.PackageNotFoundError:
        version = "0+unknown"
    return f"remus-spiral-autopilot/{version}"


def qos_profile(qos: Qos) -> dict[str, Any]:
    """One offered QoS profile as the Jazzy (v9) rosbag2 YAML map: policy names, infinite durations.

    Raises:
        BagError: A policy rosbag2 cannot replay (``unknown`` fails publisher creation).
    """
    if qos.reliability not in _RELIABILITY or qos.durability not in _DURABILITY or qos.depth < 1:
        raise BagError(
            f"QoS {qos} cannot be recorded: expected reliability in {_RELIABILITY}, durability in "
            f"{_DURABILITY} and keep_last depth >= 1"
        )
    return {
        "history": "keep_last",
        "depth": qos.depth,
        "reliability": qos.reliability,
        "durability": qos.durability,
        "deadline": dict(INFINITE_DURATION),
        "lifespan": dict(INFINITE_DURATION),
        "liveliness": "automatic",
        "liveliness_lease_duration": dict(INFINITE_DURATION),
        "avoid_ros_namespace_conventions": False,
    }


def yaml_text(data: Any) -> str:
    """Block-style YAML in the given key order, without trailing newline (like ``YAML::Dump``)."""
    return yaml.safe_dump(data, default_flow_style=False, sort_keys=False, width=2**30).rstrip("\n")


def qos_profiles_yaml(profiles: Qos | Iterable[Qos]) -> str:
    """The ``offered_qos_profiles`` channel metadata: a YAML list of :func:`qos_profile` maps."""
    items = [profiles] if isinstance(profiles, Qos) else list(profiles)
    return yaml_text([qos_profile(q) for q in items])


def bag_metadata(
    *,
    topics: Iterable[tuple[str, str, Qos, int]],
    start_ns: int,
    end_ns: int,
    file_name: str,
    custom_data: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """A complete rosbag2 ``BagMetadata`` (version 9) dict, every key in encoder order.

    Args:
        topics: ``(name, msg_type, qos, message_count)`` per topic.
        start_ns: Earliest message log time [ns] (0 for an empty bag).
        end_ns: Latest message log time [ns]; ``duration = end_ns - start_ns`` as rosbag2 writes it.
        file_name: The data file, relative to the bag directory.
        custom_data: Free string key/value pairs (``custom_data``).
    """
    topics = list(topics)
    count = sum(t[3] for t in topics)
    duration = {"nanoseconds": end_ns - start_ns}
    starting_time = {"nanoseconds_since_epoch": start_ns}
    return {
        "version": 9,
        "storage_identifier": "mcap",
        "duration": duration,
        "starting_time": starting_time,
        "message_count": count,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": name,
                    "type": msg_type,
                    "serialization_format": "cdr",
                    "offered_qos_profiles": [qos_profile(qos)],
                    "type_description_hash": type_hash(msg_type),
                },
                "message_count": n,
            }
            for name, msg_type, qos, n in topics
        ],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [file_name],
        "files": [
            {
                "path": file_name,
                "starting_time": dict(starting_time),
                "duration": dict(duration),
                "message_count": count,
            }
        ],
        "custom_data": dict(custom_data or {}),
        "ros_distro": "jazzy",
    }


def _make_folder(folder: Path) -> None:
    """Create ``folder`` (and its parents), or raise :class:`BagError` saying why not."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise BagError(f"{folder}: cannot create the bag folder ({err.strerror or err})") from err


class BagWriter:
    """Writes one rosbag2-compatible MCAP bag; use as a context manager (close is idempotent).

    Args:
        path: ``run.mcap`` for ``layout="file"``; the bag directory for ``layout="directory"``
            (data in ``<dir>/<dir>_0.mcap``, plus ``<dir>/metadata.yaml`` on close).
        compression: Chunk compression: ``"zstd"``, ``"lz4"`` or ``"none"``.
        chunk_size: Uncompressed chunk size that closes a chunk early [bytes].
        flush_every_ns: Close the chunk and flush the file after this much log time [ns]; ``None``
            or 0 disables (then a killed writer loses everything since the last full chunk).
        layout: ``"file"`` (bare ``.mcap``) or ``"directory"`` (rosbag2 bag directory).
        library: Header ``library`` text.
        custom_data: String pairs stored in the metadata's ``custom_data``.
        overwrite: Replace an existing bag instead of raising :class:`BagError`.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        compression: Literal["zstd", "lz4", "none"] = "zstd",
        chunk_size: int = 1024 * 1024,
        flush_every_ns: int | None = 1_000_000_000,
        layout: Literal["file", "directory"] = "file",
        library: str | None = None,
        custom_data: Mapping[str, str] | None = None,
        overwrite: bool = False,
    ) -> None:
        self.path = Path(path)
        if compression not in COMPRESSIONS:
            raise BagError(
                f"{self.path}: compression {compression!r} is not one of {list(COMPRESSIONS)}"
            )
        if layout not in ("file", "directory"):
            raise BagError(f"{self.path}: layout {layout!r} is not 'file' or 'directory'")
        if chunk_size < 1 or (flush_every_ns or 0) < 0:
            raise BagError(f"{self.path}: chunk_size must be >= 1 B and flush_every_ns >= 0 ns")
        self._custom = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self.metadata_path: Path | None = None
        if layout == "directory":
            self.data_path = self.path / f"{self.path.name}_0.mcap"
            self.metadata_path = self.path / "metadata.yaml"
            if self.path.exists() and not self.path.is_dir():
                raise BagError(f"{self.path}: exists and is not a directory")
            if self.path.is_dir() and any(self.path.iterdir()) and not overwrite:
                raise BagError(f"{self.path}: bag directory exists and is not empty")
            _make_folder(self.path)
            self.metadata_path.unlink(missing_ok=True)
        else:
            self.data_path = self.path
            if self.path.exists() and not overwrite:
                raise BagError(f"{self.path}: file exists (pass overwrite=True to replace it)")
            _make_folder(self.path.parent)
        try:
            self._stream: IO[bytes] = self.data_path.open("wb")
        except OSError as err:
            raise BagError(f"{self.data_path}: cannot create bag file: {err}") from err
        self._writer = ChunkedMcapWriter(
            self._stream,
            profile="ros2",
            library=library or _default_library(),
            compression=compression,
            chunk_size=chunk_size,
        )
        self._stream.flush()  # a writer killed before its first flush still leaves a valid header
        self._flush_every = flush_every_ns or 0
        self._next_flush: int | None = None
        # write() takes its slow path (_flush_clock) unless low <= log time < high [ns]
        self._flush_low, self._flush_high = (-1, -1) if self._flush_every else (-1, _NO_FLUSH)
        self._schemas: dict[str, int] = {}
        self._topics: dict[str, tuple[str, Qos]] = {}  # name -> (type, qos)
        self._channels: dict[str, McapChannel] = {}  # name -> channel (count = messages)
        self._records: dict[str, dict[str, str]] = {}
        self.closed = False

    # -- registration and writing ------------------------------------------------------------

    def add_topic(self, name: str, msg_type: str, qos: Qos | None = None) -> None:
        """Register a topic (and its type's schema, once per type) before writing to it.

        Args:
            name: Topic name as it should appear in the bag, e.g. ``"/remus/odom"``.
            msg_type: Interface name, e.g. ``"nav_msgs/msg/Odometry"`` (``pkg/Type`` is stored as
                ``pkg/msg/Type``).
            qos: The publisher's offered QoS (default: reliable, volatile, keep_last 10).

        Raises:
            BagError: Writer closed, topic registered twice, unknown type or unrecordable QoS.
        """
        self._check_open()
        qos, msg_type = qos or Qos(), normalize_type(msg_type)
        if not name or name in self._topics:
            raise BagError(f"{self.data_path}: topic {name!r} is empty or registered twice")
        metadata = {
            "offered_qos_profiles": qos_profiles_yaml(qos),
            "topic_type_hash": type_hash(msg_type),
        }
        if msg_type not in self._schemas:
            text = message_definition(msg_type)
            self._schemas[msg_type] = self._writer.add_schema(
                msg_type, SCHEMA_ENCODING, text.encode("utf-8")
            )
        channel = self._writer.add_channel(name, "cdr", self._schemas[msg_type], metadata)
        self._topics[name], self._channels[name] = (msg_type, qos), channel

    def write(
        self, topic: str, log_time_ns: int, data: bytes, publish_time_ns: int | None = None
    ) -> None:
        """Append one serialized (CDR) message.

        Args:
            topic: A name registered with :meth:`add_topic`.
            log_time_ns: Receive/sim time [ns]; readers order and ``ros2 bag play`` paces by it.
            data: The CDR bytes (``rclpy.serialization.serialize_message`` or a raw subscription).
            publish_time_ns: Send time [ns]; defaults to ``log_time_ns`` (deterministic bags).

        Raises:
            BagError: Writer closed, unknown topic or a time outside ``[0, 2**63)`` ns.
        """
        channel = self._channels.get(topic)  # the one lookup; then fast paths for int times
        if channel is None or self.closed:
            self._check_open()
            raise BagError(f"{self.data_path}: topic {topic!r} was not added (add_topic first)")
        if type(log_time_ns) is not int or not 0 <= log_time_ns <= _MAX_TIME_NS:
            log_time_ns = self._time(log_time_ns, "log_time_ns")
        if publish_time_ns is None:
            publish_time_ns = log_time_ns
        elif type(publish_time_ns) is not int or not 0 <= publish_time_ns <= _MAX_TIME_NS:
            publish_time_ns = self._time(publish_time_ns, "publish_time_ns")
        if not self._flush_low <= log_time_ns < self._flush_high:
            self._flush_clock(log_time_ns)
        if type(data) is not bytes:
            data = bytes(data)
        self._writer.add_message(channel, log_time_ns, publish_time_ns, channel.count, data)

    def _flush_clock(self, log_time: int) -> None:
        """The flush rule, for a log time [ns] outside the fast path's window: flush *before* the
        first message past the period (whole ticks per chunk); a clock that went back more than
        two periods restarts the period on the new clock."""
        if not self._flush_every:
            return
        if self._next_flush is not None and log_time >= self._next_flush:
            self.flush()
        self._next_flush = log_time + self._flush_every
        self._flush_low = self._next_flush - 2 * self._flush_every
        self._flush_high = self._next_flush

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        """Store an MCAP ``Metadata`` record (string pairs), written on :meth:`close` before the
        ``rosbag2`` record; a second call with the same name replaces the first.

        Raises:
            BagError: Writer closed, or the name is ``rosbag2`` (written by the writer itself).
        """
        self._check_open()
        if name == "rosbag2":
            raise BagError(f"{self.data_path}: the 'rosbag2' metadata record is the writer's own")
        self._records[name] = {str(k): str(v) for k, v in data.items()}

    def write_metadata_now(self, name: str, data: Mapping[str, str]) -> None:
        """Write an MCAP ``Metadata`` record at once, between chunks, and flush it (a writer
        killed later still leaves it; :meth:`add_metadata` records are written on close).

        Raises:
            BagError: Writer closed, or the name is ``rosbag2``.
        """
        self._check_open()
        if name == "rosbag2":
            raise BagError(f"{self.data_path}: the 'rosbag2' metadata record is the writer's own")
        self._writer.add_metadata(name, {str(k): str(v) for k, v in data.items()})
        self._stream.flush()

    def flush(self) -> None:
        """Close the open chunk and flush it to the OS (survives a killed process, not a crash)."""
        self._check_open()
        self._writer.flush()

    # -- state ------------------------------------------------------------------------------

    @property
    def message_count(self) -> int:
        """Messages written so far, all topics."""
        return self._writer.message_count

    @property
    def topic_counts(self) -> dict[str, int]:
        """Messages written so far per topic (a copy)."""
        return {name: channel.count for name, channel in self._channels.items()}

    def metadata(self) -> dict[str, Any]:
        """The v9 ``BagMetadata`` dict for what has been written so far."""
        topics = [(n, t, q, self._channels[n].count) for n, (t, q) in self._topics.items()]
        start = self._writer.message_start
        return bag_metadata(
            topics=topics,
            start_ns=start or 0,
            end_ns=self._writer.message_end if start is not None else 0,
            file_name=self.data_path.name,
            custom_data=self._custom,
        )

    # -- closing ----------------------------------------------------------------------------

    def close(self) -> None:
        """Write the ``rosbag2`` record, summary and footer (and ``metadata.yaml``). Idempotent."""
        if self.closed:
            return
        self.closed = True
        metadata = self.metadata()
        try:
            for name, data in self._records.items():
                self._writer.add_metadata(name, data)
            self._writer.add_metadata("rosbag2", {"serialized_metadata": yaml_text(metadata)})
            self._writer.finish()
        finally:
            self._stream.close()
        if self.metadata_path is not None:
            tmp = self.metadata_path.with_suffix(".yaml.tmp")
            tmp.write_text(
                yaml_text({"rosbag2_bagfile_information": metadata}) + "\n", encoding="utf-8"
            )
            tmp.replace(self.metadata_path)

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def _check_open(self) -> None:
        if self.closed:
            raise BagError(f"{self.data_path}: bag writer is closed")

    def _time(self, value: int, what: str) -> int:
        try:
            ns = operator.index(value)
        except TypeError as err:
            raise BagError(f"{self.data_path}: {what} must be integer ns, got {value!r}") from err
        if not 0 <= ns <= _MAX_TIME_NS:
            raise BagError(f"{self.data_path}: {what} = {ns} ns is outside [0, 2**63)")
        return ns
