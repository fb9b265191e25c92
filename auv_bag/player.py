"""Bag playback, the pure part (no rclpy): which messages, in what order, at what wall time.

:func:`plan_playback` checks a bag against the options of :class:`PlayOptions` and says what will
be published: every topic of the bag (or those of ``topics``) under its own name or its remap, with
the recorded type and the QoS of its ``offered_qos_profiles`` (:func:`recorded_qos`). A topic whose
type is not installed here is listed in :attr:`PlayPlan.skipped` and left out, never a crash. Bad
input is a :class:`~auv_bag.errors.BagError` naming what to fix: a topic of ``topics`` the bag does
not have, a remap of a missing topic, two topics remapped onto one name or onto a topic that is
played under its own name, a rate that is not > 0, a start offset past the end, a ``/clock`` of
the bag that ``clock`` would publish a second time, and a recorded message layout that differs
from the installed type of the same name (the recorded bytes would not decode as that type).

:func:`play_events` yields one pass over the bag in log-time order: ``(bag time [ns], topic index,
bytes)``, the index into :attr:`PlayPlan.topics` or :data:`CLOCK_INDEX` for a generated ``/clock``
(``builtin_interfaces/Time`` bytes of the bag time; one per distinct log time with ``clock = 0``,
or every ``rate / clock`` s of bag time with ``clock > 0``, i.e. ``clock`` per wall second). Files
read in file order (a killed writer's) are sorted in a window of ``read_ahead`` messages.
:class:`ReadAhead` reads such a stream in a thread into a queue of ``read_ahead`` items (the
player's ``--read-ahead``), and :class:`Pacer` maps bag time onto the wall clock at ``rate``, with
pause and resume.
"""

from __future__ import annotations

import heapq
import math
import queue
import threading
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from auv_bag.errors import BagError
from auv_bag.schema import flat_fields, message_definition, normalize_type
from auv_contract.cdr import time_bytes
from auv_contract.interface import Qos
from auv_contract.yamlfile import YamlFileError, parse_yaml

if TYPE_CHECKING:
    from auv_bag.reader import BagReader

__all__ = [
    "CLOCK_INDEX",
    "CLOCK_TOPIC",
    "Pacer",
    "PlayEvent",
    "PlayOptions",
    "PlayPlan",
    "PlayTopic",
    "ReadAhead",
    "parse_remap",
    "plan_playback",
    "play_events",
    "recorded_qos",
]

CLOCK_TOPIC = "/clock"
CLOCK_INDEX = -1
"""Topic index of a generated ``/clock`` event in :func:`play_events`."""
DEFAULT_QOS = Qos()
"""QoS of a topic the bag stores no offered profile for: reliable, volatile, keep_last 10."""
KEEP_ALL_DEPTH = 1000
"""Queue depth [messages] that stands in for a recorded ``keep_all`` history."""
PlayEvent = tuple[int, int, Any]
"""``(bag time [ns], topic index or CLOCK_INDEX, CDR bytes)``."""

# rosbag2 metadata before version 9 stores the policies as the rmw enum values
_RELIABILITY: dict[Any, str] = {1: "reliable", 2: "best_effort"}
_RELIABILITY |= {v: v for v in _RELIABILITY.values()}
_DURABILITY: dict[Any, str] = {1: "transient_local", 2: "volatile"}
_DURABILITY |= {v: v for v in _DURABILITY.values()}
_KEEP_ALL = (2, "keep_all")


def _absolute(name: str) -> str:
    return name if name.startswith("/") else f"/{name}"


@dataclass(frozen=True)
class PlayOptions:
    """What to play and how (the options of ``auv-play``, named as ``ros2 bag play``'s).

    Raises:
        BagError: A rate that is not > 0 and finite, a negative start offset, a read-ahead below
            1, a clock rate below 0, or a remap not of the form ``old:=new``.
    """

    rate: float = 1.0
    """Playback speed: bag seconds per wall second [1]."""
    start_offset: float = 0.0
    """Start this far into the bag [s of bag time after its first message]."""
    topics: tuple[str, ...] = ()
    """Topics to play (bag names); empty: every topic."""
    remaps: tuple[tuple[str, str], ...] = ()
    """``(bag name, published name)`` pairs (:func:`parse_remap`)."""
    loop: bool = False
    """Play again from the start after the end, until stopped."""
    read_ahead: int = 1000
    """Messages read ahead of the publishing loop (queue size) [messages]."""
    clock: float | None = None
    """``/clock`` from the log times: ``None`` off, ``0`` one per distinct log time, ``> 0`` that
    many per wall second [Hz]."""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.rate) and self.rate > 0.0):
            raise BagError(f"rate = {self.rate!r}: expected a playback rate > 0 (1 = real time)")
        if not (math.isfinite(self.start_offset) and self.start_offset >= 0.0):
            raise BagError(f"start offset = {self.start_offset!r} s: expected >= 0")
        if self.read_ahead < 1:
            raise BagError(f"read-ahead = {self.read_ahead}: expected >= 1 message")
        if self.clock is not None and not (math.isfinite(self.clock) and self.clock >= 0.0):
            raise BagError(f"clock = {self.clock!r} Hz: expected >= 0 (0: every log time)")
        object.__setattr__(self, "topics", tuple(_absolute(t) for t in self.topics))
        object.__setattr__(
            self, "remaps", tuple((_absolute(a), _absolute(b)) for a, b in self.remaps)
        )


def parse_remap(text: str) -> tuple[str, str]:
    """``"old:=new"`` -> ``("/old", "/new")`` (names made absolute).

    Raises:
        BagError: Not two non-empty names around ``:=``.
    """
    old, sep, new = text.partition(":=")
    if not sep or not old.strip() or not new.strip() or ":=" in new:
        raise BagError(f"remap {text!r}: expected OLD:=NEW, e.g. /odom:=/vehicle/odom")
    return _absolute(old.strip()), _absolute(new.strip())


def recorded_qos(profiles: str) -> tuple[Qos, str]:
    """The publisher QoS to replay a topic with, from its ``offered_qos_profiles`` YAML.

    As ``ros2 bag play`` adapts them: reliability and durability of the recorded offers when they
    all agree, else reliable and volatile; the deepest keep_last depth (a keep_all history:
    :data:`KEEP_ALL_DEPTH`). Names (metadata version 9) and enum numbers (earlier versions) are
    both read.

    Returns:
        ``(qos, note)``: the note says where the QoS came from (``"recorded"``, ``"none
        recorded: default"``, or why the default replaced a policy).
    """
    if not profiles.strip():
        return DEFAULT_QOS, "none recorded: default"
    try:
        items = parse_yaml(profiles, where="offered_qos_profiles")
    except YamlFileError:
        return DEFAULT_QOS, "unreadable offered_qos_profiles: default"
    items = [p for p in items if isinstance(p, dict)] if isinstance(items, list) else []
    if not items:
        return DEFAULT_QOS, "none recorded: default"
    notes = []
    found = {}
    for key, table, default in (
        ("reliability", _RELIABILITY, DEFAULT_QOS.reliability),
        ("durability", _DURABILITY, DEFAULT_QOS.durability),
    ):
        values = {table.get(p.get(key)) for p in items}
        if len(values) == 1 and None not in values:
            found[key] = values.pop()
        else:
            found[key] = default
            notes.append(f"{key} of the offers differs or is unknown: {default}")
    depths = [
        KEEP_ALL_DEPTH if p.get("history") in _KEEP_ALL else p.get("depth")
        for p in items
        if isinstance(p.get("depth"), int) or p.get("history") in _KEEP_ALL
    ]
    depth = max([d for d in depths if d > 0], default=DEFAULT_QOS.depth)
    return Qos(found["reliability"], found["durability"], depth), "; ".join(notes) or "recorded"


@dataclass(frozen=True)
class PlayTopic:
    """One topic to publish."""

    name: str
    """Name in the bag."""
    out: str
    """Name it is published under (after the remaps)."""
    msg_type: str
    qos: Qos
    qos_note: str
    """Where the QoS came from (:func:`recorded_qos`)."""
    message_count: int
    """Messages of the topic in the whole bag [1]."""


@dataclass(frozen=True)
class PlayPlan:
    """What :func:`play_events` plays."""

    bag: Path
    topics: tuple[PlayTopic, ...]
    skipped: tuple[tuple[str, str, str], ...]
    """``(topic, type, reason)`` of topics left out (type not installed)."""
    start_ns: int
    """First log time played [ns]."""
    end_ns: int
    """Last log time of the bag [ns]."""
    options: PlayOptions

    @property
    def duration_ns(self) -> int:
        """Bag time of one pass [ns]."""
        return self.end_ns - self.start_ns

    @property
    def wall_duration(self) -> float:
        """Wall time of one pass at the rate [s]."""
        return self.duration_ns * 1e-9 / self.options.rate


def _layout_differs(reader: BagReader, topic: str, msg_type: str) -> bool:
    """Whether the bag's schema of ``topic`` lays out its bytes unlike the installed type."""
    text = reader.definition(topic)
    if not text:
        return False  # no schema text: the type name is all there is
    try:
        installed = flat_fields(message_definition(msg_type), msg_type)
    except BagError:  # no .msg file (a Python-only install): nothing to compare with
        return False
    return flat_fields(text, msg_type) != installed


def plan_playback(
    reader: BagReader, options: PlayOptions, *, installed: Callable[[str], bool]
) -> PlayPlan:
    """Check the bag and the options and say what will be played (see the module docstring).

    Args:
        reader: The open bag.
        options: The playback options.
        installed: Whether a message type (``pkg/msg/Type``) can be published here.

    Raises:
        BagError: Bad input (see the module docstring).
    """
    path = reader.path
    infos = {t.name: t for t in reader.topics}
    if missing := [t for t in options.topics if t not in infos]:
        raise BagError(
            f"{path}: no topic {', '.join(map(repr, missing))} in the bag; topics: {sorted(infos)}"
        )
    remaps = dict(options.remaps)
    if len(remaps) != len(options.remaps):
        raise BagError(f"{path}: a topic is remapped twice: {list(options.remaps)}")
    if missing := [t for t in remaps if t not in infos]:
        raise BagError(f"{path}: cannot remap {', '.join(map(repr, missing))}: not in the bag")
    chosen = [infos[t] for t in (options.topics or infos)]
    skipped, topics = [], []
    for info in chosen:
        try:
            msg_type = normalize_type(info.msg_type)
        except BagError:
            msg_type = info.msg_type
        if info.serialization_format != "cdr" or not installed(msg_type):
            why = "not installed" if info.serialization_format == "cdr" else "not cdr"
            skipped.append((info.name, info.msg_type, why))
            continue
        if _layout_differs(reader, info.name, msg_type):
            raise BagError(
                f"{path}: {info.name} is {msg_type} with a field layout that differs from the "
                f"installed {msg_type} (another version of the type?): its bytes would not "
                f"decode; leave it out with --topics"
            )
        qos, note = recorded_qos(info.offered_qos_profiles)
        out = remaps.get(info.name, info.name)
        topics.append(PlayTopic(info.name, out, msg_type, qos, note, info.message_count))
    outs: dict[str, list[str]] = {}
    for t in topics:
        outs.setdefault(t.out, []).append(t.name)
    if clash := {out: names for out, names in outs.items() if len(names) > 1}:
        out, names = next(iter(clash.items()))
        raise BagError(
            f"{path}: remaps collide: {' and '.join(names)} would both be published on {out}"
        )
    if options.clock is not None and CLOCK_TOPIC in outs:
        raise BagError(
            f"{path}: the bag has {outs[CLOCK_TOPIC][0]} played on {CLOCK_TOPIC}; --clock would "
            f"publish a second one (leave out --clock, or remap or leave out that topic)"
        )
    if not topics:
        names = ", ".join(f"{n} ({t}: {why})" for n, t, why in skipped)
        raise BagError(f"{path}: nothing to play: {names}")
    start = reader.start_time_ns + round(options.start_offset * 1e9)
    if start > reader.end_time_ns:
        span = reader.duration_ns * 1e-9
        raise BagError(
            f"{path}: start offset {options.start_offset} s is past the bag's end ({span:.3f} s)"
        )
    return PlayPlan(path, tuple(topics), tuple(skipped), start, reader.end_time_ns, options)


def _sorted_window(items: Iterable[PlayEvent], size: int) -> Iterator[PlayEvent]:
    """``items`` in time order, sorted within a window of ``size`` (stable on equal times)."""
    heap: list[tuple[int, int, PlayEvent]] = []
    for n, item in enumerate(items):
        heapq.heappush(heap, (item[0], n, item))
        if len(heap) > size:
            yield heapq.heappop(heap)[2]
    while heap:
        yield heapq.heappop(heap)[2]


def _messages(reader: BagReader, plan: PlayPlan) -> Iterator[PlayEvent]:
    index = {t.name: k for k, t in enumerate(plan.topics)}
    start = plan.start_ns
    for topic, log_time, _, _, data in reader.payloads(list(index)):
        if log_time >= start:
            yield log_time, index[topic], data


def play_events(reader: BagReader, plan: PlayPlan) -> Iterator[PlayEvent]:
    """One pass over the bag from ``plan.start_ns``, in log-time order, with the generated
    ``/clock`` events (a clock event comes before the messages of its time)."""
    stream = _messages(reader, plan)
    if reader.truncated:  # forward-scanned files come in file order
        stream = _sorted_window(stream, plan.options.read_ahead)
    clock = plan.options.clock
    if clock is None:
        yield from stream
        return
    if clock == 0:
        last = None
        for event in stream:
            if event[0] != last:
                last = event[0]
                yield last, CLOCK_INDEX, time_bytes(last)
            yield event
        return
    step = plan.options.rate / clock * 1e9  # bag ns between two clock messages
    k, tick = 0, plan.start_ns
    for event in stream:
        while tick <= event[0]:
            yield tick, CLOCK_INDEX, time_bytes(tick)
            k += 1
            tick = plan.start_ns + round(k * step)
        yield event
    if tick <= plan.end_ns:
        yield tick, CLOCK_INDEX, time_bytes(tick)


class ReadAhead:
    """Iterate ``items`` read by a thread into a queue of ``size`` (the reading never waits for
    the consumer's pacing, and a slow chunk does not delay a due message while the queue holds).

    ``memoryview`` payloads become ``bytes`` in the thread. :meth:`close` stops the thread; an
    error in the reader is raised in the consumer.
    """

    _END = object()

    def __init__(self, items: Iterable[PlayEvent], size: int) -> None:
        self._queue: queue.Queue[Any] = queue.Queue(maxsize=size)
        self._stop = threading.Event()
        self._thread = threading.Thread(
            target=self._fill, args=(iter(items),), name="bag-read-ahead", daemon=True
        )
        self._thread.start()

    def _put(self, item: Any) -> bool:
        while not self._stop.is_set():
            try:
                self._queue.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def _fill(self, items: Iterator[PlayEvent]) -> None:
        try:
            for t, index, data in items:
                if not self._put((t, index, bytes(data))):
                    return
        except BaseException as err:  # handed to the consumer, raised there
            self._put(err)
            return
        self._put(self._END)

    def __iter__(self) -> Iterator[PlayEvent]:
        while True:
            item = self._queue.get()
            if item is self._END:
                return
            if isinstance(item, BaseException):
                raise item
            yield item

    def close(self) -> None:
        """Stop the reading thread (idempotent)."""
        self._stop.set()
        self._thread.join(timeout=1.0)


class Pacer:
    """Bag time -> wall time [s, ``time.monotonic``] at ``rate``, with pause and resume.

    Args:
        rate: Bag seconds per wall second.
        start_ns: Bag time [ns] that is due at ``now``.
        now: Wall time [s] of the start.
    """

    def __init__(self, rate: float, start_ns: int, now: float) -> None:
        self.rate = rate
        self._start_ns, self._wall0 = start_ns, now
        self.paused_at: float | None = None

    @property
    def paused(self) -> bool:
        return self.paused_at is not None

    def due(self, t_ns: int) -> float:
        """Wall time [s] at which a message of bag time ``t_ns`` goes out (while running)."""
        return self._wall0 + (t_ns - self._start_ns) * 1e-9 / self.rate

    def bag_time(self, now: float) -> int:
        """Bag time [ns] the playback has reached at wall time ``now`` (held while paused)."""
        at = self.paused_at if self.paused_at is not None else now
        return self._start_ns + round((at - self._wall0) * self.rate * 1e9)

    def pause(self, now: float) -> bool:
        """Pause at ``now``; ``False`` if already paused."""
        if self.paused_at is not None:
            return False
        self.paused_at = now
        return True

    def resume(self, now: float) -> bool:
        """Resume at ``now``: what was due ``x`` s after the pause is due ``x`` s after ``now``;
        ``False`` if not paused."""
        if self.paused_at is None:
            return False
        self._wall0 += now - self.paused_at
        self.paused_at = None
        return True

    def restart(self, start_ns: int, now: float) -> None:
        """Start again (a loop's next pass): ``start_ns`` is due at ``now`` (a paused pacer
        stays paused there)."""
        self._start_ns, self._wall0 = start_ns, now
        if self.paused_at is not None:
            self.paused_at = now

    def moved_to(self, t_ns: int, now: float) -> None:
        """Let bag time ``t_ns`` be due at ``now`` (after a message played while paused)."""
        self._wall0 = now - (t_ns - self._start_ns) * 1e-9 / self.rate
        if self.paused_at is not None:
            self.paused_at = now
