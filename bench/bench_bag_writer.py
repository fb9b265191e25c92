"""Bag writer speed: us per message of ``BagWriter.write`` on its own MCAP records
(:mod:`auv_bag.chunk_writer`) and on the ``mcap`` library's writer (as before), side by side.

Run: ``.venv/bin/python bench/bench_bag_writer.py [--ticks N] [--repeat R] [--compression C]``.
Every variant writes the same N ticks of the composed graph (50 ms each, eight messages: odometry
ENU and NED, real CDR of ~730 B; fin state, rudder and stern commands, guidance reference, CDR-like
JointState of ~100 B; sim status ~200 B; clock 12 B) with the recorder's defaults (1 s flush,
1 MiB chunks, zstd). A figure is the best of R runs of the writes plus the final flush (the last
chunk compressed and written: every chunk's compression is inside the figure), per message; the
runs are interleaved so that load drifts hit all variants. The library variant is BagWriter's
write path before this change (its checks, counts and flush rule on ``mcap.writer.Writer``). The
messages read back (channel, times, sequence, bytes) must be the same from every variant. Timing
depends on the machine and its load; tests never assert on it.
"""

from __future__ import annotations

import argparse
import operator
import struct
import tempfile
import time
from pathlib import Path
from typing import Any

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from auv_bag import BagWriter, message_definition, qos_profiles_yaml, type_hash
from auv_bag.schema import SCHEMA_ENCODING
from auv_contract.convert import odometry_enu_bytes, odometry_ned_bytes
from auv_contract.interface import (
    CLOCK,
    FIN_STATE,
    ODOM,
    ODOM_NED,
    REFERENCE,
    RUDDER_CMD,
    SIM_STATUS,
    STERN_CMD,
    Topic,
)

TICK_NS = 50_000_000
TOPICS = (ODOM, ODOM_NED, FIN_STATE, RUDDER_CMD, STERN_CMD, REFERENCE, SIM_STATUS, CLOCK)
_COMPRESSION = {
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
    "none": CompressionType.NONE,
}


def _joint_state(k: int, t_ns: int, names: tuple[str, ...]) -> bytes:
    """JointState-shaped CDR: stamp, frame id, names, position/velocity/effort arrays."""
    sec, nanosec = divmod(t_ns, 1_000_000_000)
    out = b"\x00\x01\x00\x00" + struct.pack("<iII", sec, nanosec, 1) + b"\x00\x00\x00\x00"
    out += struct.pack("<I", len(names))
    for name in names:
        raw = name.encode() + b"\x00"
        out += struct.pack("<I", len(raw)) + raw + b"\x00" * (-len(raw) % 4)
    out += b"\x00" * (-(len(out) - 4) % 8)
    values = [0.001 * k * (i + 1) for i in range(len(names))]
    for _ in range(3):
        out += struct.pack(f"<I4x{len(names)}d", len(names), *values)
    return out


def tick(k: int) -> list[bytes]:
    """The eight payloads of tick ``k``, in :data:`TOPICS` order."""
    t = k * TICK_NS
    state = (0.1 * k, 0.01 * k, -5.0, 0.0, 0.02, 0.001 * k, 1.5, 0.0, 0.01, 0.0, 0.001, 0.0)
    status = struct.pack("<4sI", b"\x00\x01\x00\x00", k) + f"tick {k} running".encode().ljust(192)
    return [
        odometry_enu_bytes(state, t),
        odometry_ned_bytes(state, t),
        _joint_state(k, t, ("rudder", "stern_plane")),
        _joint_state(k, t, ("rudder",)),
        _joint_state(k, t, ("stern_plane",)),
        _joint_state(k, t, ("depth", "yaw")),
        status,
        b"\x00\x01\x00\x00" + struct.pack("<iI", *divmod(t, 1_000_000_000)),
    ]


class LibraryBag:
    """BagWriter's write path before :mod:`auv_bag.chunk_writer`, on ``mcap.writer.Writer``."""

    def __init__(self, path: Path, compression: str) -> None:
        self._stream = path.open("wb")
        self._writer = Writer(self._stream, compression=_COMPRESSION[compression])
        self._writer.start(profile="ros2", library="bench")
        self._flush_every, self._next_flush = 1_000_000_000, None
        self._schemas: dict[str, int] = {}
        self._topics: dict[str, tuple[int, str]] = {}
        self._counts: dict[str, int] = {}
        self._start: int | None = None
        self._end, self.closed = 0, False

    def add_topic(self, topic: Topic) -> None:
        if topic.msg_type not in self._schemas:
            text = message_definition(topic.msg_type).encode()
            self._schemas[topic.msg_type] = self._writer.register_schema(
                topic.msg_type, SCHEMA_ENCODING, text
            )
        meta = {"offered_qos_profiles": qos_profiles_yaml(topic.qos)}
        meta["topic_type_hash"] = type_hash(topic.msg_type)
        channel = self._writer.register_channel(
            topic.name, "cdr", self._schemas[topic.msg_type], meta
        )
        self._topics[topic.name], self._counts[topic.name] = (channel, topic.msg_type), 0

    def write(self, topic: str, log_time_ns: int, data: bytes, publish_time_ns: int | None = None):
        if self.closed:
            raise ValueError("closed")
        if topic not in self._topics:
            raise ValueError(f"topic {topic!r} was not added")
        log_time = self._time(log_time_ns)
        publish_time = log_time if publish_time_ns is None else self._time(publish_time_ns)
        if self._flush_every:
            if self._next_flush is None:
                self._next_flush = log_time + self._flush_every
            elif log_time >= self._next_flush:
                self.flush()
                self._next_flush = log_time + self._flush_every
            elif log_time < self._next_flush - 2 * self._flush_every:
                self._next_flush = log_time + self._flush_every
        channel = self._topics[topic][0]
        self._writer.add_message(channel, log_time, bytes(data), publish_time, self._counts[topic])
        self._counts[topic] += 1
        self._start = log_time if self._start is None else min(self._start, log_time)
        self._end = max(self._end, log_time)

    def flush(self) -> None:
        if self.closed:
            raise ValueError("closed")
        self._writer.flush()

    def close(self) -> None:
        self.closed = True
        self._writer.finish()
        self._stream.close()

    @staticmethod
    def _time(value: int) -> int:
        ns = operator.index(value)
        if not 0 <= ns <= 2**63 - 1:
            raise ValueError(f"{ns} ns is outside [0, 2**63)")
        return ns


def _run(variant: str, path: Path, ticks: list[list[bytes]], compression: str) -> float:
    """Seconds to write ``ticks`` (and the final flush) with one variant; the bag is closed."""
    if variant == "library":
        bag: Any = LibraryBag(path, compression)
        for topic in TOPICS:
            bag.add_topic(topic)
    else:
        bag = BagWriter(path, compression=compression, library="bench")
        for topic in TOPICS:
            bag.add_topic(topic.name, topic.msg_type, topic.qos)
    write, names = bag.write, [t.name for t in TOPICS]
    t0 = time.perf_counter()
    for k, payloads in enumerate(ticks):
        t = k * TICK_NS
        for name, data in zip(names, payloads, strict=True):
            write(name, t, data)
    bag.flush()
    elapsed = time.perf_counter() - t0
    bag.close()
    return elapsed


def _messages(path: Path) -> list[tuple[Any, ...]]:
    with path.open("rb") as stream:
        return [
            (c.topic, m.log_time, m.publish_time, m.sequence, m.data)
            for _, c, m in make_reader(stream, validate_crcs=True).iter_messages()
        ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ticks", type=int, default=6000, help="50 ms ticks per run (8 msgs)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per variant (best counts)")
    parser.add_argument("--compression", choices=list(_COMPRESSION), default="zstd")
    args = parser.parse_args()
    ticks = [tick(k) for k in range(args.ticks)]
    n = sum(len(p) for p in ticks)
    size = sum(len(d) for p in ticks for d in p) / n
    variants = {"library": "mcap library (before)", "own": "BagWriter.write (now)"}
    best = dict.fromkeys(variants, float("inf"))
    with tempfile.TemporaryDirectory() as tmp:
        paths = {v: Path(tmp) / f"{v}.mcap" for v in variants}
        for _ in range(args.repeat):
            for v in variants:
                paths[v].unlink(missing_ok=True)
                best[v] = min(best[v], _run(v, paths[v], ticks, args.compression))
        same = _messages(paths["own"]) == _messages(paths["library"])
    print(
        f"{n} messages ({args.ticks} ticks x 8, mean {size:.0f} B), {args.compression}, "
        f"1 s flush; best of {args.repeat}"
    )
    for v, label in variants.items():
        us = best[v] / n * 1e6
        print(f"  {label:<22} {us:6.2f} us/message")
    print(f"  ratio: x{best['library'] / best['own']:.1f}")
    print(f"  same messages read back: {'yes' if same else 'NO'}")


if __name__ == "__main__":
    main()
