"""rosbag2's sqlite3 storage (``.db3``), read with the standard library's :mod:`sqlite3`.

The tables, as rosbag2 (``rosbag2_storage_default_plugins/sqlite``) and rosbags write them:

* ``topics(id, name, type, serialization_format, offered_qos_profiles, type_description_hash)``;
  schema version 1 has no QoS column, versions before 4 no hash;
* ``messages(id, topic_id, timestamp, data)``: receive time [ns] and CDR bytes;
* ``message_definitions(id, topic_type, encoding, encoded_message_definition,
  type_description_hash)`` from schema version 4 (Iron and later); older bags carry no definitions,
  so the installed ``.msg`` files stand in (:func:`auv_bag.schema.message_definition`);
* ``metadata(id, metadata_version, metadata)``: the ``metadata.yaml`` text (informational).

A :class:`Db3File` looks like an MCAP file's index to :class:`~auv_bag.reader.BagReader` (schemas
and channels as ``mcap`` records, counts, times) and yields messages in timestamp order (ties:
insertion order). The file is opened read-only and immutable: nothing is written, not even a
journal.
"""

from __future__ import annotations

import contextlib
import sqlite3
from typing import TYPE_CHECKING

from mcap.records import Channel, ChunkIndex, Schema

from auv_bag.errors import BagError
from auv_bag.schema import SCHEMA_ENCODING, message_definition

if TYPE_CHECKING:
    from collections.abc import Iterator, Mapping
    from pathlib import Path

    from auv_bag.chunks import Payload

__all__ = ["SQLITE_MAGIC", "Db3File"]

SQLITE_MAGIC = b"SQLite format 3\x00"


def _columns(db: sqlite3.Connection, table: str) -> list[str]:
    return [row[1] for row in db.execute(f"PRAGMA table_info({table})")]


class Db3File:
    """The index and messages of one rosbag2 sqlite3 file (see the module docstring).

    Raises:
        BagError: Not an SQLite file, or without rosbag2's ``topics``/``messages`` tables.
    """

    header = None
    truncated = False
    indexed = False
    chunk_indexes: list[ChunkIndex] = []  # noqa: RUF012 (read-only, never appended to)

    def __init__(self, path: Path) -> None:
        self.path = path
        self.schemas: dict[int, Schema] = {}
        self.channels: dict[int, Channel] = {}
        self.counts: dict[int, int] = {}
        self.start: int | None = None
        self.end: int | None = None
        self.rosbag2: str | None = None
        try:
            with contextlib.closing(self._connect()) as db:
                self._read_index(db)
        except sqlite3.Error as err:
            raise BagError(f"{path}: not a readable rosbag2 sqlite3 file ({err})") from err

    def _connect(self) -> sqlite3.Connection:
        return sqlite3.connect(f"file:{self.path}?mode=ro&immutable=1", uri=True)

    def _read_index(self, db: sqlite3.Connection) -> None:
        topic_columns = _columns(db, "topics")
        if not topic_columns or not _columns(db, "messages"):
            raise BagError(f"{self.path}: SQLite file without rosbag2's topics/messages tables")
        definitions = {}
        if _columns(db, "message_definitions"):
            definitions = {
                name: (encoding, text)
                for name, encoding, text in db.execute(
                    "SELECT topic_type, encoding, encoded_message_definition "
                    "FROM message_definitions ORDER BY id"
                )
            }
        optional = [
            c for c in ("offered_qos_profiles", "type_description_hash") if c in topic_columns
        ]
        query = ", ".join(["id", "name", "type", "serialization_format", *optional])
        schema_ids: dict[str, int] = {}
        for row in db.execute(f"SELECT {query} FROM topics ORDER BY id"):
            cid, name, msg_type, encoding = row[:4]
            extra = dict(zip(optional, row[4:], strict=True))
            if msg_type not in schema_ids:
                schema_ids[msg_type] = len(schema_ids) + 1
                self.schemas[schema_ids[msg_type]] = self._schema(
                    schema_ids[msg_type], msg_type, definitions
                )
            self.channels[cid] = Channel(
                id=cid,
                schema_id=schema_ids[msg_type],
                topic=name,
                message_encoding=encoding,
                metadata={
                    "offered_qos_profiles": extra.get("offered_qos_profiles") or "",
                    "topic_type_hash": extra.get("type_description_hash") or "",
                },
            )
        for cid, count, first, last in db.execute(
            "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages "
            "GROUP BY topic_id"
        ):
            self.counts[cid] = count
            self.start = first if self.start is None else min(self.start, first)
            self.end = last if self.end is None else max(self.end, last)
        if "metadata" in _columns(db, "metadata"):
            row = db.execute("SELECT metadata FROM metadata ORDER BY id DESC LIMIT 1").fetchone()
            self.rosbag2 = row[0] if row else None

    def _schema(
        self, sid: int, msg_type: str, definitions: Mapping[str, tuple[str, str]]
    ) -> Schema:
        """The stored definition of a type, else the installed one, else an empty schema."""
        encoding, text = definitions.get(msg_type, ("", ""))
        if not text:
            try:
                encoding, text = SCHEMA_ENCODING, message_definition(msg_type)
            except BagError:
                encoding, text = "", ""
        return Schema(id=sid, name=msg_type, encoding=encoding, data=text.encode())

    def payloads(self, channels: Mapping[int, str]) -> Iterator[Payload]:
        """Messages of ``channels`` (id -> topic) by timestamp; publish time = timestamp."""
        if not channels:
            return
        marks = ", ".join("?" * len(channels))
        sequence = dict.fromkeys(channels, 0)
        try:
            with contextlib.closing(self._connect()) as db:
                rows = db.execute(
                    "SELECT topic_id, timestamp, data FROM messages "
                    f"WHERE topic_id IN ({marks}) ORDER BY timestamp, id",
                    list(channels),
                )
                for cid, timestamp, data in rows:
                    yield channels[cid], timestamp, timestamp, sequence[cid], memoryview(data)
                    sequence[cid] += 1
        except sqlite3.Error as err:
            raise BagError(f"{self.path}: cannot read messages ({err})") from err
