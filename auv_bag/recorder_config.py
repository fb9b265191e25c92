"""Settings of the bag recorder node and the choice of topics it records (pure, no rclpy).

:class:`RecorderConfig` is a :mod:`auv_contract.paramspec` record: every :func:`param` field becomes
a validated ROS parameter of ``auv_bag.ros.recorder_node.RecorderNode``. The topic list is the one
exception: paramspec's ``tuple`` kind holds numbers only, so ``topics`` is a plain field that the
node declares itself as a string-array parameter and checks with :func:`parse_topics`.

Times: ``flush_period`` is *sim* time (the bag's log time); ``drain_timeout`` and ``drain_quiet``
are *wall* time (how long the recorder keeps spinning after the run has ended).
"""

from __future__ import annotations

import dataclasses
import json
import re
from collections.abc import Sequence
from dataclasses import dataclass, field

from auv_bag.schema import find_interface_file
from auv_contract.errors import ConfigError
from auv_contract.interface import TOPICS, Topic
from auv_contract.paramspec import check_ranges, param

__all__ = [
    "ALL_TOPICS",
    "RUN_METADATA",
    "ForeignTopic",
    "RecorderConfig",
    "contract_kind",
    "contract_topic_of",
    "parse_run_metadata",
    "parse_topics",
    "select_topics",
]

RUN_METADATA = "auv_bag/run"
"""Name of the MCAP metadata record holding ``run_metadata`` (what the run flew)."""

ALL_TOPICS: tuple[str, ...] = tuple(t.name for t in TOPICS)
"""Default ``topics``: every topic of :data:`auv_contract.interface.TOPICS`, in README order."""

TOPICS_DOC = (
    "Topics to record: names from the interface table (e.g. [odom, odom_ned, /clock]) and any "
    "other topic, of any installed type (e.g. /tf, /sonar/range:sensor_msgs/msg/Range; without "
    "a type it is taken from the publishers, and recording starts when one appears); default: "
    "every topic of the interface table"
)
"""Description of the ``topics`` parameter (declared by the node, see the module docstring)."""


@dataclass(frozen=True, kw_only=True)
class RecorderConfig:
    """What the recorder writes, where, and when it stops.

    Raises:
        ConfigError: An empty ``output``, an unknown choice, a value out of range or a bad topic
            list; the message names the parameter and what was expected.
    """

    output: str = param(
        "",
        "Bag path (required): a .mcap file for layout=file, a bag directory for layout=directory",
        read_only=True,
    )
    compression: str = param(
        "zstd", "Chunk compression", choices=("zstd", "lz4", "none"), read_only=True
    )
    layout: str = param(
        "file",
        "file: one bare .mcap; directory: rosbag2 bag directory with metadata.yaml",
        choices=("file", "directory"),
        read_only=True,
    )
    overwrite: bool = param(False, "Replace an existing bag at output", read_only=True)
    flush_period: float = param(
        1.0,
        "Close and flush the open chunk after this much sim time, so a killed recorder loses at "
        "most that; 0 = only when a chunk is full",
        unit="s",
        lo=0.0,
        hi=3600.0,
        read_only=True,
    )
    stop_on_finish: bool = param(
        True,
        "Finish the bag and end the node when sim/status reports finished or fault and the final "
        "tick is in (false: record until stopped)",
        read_only=True,
    )
    drain_timeout: float = param(
        2.0,
        "Wall time to wait, after the run ended, for the final tick's odometry before finishing "
        "the bag anyway",
        unit="s",
        lo=0.0,
        hi=600.0,
    )
    drain_quiet: float = param(
        0.1,
        "After the final tick is in: finish once no message has arrived for this long (answers "
        "to the final tick still in flight)",
        unit="s",
        lo=0.0,
        hi=60.0,
    )
    stamp_tolerance: float = param(
        1.0,
        "A message's stamp is its log time when within this much of the simulator's clock (the "
        "latest /clock, odometry or status time; without a simulator, the node's clock); "
        "otherwise (wall-clock stamps in a sim-time bag, a far-future stamp) it is logged at "
        "the clock and counted",
        unit="s",
        lo=0.0,
        hi=1e9,
        read_only=True,
    )
    skip_repeats: bool = param(
        True,
        "Do not record a message equal (topic, stamp and bytes) to one of the last few recorded "
        "on its topic: lockstep re-sends of an unanswered tick",
        read_only=True,
    )
    ack: bool = param(
        True,
        "Publish recorder/ack (the stamp of the last tick whose odometry is written) so that a "
        "simulator with wait_recorder never runs ahead of the bag",
        read_only=True,
    )
    run_metadata: str = param(
        "",
        "What the run flew (e.g. its off-nominal scenario) as a JSON object of strings, written "
        f"to the bag's {RUN_METADATA} metadata record when the bag is finished; empty = none",
        read_only=True,
    )
    topics: tuple[str, ...] = field(default=ALL_TOPICS)
    """Topics to record (see :func:`parse_topics`); not a paramspec field."""

    def __post_init__(self) -> None:
        check_ranges(self)
        if not self.output.strip():
            raise ConfigError("output = '': a bag path is required (e.g. -p output:=run.mcap)")
        object.__setattr__(self, "topics", parse_topics(self.topics))
        parse_run_metadata(self.run_metadata)

    @property
    def flush_every_ns(self) -> int:
        """``flush_period`` as integer sim nanoseconds (0 = no periodic flush)."""
        return round(self.flush_period * 1e9)


def parse_run_metadata(text: str) -> dict[str, str]:
    """The string pairs of a ``run_metadata`` value (``{}`` for an empty one).

    Raises:
        ConfigError: not a JSON object whose keys and values are strings.
    """
    if not text.strip():
        return {}
    try:
        data = json.loads(text)
    except json.JSONDecodeError as err:
        raise ConfigError(f"run_metadata: not JSON ({err})") from err
    if not isinstance(data, dict) or not all(
        isinstance(k, str) and isinstance(v, str) for k, v in data.items()
    ):
        raise ConfigError(f"run_metadata = {text!r}: expected a JSON object of strings")
    return data


def _key(name: str) -> str:
    return name.lstrip("/")


_TOPIC_NAME = re.compile(r"/?[A-Za-z_~][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*\Z")
_TYPE_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(/msg)?/[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class ForeignTopic:
    """A recorded topic outside the graph's contract (any type installed on this machine)."""

    name: str
    """As given: relative (pushed into the recorder's namespace) or absolute."""
    msg_type: str | None
    """``pkg/msg/Type`` when given as ``name:pkg/msg/Type``; ``None``: the publishers' type."""


def parse_topics(value: str | Sequence[str]) -> tuple[str, ...]:
    """Normalise a topic list, order kept: contract topics to their interface names
    (``"/odom"`` -> ``"odom"``), any other ROS topic name as given, optionally with its type
    (``"/sonar/range:sensor_msgs/msg/Range"``).

    Args:
        value: A sequence of names, or one string of names separated by commas or blanks (what
            ``-p topics:=odom,odom_ned`` gives).

    Raises:
        ConfigError: Not strings, empty, a duplicate, not a ROS topic name / interface type, or
            a type that is not installed.
    """
    if isinstance(value, str):
        value = value.replace(",", " ").split()
    elif not isinstance(value, Sequence) or not all(isinstance(v, str) for v in value):
        raise ConfigError(f"topics = {value!r}: expected a list of topic names")
    known = {_key(t.name): t.name for t in TOPICS}
    names: list[str] = []
    seen: set[str] = set()
    for raw in value:
        text = raw.strip()
        topic, _, msg_type = text.partition(":")
        if not _TOPIC_NAME.match(topic) or (msg_type and not _TYPE_NAME.match(msg_type)):
            raise ConfigError(
                f"topics: {raw!r} is not a ROS topic name (optionally ':pkg/msg/Type')"
            )
        name = known.get(_key(topic), text) if not msg_type else text
        if msg_type and find_interface_file(msg_type) is None:
            raise ConfigError(
                f"topics: {raw!r}: no message type {msg_type!r} is installed (a typo, or its "
                "interface package is missing)"
            )
        if _key(topic) in seen:
            raise ConfigError(f"topics: {raw!r} is listed twice")
        seen.add(_key(topic))
        names.append(name)
    if not names:
        raise ConfigError("topics = []: expected at least one topic name")
    return tuple(names)


def contract_topic_of(name: str) -> Topic | None:
    """The contract topic that ``name`` is under another namespace (``"/remus2/odom"`` ->
    :data:`~auv_contract.interface.ODOM`: a vehicle of a simulator hosting several), or
    ``None``. Absolute contract topics (``/clock``, ``/tf``) have no namespaced copies."""
    if not name.startswith("/"):
        return None
    by_name = {t.name: t for t in TOPICS if not t.name.startswith("/")}
    parts = name.strip("/").split("/")
    for i in range(1, len(parts)):
        found = by_name.get("/".join(parts[i:]))
        if found is not None:
            return found
    return None


def contract_kind(topic: Topic) -> Topic:
    """The contract topic ``topic`` is (itself, or the one it is a namespaced copy of)."""
    return contract_topic_of(topic.name) or topic


def select_topics(names: Sequence[str]) -> tuple[tuple[Topic, ...], tuple[ForeignTopic, ...]]:
    """The contract :class:`~auv_contract.interface.Topic` records among ``names`` (parsed
    first; a contract topic under another namespace, ``/remus2/odom``, as a copy of it with that
    name, see :func:`contract_topic_of`), and the other topics as :class:`ForeignTopic`."""
    by_name = {t.name: t for t in TOPICS}
    known, foreign = [], []
    for name in parse_topics(names):
        if name in by_name:
            known.append(by_name[name])
        elif (contract := contract_topic_of(name)) is not None:
            known.append(dataclasses.replace(contract, name=name))
        else:
            topic, _, msg_type = name.partition(":")
            foreign.append(ForeignTopic(topic, msg_type or None))
    return tuple(known), tuple(foreign)
