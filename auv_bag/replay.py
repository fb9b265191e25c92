"""Open-loop replay, the pure part (no rclpy): a bag's ticks for a controller, and the new bag.

A replay feeds real controller nodes with a bag's odometry and references in lockstep, as the
simulator does (:mod:`auv_sim_node.lockstep`): tick k (the references of its stamp, ``/clock``,
the odometry, all stamped ``t_k``) goes out, and the next one only once every required command
stamped ``t_k`` is in. Nothing is integrated: the odometry is the recorded one, so the
controllers answer what the vehicle really did (open loop). ``auv_bag.ros.replay_node`` runs it.

* :func:`replay_ticks`: the ticks of a bag: one per distinct header stamp of the odometry topic
  (in stamp order), with the recorded bytes of that topic and of its ENU twin ``/odom`` when the
  bag has it at that stamp, the reference messages stamped ``t_k`` (a bag whose references come
  at other stamps or another rate gets the latest earlier reference re-stamped to ``t_k``:
  :func:`restamp`), and the commands required at ``t_k``: a fin whose commands the bag recorded
  is required at the stamps it has a command for; a fin without recorded commands at every tick.
* :class:`ReplayWriter`: the new bag (:class:`~auv_bag.writer.BagWriter`): every message of the
  source bag whose type is installed, with its log time, bytes and recorded QoS, and beside them
  the replayed commands under :data:`REPLAY_PREFIX` (``/replay/fins/rudder_cmd``), logged at the
  log time of the tick they answer. The source's ``auv_bag/expected`` record is copied (the
  scorer checks the odometry against it) and :data:`REPLAY_METADATA` says what was replayed.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from auv_bag.errors import BagError
from auv_bag.player import recorded_qos
from auv_bag.schema import find_interface_file, normalize_type
from auv_bag.writer import BagWriter
from auv_contract.cdr import decode_time
from auv_contract.errors import ConfigError
from auv_contract.interface import RELIABLE
from auv_contract.paramspec import check_ranges, param

if TYPE_CHECKING:
    from auv_bag.reader import BagReader

__all__ = [
    "COMMAND_TOPICS",
    "EXPECTED_RECORD",
    "REPLAY_METADATA",
    "REPLAY_PREFIX",
    "ReplayConfig",
    "ReplayTick",
    "ReplayWriter",
    "replay_ticks",
    "restamp",
]

REPLAY_PREFIX = "/replay"
"""Namespace of the replayed commands in the new bag (``/replay/fins/rudder_cmd``)."""
REPLAY_METADATA = "auv_bag/replay"
"""MCAP metadata record of a replay bag: source, ticks, and ``pair.<fin>`` = ``replayed
recorded`` topic names (read by ``auv_score.replay``)."""
EXPECTED_RECORD = "auv_bag/expected"
"""The recorder's record of what the bag should hold (copied into the replay bag)."""
COMMAND_TOPICS = {"rudder": "/fins/rudder_cmd", "stern": "/fins/stern_cmd"}
"""Recorded command topic of each fin (the contract's names, resolved at the root)."""
ODOM_ENU = "/odom"
JOINT_STATE = "sensor_msgs/msg/JointState"
ODOMETRY = "nav_msgs/msg/Odometry"
_STAMP = {0: struct.Struct(">iI"), 1: struct.Struct("<iI")}


@dataclass(frozen=True, kw_only=True)
class ReplayConfig:
    """Parameters of the replay node (``auv_bag.ros.replay_node``).

    Raises:
        ConfigError: An empty ``bag`` or ``output``, no fin to wait for, a value out of range.
    """

    bag: str = param("", "The bag to replay (required): .mcap, .db3 or bag directory",
                     read_only=True)  # fmt: skip
    output: str = param("", "The new bag (required, a .mcap file)", read_only=True)
    overwrite: bool = param(False, "Replace an existing output bag", read_only=True)
    odom_topic: str = param(
        "/odom_ned", "Odometry topic of the bag that makes the ticks (one per stamp)",
        read_only=True,
    )  # fmt: skip
    reference_topic: str = param(
        "/guidance/reference",
        "Reference topic of the bag (JointState depth, yaw); '' or absent: none published",
        read_only=True,
    )
    wait_rudder: bool = param(True, "Wait for a rudder command at each required tick",
                              read_only=True)  # fmt: skip
    wait_stern: bool = param(True, "Wait for a stern-plane command at each required tick",
                             read_only=True)  # fmt: skip
    min_subscribers: int = param(
        2, "Odometry and reference subscriptions to wait for before tick 0", lo=0, hi=100,
        read_only=True,
    )  # fmt: skip
    resend_after: float = param(
        0.5, "Publish a tick again when it is unanswered this long (wall)", unit="s", lo=0.01,
        hi=60.0,
    )  # fmt: skip
    command_timeout: float = param(
        10.0, "A required command missing this long (wall) ends the replay as a fault", unit="s",
        lo=0.1, hi=3600.0,
    )  # fmt: skip
    discovery_timeout: float = param(
        30.0, "Longest wait for the controllers at the start (wall)", unit="s", lo=0.1,
        hi=3600.0,
    )  # fmt: skip

    def __post_init__(self) -> None:
        check_ranges(self)
        for name in ("bag", "output"):
            if not getattr(self, name).strip():
                raise ConfigError(f"{name} = '': a path is required (-p {name}:=PATH)")
        if not (self.wait_rudder or self.wait_stern):
            raise ConfigError("wait_rudder and wait_stern are both false: nothing to replay")

    @property
    def fins(self) -> tuple[str, ...]:
        """The fins whose commands are waited for and recorded."""
        return tuple(f for f in COMMAND_TOPICS if getattr(self, f"wait_{f}"))


@dataclass(frozen=True)
class ReplayTick:
    """One tick of a replay."""

    stamp_ns: int
    """Header stamp of the tick [ns]."""
    log_time_ns: int
    """Log time of the tick's odometry in the source bag [ns] (the replayed commands' too)."""
    odometry: tuple[tuple[str, bytes], ...]
    """``(bag topic, recorded bytes)`` in publish order (ENU twin first, then the tick's
    odometry topic: a controller on it answers last)."""
    references: tuple[bytes, ...]
    """Reference messages stamped ``stamp_ns`` (recorded, or re-stamped: see ``restamped``)."""
    required: frozenset[str]
    """Fins that must answer this tick (``rudder``, ``stern``)."""
    restamped: bool = False
    """The reference is an earlier one re-stamped to this tick."""


def restamp(data: bytes, t_ns: int) -> bytes:
    """``data`` (plain CDR of a message that starts with a ``std_msgs/Header``) with its stamp
    set to ``t_ns`` [ns]."""
    sec, nanosec = divmod(t_ns, 1_000_000_000)
    return data[:4] + _STAMP[data[1] & 1].pack(sec, nanosec) + data[12:]


def _stamped(reader: BagReader, topic: str) -> Iterator[tuple[int, int, bytes]]:
    """``(header stamp [ns], log time [ns], bytes)`` of a topic, in reading order."""
    for _, log_time, _, _, data in reader.payloads(topic):
        stamp = decode_time(data)
        if stamp is None:
            raise BagError(f"{reader.path}: a {topic} message at {log_time} ns has no stamp")
        yield stamp, log_time, bytes(data)


def _topic(reader: BagReader, name: str, msg_type: str, what: str) -> bool:
    """Whether the bag has messages on ``name``, of ``msg_type``.

    Raises:
        BagError: It has the topic with another type.
    """
    found = {t.name: t for t in reader.topics}.get(name)
    if found is None or not found.message_count:
        return False
    if normalize_type(found.msg_type) != msg_type:
        raise BagError(f"{reader.path}: {what} {name} is {found.msg_type}, expected {msg_type}")
    return True


def replay_ticks(
    reader: BagReader,
    *,
    odom_topic: str = "/odom_ned",
    reference_topic: str | None = "/guidance/reference",
    fins: Sequence[str] = tuple(COMMAND_TOPICS),
) -> list[ReplayTick]:
    """The ticks of a bag (see the module docstring).

    Raises:
        BagError: No messages on ``odom_topic`` (naming the bag's topics), a topic of the wrong
            type, a message without a stamp.
    """
    if not _topic(reader, odom_topic, ODOMETRY, "odometry topic"):
        names = sorted(t.name for t in reader.topics)
        raise BagError(f"{reader.path}: no {odom_topic} messages to replay; topics: {names}")
    ticks: dict[int, tuple[int, bytes]] = {}
    for stamp, log_time, data in _stamped(reader, odom_topic):
        ticks.setdefault(stamp, (log_time, data))
    twin: dict[int, bytes] = {}
    if odom_topic != ODOM_ENU and _topic(reader, ODOM_ENU, ODOMETRY, "odometry topic"):
        for stamp, _, data in _stamped(reader, ODOM_ENU):
            twin.setdefault(stamp, data)
    refs: dict[int, list[bytes]] = {}
    if reference_topic and _topic(reader, reference_topic, JOINT_STATE, "reference topic"):
        for stamp, _, data in _stamped(reader, reference_topic):
            same = refs.setdefault(stamp, [])
            if data not in same:
                same.append(data)
    recorded: dict[str, set[int] | None] = {}
    for fin in fins:
        topic = COMMAND_TOPICS[fin]
        has = _topic(reader, topic, JOINT_STATE, "command topic")
        recorded[fin] = {s for s, _, _ in _stamped(reader, topic)} if has else None
    ref_stamps = sorted(refs)
    out, held = [], 0
    for stamp in sorted(ticks):
        log_time, data = ticks[stamp]
        odometry = ((ODOM_ENU, twin[stamp]),) if stamp in twin else ()
        references, restamped = tuple(refs.get(stamp, ())), False
        if not references and ref_stamps:
            while held + 1 < len(ref_stamps) and ref_stamps[held + 1] <= stamp:
                held += 1
            references, restamped = (restamp(refs[ref_stamps[held]][0], stamp),), True
        required = frozenset(f for f, s in recorded.items() if s is None or stamp in s)
        out.append(
            ReplayTick(
                stamp, log_time, (*odometry, (odom_topic, data)), references, required, restamped
            )
        )
    return out


def _installed(msg_type: str) -> bool:
    try:
        return find_interface_file(normalize_type(msg_type)) is not None
    except BagError:
        return False


@dataclass
class ReplayWriter:
    """Writes the replay bag: the source's messages as recorded, the replayed commands beside.

    Args:
        reader: The source bag.
        output: The new ``.mcap`` file.
        fins: The fins replayed (their commands go to ``/replay/fins/<fin>_cmd``).
        overwrite: Replace an existing file.

    Raises:
        BagError: The output cannot be created (exists without ``overwrite``, a folder ...).
    """

    reader: BagReader
    output: Path
    fins: Sequence[str]
    overwrite: bool = False
    skipped: list[str] = field(default_factory=list)
    """Source topics not copied (type not installed here)."""
    counts: dict[str, int] = field(default_factory=dict)
    """Replayed commands written per fin."""

    def __post_init__(self) -> None:
        self.output = Path(self.output)
        if self.output.resolve() in {Path(f).resolve() for f in self.reader.files}:
            raise BagError(f"{self.output}: is the bag being replayed; give another output")
        self._writer = BagWriter(
            self.output, overwrite=self.overwrite, custom_data={"log_time": "source"}
        )
        copied = []
        for t in self.reader.topics:
            if not _installed(t.msg_type):
                self.skipped.append(t.name)
                continue
            self._writer.add_topic(t.name, t.msg_type, recorded_qos(t.offered_qos_profiles)[0])
            copied.append(t.name)
        self.topics = {fin: REPLAY_PREFIX + COMMAND_TOPICS[fin] for fin in self.fins}
        for name in self.topics.values():
            self._writer.add_topic(name, JOINT_STATE, RELIABLE)
        self.counts = dict.fromkeys(self.fins, 0)
        self._source = iter(self.reader.payloads(copied)) if copied else iter(())
        self._next: Any = next(self._source, None)

    def _copy_until(self, log_time_ns: int | None) -> None:
        """Copy source messages logged up to ``log_time_ns`` (``None``: all the rest)."""
        while self._next is not None and (log_time_ns is None or self._next[1] <= log_time_ns):
            topic, log_time, publish_time, _, data = self._next
            self._writer.write(topic, log_time, data, publish_time)
            self._next = next(self._source, None)

    def tick(self, tick: ReplayTick, commands: Mapping[str, bytes]) -> None:
        """Write a completed tick: the source up to its log time, then its commands."""
        self._copy_until(tick.log_time_ns)
        for fin, data in commands.items():
            self._writer.write(self.topics[fin], tick.log_time_ns, data)
            self.counts[fin] += 1

    def close(self, metadata: Mapping[str, str]) -> None:
        """Copy the rest of the source, add the records and finish the file (idempotent)."""
        if self._writer.closed:
            return
        try:
            self._copy_until(None)
            expected = self.reader.metadata_record(EXPECTED_RECORD)
            if expected is not None:
                self._writer.add_metadata(EXPECTED_RECORD, expected)
            pairs = {f"pair.{fin}": f"{t} {COMMAND_TOPICS[fin]}" for fin, t in self.topics.items()}
            self._writer.add_metadata(REPLAY_METADATA, {**metadata, **pairs})
        finally:
            self._writer.close()
