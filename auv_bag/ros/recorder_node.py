"""The bag recorder node: the graph's topics, raw CDR, into one rosbag2-compatible MCAP bag.

Run it with ``python -m auv_bag.ros.recorder_node --ros-args -p output:=run.mcap`` or compose
:class:`RecorderNode` with the other nodes in one process (``context=``, ``cli_args=`` ...).

* **Subscriptions**: one per recorded topic, ``raw=True`` (bytes, never deserialized), with the
  reliability and durability of :data:`auv_contract.interface.TOPICS`. The reader queue is at
  least ``READER_DEPTH`` deep (a recorder in its own process that falls behind the lockstep graph
  must not drop samples from a depth-1 queue); the bag stores the publishers' QoS from the
  interface, unchanged. Bag topic names are the resolved names (``/odom``, ``/remus/odom``).
  In a composed graph the subscriptions are inlets of its bus (:mod:`auv_contract.ros.bus`):
  each message is recorded inside its publisher's ``publish`` call, in publish order, and DDS is
  subscribed only for publishers outside the bus.
* **Any topic**: contract topics are subscribed at once with their QoS; any other topic (any
  installed type) once a publisher appears, with the type and a QoS compatible with its
  publishers (best effort if any publisher is, transient local if all are).
* **Log time = sim time** [ns], following the simulator's ticks. The clock topics are the
  one-message-per-tick topics (``/clock``, ``odom``, ``odom_ned``, the truth twins) and
  ``sim/status`` (its ``t``); the simulator's status also gives its ``tick_period`` and
  ``end_time``. The clock moves forward one tick at a time and never past the run's end: a
  clock-topic stamp is *in line* when it is the current tick or the next (at most 1.5 tick periods
  ahead, on the tick grid once the simulator's period is known, not after ``end_time``) or less
  than ``stamp_tolerance`` behind; it is then its message's log time and may advance the clock.
  A stamp out of line (one ``/odom`` stamped 1e6 s, a stamp off the grid) is counted
  (:attr:`RecorderNode.out_of_line`), logged at the clock and never adopted, so one message
  cannot move the clock, stretch the bag or empty its expected span. One exception keeps a
  recorder that lost ticks at the publishers (no ``wait_recorder``) on the run: when the same
  topic delivers the tick right after an out-of-line forward stamp, the stream has really moved
  there and the clock follows (:attr:`RecorderNode.resyncs`). Before the first tick the clock is
  0 once a clock topic has a publisher, and without a simulator the node's own clock. Another
  message is logged at its stamp (types that start with a ``std_msgs/Header`` or a
  ``builtin_interfaces/Time``) when that is within ``stamp_tolerance`` of the clock, else at the
  clock (counted: wall-clock or far-future stamps can neither stretch the bag nor stop its
  flushing). ``publish_time = log_time`` (deterministic bags). At the start the bag gets an MCAP
  metadata record ``auv_bag/recorder`` (written at once, so a killed recorder's file has it): a
  reader then knows that a one-per-tick message logged at another time than its stamp was out of
  line (``auv_score.bagdata`` leaves such odometry out of the run).
* **Lockstep acknowledgement**: the recorder publishes ``recorder/ack``
  (``builtin_interfaces/msg/Time``, ``ack``, default on): the latest tick whose messages are all
  written: both odometry topics, ``/clock``, the truth topics (sensor options on) and the fin state
  of the interval before it (each of those recorded and seen once). A re-sent tick is acknowledged
  again, in case the first ack went out before the simulator's subscription matched; a simulator
  waiting for the ack re-sends the whole tick (``/clock`` and fin state too), so a best-effort
  ``/clock`` sample lost while the recorder was stopped comes again. On a composed graph's bus
  messages arrive in publish order and only odometry (a tick's last message) triggers the
  acknowledgement. A simulator with ``wait_recorder`` publishes tick k+1 only after the ack of tick
  k, so a stalled recorder (a scheduling stall, SIGSTOP) stalls the run and loses nothing. Without
  it ticks are lost at the publishers, not here: a reliable ``keep_last(10)`` writer overwrites what
  a stopped reader has not acknowledged, however deep this node's queue (``READER_DEPTH``) is.
* **What the bag should hold**: on finishing, an MCAP metadata record ``auv_bag/expected``
  (:meth:`RecorderNode.expected`: tick period, the run's span from ``sim/status`` (to the final
  status of a finished or faulted run, else to the simulator's ``end_time``) or the odometry
  stamps, ticks per one-message-per-tick topic, the out-of-line counts); fewer ticks written is
  logged as an ``incomplete bag``. The scorer compares the odometry with it
  (``auv_score.bagdata``).
* **How the run ended**: on finishing, an MCAP metadata record ``auv_bag/verdict``
  (:meth:`RecorderNode.verdict`, :mod:`auv_contract.verdict`): ``finished`` or ``fault`` (the
  simulator's final status, with its message and time) or ``stopped`` (the bag was finished
  before the simulator reported an end: SIGINT/SIGTERM, a write error, the run still going).
* **What the run flew**: ``run_metadata`` (a JSON object of strings, e.g. the off-nominal
  scenario ``auv-tuner run --scenario`` gives it) becomes the ``auv_bag/run`` metadata record.
* **Crash safety**: the writer flushes every ``flush_period`` of sim time; :meth:`close` (also run
  by ``run_nodes`` after SIGINT/SIGTERM, when the context is already gone) finishes the file with
  what it has. ``auv_bag.repair`` turns a killed recorder's file into a finished one.
* **Drain**: when ``sim/status`` reports ``finished`` at ``t = T``, the recorder keeps spinning
  until ``odom`` and ``odom_ned`` stamped ``T`` are in and no message has come for
  ``drain_quiet`` (the answers to the final tick), or ``drain_timeout`` passes; then it finishes
  the bag and sets ``done`` (with ``stop_on_finish``). After a ``fault`` only the quiet period
  is waited for (the faulted tick's odometry went out long before).
"""

from __future__ import annotations

import dataclasses
import math
import struct
import sys
import time
from collections import deque
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

import rclpy.logging
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
from rclpy.serialization import deserialize_message

from auv_bag.errors import BagError
from auv_bag.recorder_config import (
    ALL_TOPICS,
    RUN_METADATA,
    TOPICS_DOC,
    RecorderConfig,
    contract_kind,
    parse_run_metadata,
    parse_topics,
    select_topics,
)
from auv_bag.writer import BagWriter
from auv_contract import verdict as verdict_module
from auv_contract.cdr import decode_time, time_bytes
from auv_contract.errors import ConfigError
from auv_contract.interface import (
    CLOCK,
    FIN_STATE,
    ODOM,
    ODOM_NED,
    ODOM_NED_TRUTH,
    ODOM_TRUTH,
    RECORDER_ACK,
    SIM_STATUS,
    Qos,
    Topic,
)
from auv_contract.nodecli import NodeUsage, param_group, render_usage
from auv_contract.paramspec import ParamInfo
from auv_contract.ros.bus import Inlet, Outlet
from auv_contract.ros.declare import ConfigParameters, warn_undeclared_overrides
from auv_contract.ros.qos import msg_class, qos_profile
from auv_contract.ros.spin import run_command_line
from auv_contract.verdict import Verdict

if TYPE_CHECKING:
    from collections.abc import Sequence

__all__ = [
    "EXPECTED_METADATA",
    "READER_DEPTH",
    "RECORDER_METADATA",
    "VERDICT_METADATA",
    "RecorderNode",
    "cdr_stamp_ns",
    "main",
    "stamp_offset",
    "starts_with_stamp",
]

EXPECTED_METADATA = "auv_bag/expected"
"""Name of the MCAP metadata record that says what the bag should hold (see :meth:`expected`)."""
READER_DEPTH = 1000
"""Minimum subscription queue depth [messages] (local buffer only; QoS compatibility unchanged)."""
_END_STATES = ("finished", "fault")
_RECENT = 4  # messages per topic remembered for skip_repeats
_DRAIN_POLL = 0.02  # wall [s]
READY_TIMEOUT = (
    5.0  # wall [s]: longest wait for the other topics' publishers (see _subscribe_odometry)
)
_ODOMETRY = (ODOM.name, ODOM_NED.name)
_TRUTH = (ODOM_TRUTH, ODOM_NED_TRUTH)
"""The true state when the simulator's sensor options are on (a tick's message like /clock)."""
_ACKED = (ODOM, ODOM_NED, CLOCK, FIN_STATE, *_TRUTH)
"""Topics whose messages can complete a tick for ``recorder/ack``."""
_CLOCK_TOPICS = (CLOCK, ODOM, ODOM_NED, *_TRUTH, SIM_STATUS)
"""Topics whose stamps are the simulator's clock (one message per tick, and its status)."""
RECORDER_METADATA = "auv_bag/recorder"
"""Name of the MCAP metadata record written when the bag is opened: who recorded it and how its
log times relate to the stamps (so that a killed recorder's file says it too)."""
VERDICT_METADATA = verdict_module.VERDICT_METADATA
"""Name of the MCAP metadata record that says how the run ended (:meth:`RecorderNode.verdict`)."""
_DISCOVERY_POLL = 0.05  # wall [s]: how often topics without a publisher yet are looked up
_STAMP_FIRST = ("std_msgs/Header", "builtin_interfaces/Time")
_STAMP_LE = struct.Struct("<iI")
_LE_HEAD = b"\x00\x01\x00\x00"  # plain CDR, little endian


cdr_stamp_ns = decode_time
"""The leading ``Time`` of a raw message [ns] or ``None`` (:func:`auv_contract.cdr.decode_time`)."""


def starts_with_stamp(msg_type: str) -> bool:
    """Whether messages of ``msg_type`` start with a ``std_msgs/Header`` or a ``Time``."""
    fields = msg_class(msg_type).get_fields_and_field_types()
    return next(iter(fields.values()), "") in _STAMP_FIRST


def stamp_offset(msg_type: str) -> int | None:
    """Where the stamp that dates a ``msg_type`` message is, as a CDR payload offset: 0 for a
    type that starts with a ``Header`` or ``Time``; 4 for one that starts with a sequence of
    such messages (``tf2_msgs/TFMessage``: the first transform's stamp, after the sequence
    length); ``None`` for any other type."""
    if starts_with_stamp(msg_type):
        return 0
    fields = msg_class(msg_type).get_fields_and_field_types()
    first = next(iter(fields.values()), "")
    if first.startswith("sequence<") and "/" in first:
        package, name = first[len("sequence<") :].split(",")[0].rstrip(">").split("/")
        if starts_with_stamp(f"{package}/msg/{name}"):
            return 4
    return None


def _offered_qos(infos: Sequence[Any]) -> Qos:
    """A subscription QoS that matches every publisher in ``infos`` (as ``ros2 bag record``)."""
    profiles = [i.qos_profile for i in infos]
    best_effort = any(p.reliability == ReliabilityPolicy.BEST_EFFORT for p in profiles)
    latched = all(p.durability == DurabilityPolicy.TRANSIENT_LOCAL for p in profiles)
    return Qos(
        reliability="best_effort" if best_effort else "reliable",
        durability="transient_local" if latched else "volatile",
        depth=max(max(p.depth for p in profiles), 1),
    )


@dataclass(frozen=True)
class _Report:
    """What the recorder reads from one ``sim/status`` message."""

    state: str
    t_ns: int | None  # the status's sim time [ns]
    tick: int  # its tick index (-1: none)
    tick_ns: int  # the simulator's tick period [ns] (0: not given)
    end_ns: int  # the run's end time [ns] (0: none, or not given)
    message: str


def _ns(value: str | None) -> int | None:
    """A non-negative number of seconds (text) as integer ns, else ``None``."""
    try:
        x = float(value) if value is not None else math.nan
    except ValueError:
        return None
    return round(x * 1e9) if math.isfinite(x) and 0.0 <= x <= 1e9 else None


def _status_report(data: bytes) -> _Report:
    """The report of a raw ``sim/status`` ``DiagnosticStatus`` (empty state if malformed)."""
    try:
        msg = deserialize_message(data, msg_class(SIM_STATUS))
    except Exception:  # malformed bytes: recorded as they are, but not a status
        return _Report("", None, -1, 0, 0, "")
    values = {kv.key: kv.value for kv in msg.values}
    try:
        tick = int(values.get("tick", "-1"))
    except ValueError:
        tick = -1
    return _Report(
        values.get("state", ""),
        _ns(values.get("t")),
        tick,
        _ns(values.get("tick_period")) or 0,
        _ns(values.get("end_time")) or 0,
        str(msg.message),
    )


@dataclass
class _Channel:
    """One subscription: what to record it as and what has been seen on it."""

    topic: Topic
    name: str  # resolved topic name, as stored in the bag
    stamped: bool
    record: bool = True
    clock: bool = False  # its stamps are the simulator's clock
    stamp_at: int = 4  # byte offset of the stamp (after the 4-byte encapsulation header)
    retimed: int = 0  # messages logged at the clock instead of their stamp
    out_of_line: int = 0  # clock topic: stamps out of line with the ticks (logged at the clock)
    first_out_ns: int = -1  # the first of those stamps [ns]
    jump: int = -1  # clock topic: the last out-of-line forward stamp (a lost-ticks resync)
    last_ns: int = -1  # latest sim stamp seen [ns]
    first_ns: int = -1  # earliest sim stamp seen [ns]
    min_step: int = 0  # smallest positive step between successive stamps [ns]
    recent: deque[tuple[int, bytes]] = field(default_factory=lambda: deque(maxlen=_RECENT))
    sub: Any = None
    # What the topic is, looked up once (the per-message path compares no Topic dataclasses):
    status: bool = False  # sim/status
    odometry: bool = False  # odom or odom_ned
    acked: bool = False  # can complete a tick for recorder/ack


class RecorderNode(Node):
    """Records the graph's topics into one bag (see the module docstring for times and drain).

    Attributes:
        done: True once the bag was finished after the end of the run (``stop_on_finish``).
        exit_code: 0, or 1 after a write error.
    """

    def __init__(self, **node_kwargs: Any) -> None:
        super().__init__("recorder", **node_kwargs)
        self._params = ConfigParameters(self, RecorderConfig)
        topics = self._declare_topics()
        warn_undeclared_overrides(self)
        self._cfg = dataclasses.replace(self._params.current, topics=topics)
        self._tolerance_ns = self._cfg.stamp_tolerance * 1e9
        self.done, self.exit_code = False, 0
        self.repeats = 0
        self.final_time_ns: int | None = None
        self._final_state, self._final_wall = "", 0.0
        self._last_msg_wall = time.monotonic()
        self._drain_timer: Any = None
        self._sim_clock_ns: int | None = None
        self._status_ns, self._tick_ns = -1, 0  # latest sim/status time; tick period from it
        self._grid_ns = 0  # the simulator's own tick period (its status): stamps on its grid
        self._end_ns = 0  # the run's end time from the simulator's status [ns]; 0: none
        self._step_ns = self._tolerance_ns  # largest in-line forward step of the clock [ns]
        self._final_message = ""
        self.resyncs = 0  # the clock followed a stream that continued after lost ticks
        self._acked = -1  # latest tick stamp acknowledged on recorder/ack [ns]
        self._ack_inputs: tuple[list[_Channel], ...] | None = None
        self._ack_pub = Outlet(self, RECORDER_ACK) if self._cfg.ack else None
        self._writer = self._open_bag()
        try:
            selected, foreign = select_topics(self._cfg.topics)
            selected = self._installed(selected)
            self._foreign = list(foreign)
            odometry = {t.name for t in selected if contract_kind(t).name in _ODOMETRY}
            self._channels = [self._subscribe(t) for t in selected if t.name not in odometry]
            self._deferred = [(t, True) for t in selected if t.name in odometry]
            if self._cfg.ack and not self._deferred:  # acks need an odometry subscription
                self._deferred.append((ODOM_NED, False))
            if self._cfg.stop_on_finish and SIM_STATUS.name not in self._cfg.topics:
                self._channels.append(self._subscribe(SIM_STATUS, record=False))
        except BaseException:
            self._writer.close()
            raise
        # The simulator starts ticking once its odometry has enough matched subscribers. The
        # odometry subscriptions are made last, once every other subscription has matched a
        # publisher (or after READY_TIMEOUT), so that no topic misses the first ticks.
        self._ready_since = time.monotonic()
        self._ready_timer = self.create_timer(
            _DRAIN_POLL, self._subscribe_odometry, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._foreign_timer = (
            self.create_timer(_DISCOVERY_POLL, self._subscribe_foreign, clock=steady)
            if self._foreign
            else None
        )
        cfg = self._cfg
        self.get_logger().info(
            f"recording {len(cfg.topics)} topic(s) to {self._writer.path} ({cfg.compression}, "
            f"flush every {cfg.flush_period} s sim time, stop_on_finish={cfg.stop_on_finish})"
        )

    # -- set-up ---------------------------------------------------------------------------------
    def _declare_topics(self) -> tuple[str, ...]:
        desc = ParameterDescriptor(description=TOPICS_DOC, read_only=True, dynamic_typing=True)
        value = self.declare_parameter("topics", list(ALL_TOPICS), desc).value
        try:
            return parse_topics(value if value is not None else [])
        except ConfigError as err:
            raise ConfigError(f"{self.get_name()}: {err}") from err

    def _open_bag(self) -> BagWriter:
        cfg = self._cfg
        recorder = self.get_fully_qualified_name()
        try:
            writer = BagWriter(
                cfg.output,
                compression=cfg.compression,  # one of the choices
                flush_every_ns=cfg.flush_every_ns,
                layout=cfg.layout,
                overwrite=cfg.overwrite,
                custom_data={"log_time": "sim", "recorder": recorder},
            )
            writer.write_metadata_now(
                RECORDER_METADATA,
                {
                    "recorder": recorder,
                    "log_time": "sim ticks: a one-per-tick message whose log time is not its "
                    "stamp was out of line with the ticks",
                    "clock_topics": ",".join(t.name for t in _CLOCK_TOPICS),
                },
            )
        except BagError as err:
            raise ConfigError(f"{self.get_name()}: output = {cfg.output!r}: {err}") from err
        return writer

    def _subscribe(self, topic: Topic, *, record: bool = True) -> _Channel:
        profile = qos_profile(topic)
        profile.depth = max(profile.depth, READER_DEPTH)
        kind = contract_kind(topic)  # a vehicle's topic under its namespace is of its kind
        clock = kind in _CLOCK_TOPICS
        offset = stamp_offset(topic.msg_type)
        ch = _Channel(kind, "", offset is not None, record, clock=clock)
        ch.stamp_at = 4 + (offset or 0)
        ch.status, ch.odometry = kind is SIM_STATUS, kind in (ODOM, ODOM_NED)
        ch.acked = kind in _ACKED
        self._ack_inputs = None  # the channels _acked_tick reads, found again
        # On a composed graph's bus: called inside each publisher's publish (publish order).
        sub = Inlet(self, topic, partial(self._on_message, ch), qos=profile, immediate=True)
        ch.name, ch.sub = sub.topic_name, sub
        if sub.bus is not None:  # on a bus messages come in publish order: a tick's odometry is
            ch.acked = ch.odometry  # its last message, so only odometry can complete a tick
        if record:
            self._writer.add_topic(ch.name, topic.msg_type, topic.qos)
        return ch

    def _subscribe_odometry(self) -> None:
        waiting = [
            ch.name
            for ch in self._channels
            if ch.sub.get_publisher_count() == 0 or not ch.sub.receiving()
        ] + self._declared_unsubscribed()
        if waiting and time.monotonic() - self._ready_since < READY_TIMEOUT:
            return
        self._ready_timer.cancel()
        if waiting:
            names = ", ".join(waiting)
            self.get_logger().warning(f"no publisher yet on {names}; recording odometry anyway")
        self._channels += [self._subscribe(t, record=r) for t, r in self._deferred]
        self._deferred = []

    def _declared_unsubscribed(self) -> list[str]:
        """Topics of the ``topics`` list outside the contract that have no subscription yet (no
        publisher seen). The odometry subscriptions, which let the simulator start, wait for
        them as for the contract's topics (up to ``READY_TIMEOUT``), so a declared topic whose
        publisher is already up loses none of the run's first ticks to discovery."""
        return [request.name for request in self._foreign]

    def _installed(self, topics: Sequence[Topic]) -> list[Topic]:
        """The contract topics whose message type is installed. One that is not (``tf2_msgs``
        on a pip install that could not build it) is left out with a warning when it is only
        in the default list, and is an error when ``topics`` names it."""
        kept = []
        for topic in topics:
            try:
                msg_class(topic)
            except (ImportError, AttributeError) as err:
                if self._cfg.topics != ALL_TOPICS:
                    raise ConfigError(
                        f"{self.get_name()}: topics: {topic.name} is {topic.msg_type}, which is "
                        f"not installed ({err})"
                    ) from err
                self.get_logger().warning(
                    f"not recording {topic.name}: {topic.msg_type} is not installed ({err})"
                )
                continue
            kept.append(topic)
        return kept

    def _subscribe_foreign(self) -> None:
        for request in list(self._foreign):
            infos = self.get_publishers_info_by_topic(self.resolve_topic_name(request.name))
            if not infos:
                continue
            self._foreign.remove(request)
            types = sorted({i.topic_type for i in infos})
            msg_type = request.msg_type or (types[0] if len(types) == 1 else None)
            if msg_type is None:
                self.get_logger().error(
                    f"not recording {request.name}: its publishers disagree on the type ({types})"
                )
                continue
            topic = Topic(request.name, msg_type, _offered_qos(infos), "", "foreign topic")
            try:
                self._channels.append(self._subscribe(topic))
            except (BagError, ImportError, AttributeError, ValueError) as err:
                self.get_logger().error(f"not recording {request.name} ({msg_type}): {err}")
                continue
            self.get_logger().info(f"recording {request.name} ({msg_type}) from now on")
        if not self._foreign and self._foreign_timer is not None:
            self._foreign_timer.cancel()

    # -- recording ------------------------------------------------------------------------------
    def _clock_now(self) -> int:
        """The clock [ns]: the latest in-line tick; before the first, 0 while a clock topic has
        a publisher (a simulator that has not ticked yet), else the node's own clock."""
        clock = self._sim_clock_ns
        if clock is None:
            simulator = any(c.clock and c.sub.get_publisher_count() for c in self._channels)
            clock = 0 if simulator else max(0, self.get_clock().now().nanoseconds)
        return clock

    def _log_time(self, ch: _Channel, stamp: int | None) -> int:
        """A message of a topic that is not a clock topic: its stamp when within
        ``stamp_tolerance`` of the clock, else the clock (counted)."""
        clock = self._clock_now()
        if stamp is not None and abs(stamp - clock) <= self._tolerance_ns:
            return stamp
        ch.retimed += 1
        return clock

    def _in_line(self, ch: _Channel, stamp: int, clock: int) -> bool:
        """Whether a clock-topic stamp is the current tick, the next one, or a little behind (a
        status report any amount behind: it is published on a wall-clock timer and lags)."""
        if stamp > self._end_ns > 0 or (self._grid_ns and stamp % self._grid_ns):
            return False
        behind = clock if ch.status else self._tolerance_ns
        return -behind <= stamp - clock <= self._step_ns

    def _clock_stamp(self, ch: _Channel, stamp: int | None) -> int:
        """The log time of a clock-topic message stamped ``stamp`` (the slow path: the first
        tick, a stamp out of line, a resync; see the module docstring)."""
        clock = self._sim_clock_ns
        if stamp is None:
            ch.retimed += 1
            return self._clock_now()
        if clock is None:
            if not self._end_ns or stamp <= self._end_ns:
                self._sim_clock_ns = stamp  # the first tick seen
                return stamp
        elif self._in_line(ch, stamp, clock):
            if stamp > clock:
                self._sim_clock_ns = stamp
            return stamp
        elif (
            stamp > clock
            and ch.jump >= 0
            and stamp - ch.jump == self._period_ns()
            and not (self._end_ns and stamp > self._end_ns)
        ):  # the tick after an out-of-line one, on the same topic: the run is there
            self._sim_clock_ns, ch.jump = stamp, -1
            self.resyncs += 1
            return stamp
        ch.jump = stamp if clock is not None and stamp > clock else -1
        ch.out_of_line += 1
        if ch.first_out_ns < 0:
            ch.first_out_ns = stamp
        return self._clock_now()

    def _period_ns(self) -> int:
        """The tick period [ns]: the simulator's, else the smallest odometry step (0: unknown)."""
        if self._tick_ns:
            return self._tick_ns
        return min((c.min_step for c in self._channels if c.odometry and c.min_step), default=0)

    def _on_message(self, ch: _Channel, data: bytes) -> None:
        if self._writer.closed:
            return
        self._last_msg_wall = time.monotonic()
        report = _status_report(data) if ch.status else None
        if ch.stamped and data[:4] == _LE_HEAD and len(data) >= ch.stamp_at + 8:
            # the per-tick path: cdr_stamp_ns and the in-line test inline for a stamp on the clock
            sec, nanosec = _STAMP_LE.unpack_from(data, ch.stamp_at)
            stamp, clock = sec * 1_000_000_000 + nanosec, self._sim_clock_ns
            if sec < 0 or nanosec >= 1_000_000_000:
                stamp = self._clock_stamp(ch, None) if ch.clock else self._log_time(ch, None)
            elif ch.clock:
                step = stamp - clock if clock is not None else None
                if (
                    step is None
                    or not -self._tolerance_ns <= step <= self._step_ns
                    or stamp > self._end_ns > 0
                    or (self._grid_ns and stamp % self._grid_ns)
                ):
                    stamp = self._clock_stamp(ch, stamp)  # first tick, out of line, resync
                elif step > 0:
                    self._sim_clock_ns = stamp
            elif clock is None or not -self._tolerance_ns <= stamp - clock <= self._tolerance_ns:
                stamp = self._log_time(ch, stamp)  # before the first tick, or off the clock
        elif ch.clock:
            given = (
                cdr_stamp_ns(data, ch.stamp_at) if ch.stamped else (report.t_ns if report else None)
            )
            stamp = self._clock_stamp(ch, given)
            if report is not None and given is not None and stamp != given:
                report = None  # a status out of line with the ticks says nothing of the run
        else:
            stamp = self._log_time(ch, cdr_stamp_ns(data, ch.stamp_at) if ch.stamped else None)
        last = ch.last_ns  # the per-message path: plain comparisons, no min()/max() calls
        advanced = stamp > last
        if advanced:
            if last >= 0 and (not ch.min_step or stamp - last < ch.min_step):
                ch.min_step = stamp - last
            ch.last_ns = stamp
        if ch.first_ns < 0 or stamp < ch.first_ns:
            ch.first_ns = stamp
        if ch.record:
            self._record(ch, stamp, data)
        if ch.acked and self._ack_pub is not None:
            repeat = ch.odometry and stamp <= self._acked
            if repeat or (advanced and not (ch.odometry and self._odometry_behind(stamp))):
                self._ack(repeat=repeat)  # else the acknowledged tick cannot have moved
        if report is not None:
            self._status_seen(report, stamp)

    def _status_seen(self, report: _Report, stamp: int) -> None:
        if report.t_ns is not None:
            self._status_ns = max(self._status_ns, report.t_ns)
            if report.tick_ns:  # the simulator's own period: the clock keeps to its grid
                self._tick_ns = self._grid_ns = report.tick_ns
            elif report.tick > 0:
                self._tick_ns = round(report.t_ns / report.tick)
            if self._tick_ns:
                self._step_ns = self._tick_ns + self._tick_ns // 2
            self._end_ns = report.end_ns
        if report.state in _END_STATES and self.final_time_ns is None:
            self._final_message = report.message
            self._run_ended(report.state, stamp)

    def _odometry_behind(self, stamp: int) -> bool:
        """Whether an odometry topic has not reached ``stamp`` yet (then no tick completes)."""
        return any(c.last_ns < stamp for c in (self._ack_inputs or self._ack_channels())[0])

    def _ack_channels(self) -> tuple[list[_Channel], ...]:
        """``(odometry, clock and truth, fin state)`` channels, found once per subscription."""
        if self._ack_inputs is None:
            self._ack_inputs = (
                [c for c in self._channels if c.odometry],
                [c for c in self._channels if c.record and (c.topic is CLOCK or c.topic in _TRUTH)],
                [c for c in self._channels if c.record and c.topic is FIN_STATE],
            )
        return self._ack_inputs

    def _acked_tick(self) -> int:
        """The latest tick stamp [ns] up to which the tick's messages are written: odometry (both
        topics), ``/clock``, the truth topics and the fin state of the interval before it (each
        once seen)."""
        odometry, clocks, fins = self._ack_inputs or self._ack_channels()
        if not odometry:
            return -1
        done, step = odometry[0].last_ns, 0
        for c in odometry:  # four messages per tick come here: comparisons, no min() calls
            if c.last_ns < done:
                done = c.last_ns
            if c.min_step and (not step or c.min_step < step):
                step = c.min_step
        for c in clocks:
            if 0 <= c.last_ns < done:
                done = c.last_ns
        if step:
            for c in fins:  # stamped at the start of the interval
                if c.last_ns >= 0 and c.last_ns + step < done:
                    done = c.last_ns + step
        return done

    def _ack(self, *, repeat: bool) -> None:
        """Publish the tick acknowledged (on progress, and again for a re-sent tick: the first
        ack may have gone out before the simulator's subscription matched)."""
        if self._ack_pub is None or self._writer.closed:
            return
        done = self._acked_tick()
        if done < 0 or (done <= self._acked and not repeat):
            return
        self._acked = max(self._acked, done)
        self._ack_pub.publish(time_bytes(done))

    def _record(self, ch: _Channel, stamp: int, data: bytes) -> None:
        item = (stamp, data)
        if self._cfg.skip_repeats and item in ch.recent:
            self.repeats += 1
            return
        try:
            self._writer.write(ch.name, stamp, data)
        except (BagError, OSError) as err:
            self.get_logger().error(f"cannot write to {self._writer.path}: {err}; stopping")
            self.exit_code, self.done = 1, True
            self._finish()
            return
        ch.recent.append(item if type(data) is bytes else (stamp, bytes(data)))

    # -- end of run -----------------------------------------------------------------------------
    def _run_ended(self, state: str, t_ns: int) -> None:
        self.final_time_ns, self._final_state = t_ns, state
        self._final_wall = time.monotonic()
        self._apply_pending()
        if not self._cfg.stop_on_finish:
            self.get_logger().info(f"run {state} at t = {t_ns * 1e-9:.3f} s; still recording")
            return
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self._drain_timer = self.create_timer(_DRAIN_POLL, self._check_drain, clock=wall)

    def _missing_final_tick(self) -> list[str]:
        """Recorded odometry topics without the final tick yet (only after ``finished``)."""
        if self._final_state != "finished" or self.final_time_ns is None:
            return []
        return [
            ch.name
            for ch in self._channels
            if ch.record and ch.topic in (ODOM, ODOM_NED) and ch.last_ns < self.final_time_ns
        ]

    def _check_drain(self) -> None:
        self._apply_pending()
        now, cfg, missing = time.monotonic(), self._cfg, self._missing_final_tick()
        if not missing and now - self._last_msg_wall >= cfg.drain_quiet:
            self._stop()
        elif now - self._final_wall >= cfg.drain_timeout:
            if missing:
                t = (self.final_time_ns or 0) * 1e-9
                self.get_logger().warning(
                    f"drain_timeout = {cfg.drain_timeout} s passed without the final tick "
                    f"(t = {t:.3f} s) on {', '.join(missing)}; finishing the bag without it"
                )
            self._stop()

    def _stop(self) -> None:
        if self._drain_timer is not None:
            self._drain_timer.cancel()
        self._finish()
        self.done = True

    def _apply_pending(self) -> None:
        pending = self._params.take_pending()  # runtime sets of drain_timeout, drain_quiet
        if pending is not None:
            self._cfg = dataclasses.replace(pending, topics=self._cfg.topics)
            self._tolerance_ns = self._cfg.stamp_tolerance * 1e9

    # -- state and closing ----------------------------------------------------------------------
    @property
    def bag_path(self) -> Path:
        """The bag (file or directory) being written [path]."""
        return self._writer.path

    @property
    def finished(self) -> bool:
        """Whether the bag is finished (summary and footer written)."""
        return self._writer.closed

    @property
    def topic_counts(self) -> dict[str, int]:
        """Messages written so far per bag topic name."""
        return self._writer.topic_counts

    @property
    def out_of_line(self) -> dict[str, int]:
        """Per clock topic, the messages whose stamps were out of line with the ticks (logged at
        the clock, never adopted as the clock)."""
        return {c.name: c.out_of_line for c in self._channels if c.out_of_line}

    def expected(self) -> dict[str, str]:
        """What the bag should hold: the ``auv_bag/expected`` metadata record (strings).

        ``tick_ns`` is the simulator's tick period (its status's ``tick_period``, else ``t /
        tick``, else the smallest step between odometry stamps); ``start_ns .. end_ns`` the ticks
        of the run: with ``sim/status`` seen, from 0 to the final status of a finished or faulted
        run, else to the simulator's ``end_time`` (a bag finished before the run ended lacks the
        rest; without an end time: the clock), never the largest stamp seen; without a status,
        the in-line odometry stamps recorded. One entry per recorded one-message-per-tick topic
        (odometry, ``/clock``) with the number of ticks in that span; ``source`` says where the
        numbers come from; ``out_of_line`` lists the clock topics' stamps that were out of line
        (``<topic> <count> (first <stamp> ns)``, empty if none).
        """
        ticked = [
            c for c in self._channels if c.record and c.topic in (ODOM, ODOM_NED, CLOCK, *_TRUTH)
        ]
        seen = [c for c in ticked if c.last_ns >= 0]
        tick = self._tick_ns or min((c.min_step for c in seen if c.min_step), default=0)
        if self._status_ns >= 0:
            start = 0
            if self.final_time_ns is not None:
                end, why = self.final_time_ns, self._final_state
            elif self._end_ns:
                end, why = self._end_ns, "not finished: expected up to its end_time"
            else:
                end, why = self._clock_now(), "not finished, no end_time: up to the clock"
            source = f"sim/status ({why})"
        else:
            start = min((c.first_ns for c in seen), default=0)
            end = max((c.last_ns for c in seen), default=0)
            source = "odometry stamps"
        out = {"tick_ns": str(tick), "start_ns": str(start), "end_ns": str(end), "source": source}
        out["out_of_line"] = "; ".join(
            f"{c.name} {c.out_of_line} (first {c.first_out_ns} ns)"
            for c in self._channels
            if c.out_of_line
        )
        if tick > 0:
            for c in ticked:
                if c.odometry or c.last_ns >= 0:  # /clock may be off, truth only with sensors
                    out[c.name] = str((end - start) // tick + 1)
        return out

    def verdict(self) -> Verdict:
        """How the run ended, as far as this recorder saw: the simulator's final status
        (``finished``, ``fault`` with its message), else ``stopped`` (the bag is being finished
        before an end was reported), with the sim time [s]."""
        if self.final_time_ns is not None:
            t = self.final_time_ns * 1e-9
            return Verdict(self._final_state, self._final_message, t, "recorder: sim/status")
        t = self._clock_now() * 1e-9
        last = (
            f"its last status at t = {self._status_ns * 1e-9:.3f} s"
            if self._status_ns >= 0
            else "no sim/status"
        )
        return Verdict(
            "stopped",
            f"the recorder finished the bag at t = {t:.3f} s before the simulator reported the "
            f"end of the run ({last}; stopped, killed or cut off)",
            t,
            "recorder",
        )

    def close(self) -> None:
        """Finish the bag with what has been recorded (idempotent; works after shutdown)."""
        self._finish()

    def _finish(self) -> None:
        writer = self._writer
        if writer.closed:
            return
        meta = writer.metadata()
        start = meta["starting_time"]["nanoseconds_since_epoch"] * 1e-9
        end = start + meta["duration"]["nanoseconds"] * 1e-9
        expected = self.expected()
        verdict = self.verdict()
        try:
            writer.add_metadata(EXPECTED_METADATA, expected)
            writer.add_metadata(VERDICT_METADATA, verdict.as_record())
            if self._cfg.run_metadata:  # what the run flew (e.g. its scenario)
                writer.add_metadata(RUN_METADATA, parse_run_metadata(self._cfg.run_metadata))
            writer.close()
        except (BagError, OSError) as err:
            self.exit_code = 1
            self._close_logger().error(f"cannot finish {writer.path}: {err}")
            return
        counts = ", ".join(f"{name} {n}" for name, n in writer.topic_counts.items())
        retimed = ", ".join(f"{ch.name} {ch.retimed}" for ch in self._channels if ch.retimed)
        if retimed:
            self._close_logger().warning(
                f"logged at the sim clock (stamps more than stamp_tolerance = "
                f"{self._cfg.stamp_tolerance} s off it): {retimed}"
            )
        if expected["out_of_line"]:
            self._close_logger().warning(
                "stamps out of line with the simulator's ticks (counted, logged at the clock, "
                f"never adopted): {expected['out_of_line']}"
            )
        if verdict.state != "finished":
            self._close_logger().warning(f"verdict: {verdict}")
        if self._foreign:
            names = ", ".join(r.name for r in self._foreign)
            self._close_logger().warning(f"never recorded (no publisher appeared): {names}")
        short = [
            f"{name} {writer.topic_counts.get(name, 0)} of {n}"
            for name, n in expected.items()
            if name.startswith("/") and writer.topic_counts.get(name, 0) < int(n)
        ]
        if short:
            self._close_logger().warning(f"incomplete bag (ticks written of expected): {short}")
        self._close_logger().info(
            f"wrote {writer.message_count} messages (t = {start:.3f} .. {end:.3f} s) to "
            f"{writer.path}: {counts}; {self.repeats} repeat(s) skipped"
        )

    def _close_logger(self) -> Any:
        # After SIGINT/SIGTERM the context is gone and the node logger's /rosout publisher fails
        # ("publisher's context is invalid"); a plain logger still writes to the console.
        if self.context.ok():
            return self.get_logger()
        return rclpy.logging.get_logger(f"{self.get_logger().name}.close")


def usage(_: str | None = None) -> str:
    """The ``auv-recorder --help`` text (parameters rendered from :class:`RecorderConfig`)."""
    topics = ParamInfo(
        name="topics", default=ALL_TOPICS, description=TOPICS_DOC, kind=tuple, read_only=True
    )
    config = param_group("bag (RecorderConfig)", RecorderConfig)
    return render_usage(
        NodeUsage(
            prog="auv-recorder",
            node_name="recorder",
            summary="Records the graph's topics (raw CDR, never deserialized) into one "
            "rosbag2-compatible MCAP bag with sim-time log times; finishes the bag after the "
            "simulator reports the end of the run and the final tick is in, or on SIGINT/SIGTERM. "
            "The output parameter is required.",
            subscribes=select_topics(ALL_TOPICS)[0],
            publishes=(RECORDER_ACK,),
            groups=(dataclasses.replace(config, params=(*config.params, topics)),),
            notes=("Exit codes: 0 bag finished, 1 write error, 2 invalid parameters.",),
            examples=(
                "auv-recorder --ros-args -p output:=run.mcap",
                "ros2 run auv_bag auv-recorder --ros-args -p output:=run -p layout:=directory",
            ),
        )
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``auv-recorder`` (``python -m auv_bag``): ``--help`` without ROS, else
    ``auv-recorder --ros-args -p output:=run.mcap``."""
    return run_command_line(argv, usage, prog="auv-recorder", factories=[RecorderNode])


if __name__ == "__main__":
    sys.exit(main())
