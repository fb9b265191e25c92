"""One topic's messages as byte ranges of one buffer, and the scoring fields gathered with numpy.

:class:`MessageTable` holds a topic's CDR messages in reading order (log time, ties in file order)
as ``starts``/``sizes`` into one ``uint8`` buffer: :meth:`~auv_bag.reader.BagReader.tables` builds
it from a finished MCAP file's chunks without a Python object per message
(:func:`auv_bag.chunks.indexed_tables`), or from :meth:`~auv_bag.reader.BagReader.payloads` for
other storage.

:func:`odometry_columns` and :func:`joint_columns` read the fields of every message at once: the
layout (offsets after the variable-length strings) is learned from the first message with
:mod:`auv_contract.cdr`, every message whose bytes from the frame id up to the values equal the
first one's is read by one gather (the same doubles, bit for bit, as ``struct``), and the others
one by one (``decode_odometry``, ``decode_joint_state``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from auv_contract.cdr import (
    decode_joint_state,
    decode_odometry,
    joint_state_layout,
    odometry_layout,
)

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

__all__ = ["MessageTable", "joint_columns", "merge_tables", "odometry_columns", "table_of"]

_TWIST_AFTER_POSE = 8 * (7 + 36)  # pose.pose (7 doubles) and pose.covariance (36)


@dataclass(frozen=True)
class MessageTable:
    """One topic's messages in reading order."""

    topic: str
    buffer: np.ndarray
    """``uint8`` bytes holding the messages (and possibly others)."""
    starts: np.ndarray
    """Offset of each message's CDR bytes in ``buffer`` (int64)."""
    sizes: np.ndarray
    log_times: np.ndarray
    """Log time of each message [ns] (int64)."""

    def __len__(self) -> int:
        return len(self.starts)

    def data(self, k: int) -> memoryview:
        """The CDR bytes of message ``k``."""
        start = int(self.starts[k])
        return memoryview(self.buffer)[start : start + int(self.sizes[k])]


def table_of(topic: str, messages: Iterable[tuple[int, bytes | memoryview]]) -> MessageTable:
    """A table from ``(log_time, data)`` pairs, kept in the given order."""
    chunks, starts, sizes, times, at = [], [], [], [], 0
    for log_time, data in messages:
        chunks.append(bytes(data))
        starts.append(at)
        sizes.append(len(data))
        times.append(log_time)
        at += len(data)
    return MessageTable(
        topic,
        np.frombuffer(b"".join(chunks), np.uint8),
        np.array(starts, np.int64),
        np.array(sizes, np.int64),
        np.array(times, np.int64),
    )


def merge_tables(tables: Sequence[MessageTable]) -> MessageTable:
    """Tables of one topic from several files, merged by log time (ties: earlier file first)."""
    if len(tables) == 1:
        return tables[0]
    shift = np.cumsum([0] + [len(t.buffer) for t in tables[:-1]])
    starts = np.concatenate([t.starts + s for t, s in zip(tables, shift, strict=True)])
    times = np.concatenate([t.log_times for t in tables])
    order = np.argsort(times, kind="stable")
    return MessageTable(
        tables[0].topic,
        np.concatenate([t.buffer for t in tables]),
        starts[order],
        np.concatenate([t.sizes for t in tables])[order],
        times[order],
    )


def _gather(table: MessageTable, offset: int, size: int, dtype: str) -> np.ndarray:
    """``(N, size // itemsize)`` values at ``offset`` of every message (clipped to the buffer)."""
    idx = table.starts[:, None] + (offset + np.arange(size))
    np.minimum(idx, len(table.buffer) - 1, out=idx)
    return table.buffer[idx].view(dtype)


def _same_layout(table: MessageTable, head: memoryview, at: int, need: int) -> np.ndarray:
    """Messages whose encapsulation and bytes 12..at equal message 0's and that hold ``need``
    bytes: those can be read at message 0's offsets."""
    key = np.frombuffer(bytes(head[:2]) + bytes(head[12:at]), np.uint8)
    cols = np.r_[0:2, 12:at]
    idx = table.starts[:, None] + cols
    np.minimum(idx, len(table.buffer) - 1, out=idx)
    return (table.sizes >= need) & np.all(table.buffer[idx] == key, axis=1)


def _stamps(table: MessageTable, e: str) -> np.ndarray:
    sec = _gather(table, 4, 4, e + "i4")[:, 0].astype(np.int64)
    nanosec = _gather(table, 8, 4, e + "u4")[:, 0].astype(np.int64)
    return sec * 1_000_000_000 + nanosec


def odometry_columns(table: MessageTable) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(stamps [ns] (N,), pose (N, 7): x y z qx qy qz qw, twist (N, 6))`` of Odometry messages.

    Raises:
        ValueError | struct.error: A message is not plain CDR or too short.
    """
    n = len(table)
    if n == 0:
        return np.empty(0, np.int64), np.empty((0, 7)), np.empty((0, 6))
    first = table.data(0)
    e, at, _, _ = odometry_layout(first)
    same = _same_layout(table, first, at, at + _TWIST_AFTER_POSE + 48)
    stamps = _stamps(table, e)
    pose = _gather(table, at, 56, e + "f8").astype(float)
    twist = _gather(table, at + _TWIST_AFTER_POSE, 48, e + "f8").astype(float)
    for k in np.flatnonzero(~same):
        stamps[k], pose[k], twist[k] = decode_odometry(table.data(int(k)))
    return stamps, pose, twist


def joint_columns(table: MessageTable, keys: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """``(stamps [ns] (N,), values (N, len(keys)))`` of JointState messages: the ``position`` of
    each named joint (NaN where a message lacks the name or its value).

    Raises:
        ValueError | struct.error: A message is not plain CDR, too short or has non-UTF-8 names.
    """
    n = len(table)
    values = np.full((n, len(keys)), math.nan)
    if n == 0:
        return np.empty(0, np.int64), values
    first = table.data(0)
    e, at, names, count = joint_state_layout(first)
    same = _same_layout(table, first, at, at + 8 * count)
    stamps = _stamps(table, e)
    if count:
        positions = _gather(table, at, 8 * count, e + "f8").astype(float)
        for j, key in enumerate(keys):
            if key in names and names.index(key) < count:
                values[:, j] = positions[:, names.index(key)]
    for k in np.flatnonzero(~same):
        stamp, row_names, row = decode_joint_state(table.data(int(k)))
        stamps[k] = stamp
        values[k] = [
            row[row_names.index(key)] if key in row_names and row_names.index(key) < len(row)
            else math.nan
            for key in keys
        ]  # fmt: skip
    return stamps, values
