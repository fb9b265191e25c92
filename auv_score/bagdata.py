"""A recorded spiral-dive run as arrays: state, references and fins from any rosbag2 bag.

Odometry may be the marine twin (``odom_ned``: NED world, FSD body) or REP-105 (``odom``: ENU/FLU);
ENU is converted to NED here. A run is scored on the truth: when the bag has messages on the
odometry topic's truth twin (``<odometry topic>/truth``, e.g. ``/odom_ned/truth``: what the
simulator publishes while its sensor model makes the odometry lie, :mod:`auv_sim_node.sensors`),
that topic is read instead (:attr:`RunData.odom_topic` says which).

References come from a reference topic (``guidance/reference``: our guidance, or any
``JointState`` with names ``depth`` and ``yaw``, at any rate: linearly interpolated onto the
odometry stamps when its stamps differ) or, for a bag without them, from a
:class:`~guidance_node.profiles.GuidanceConfig` profile evaluated at the odometry times.

Time: ``RunData.t`` is relative to the first odometry stamp (``t_origin_ns``), so bags stamped
from any epoch (sim time from 0, wall-clock time from 1.7e9 s) score alike and keep nanosecond
resolution (differences of integer nanoseconds are divided by 1e9 once, so a stamp 0.05 s after
the first is exactly the float 0.05). A profile is evaluated on that time too, or on the bag's own
clock with ``absolute_time=True``; :func:`window_options` moves a scoring window given in the
bag's clock onto ``t``.

Completeness: :attr:`RunData.gaps` lists the odometry ticks the bag lacks, each a :class:`Gap`
(topic, missing time span, ticks). The tick period and the span the run covered come from the
recorder's ``auv_bag/expected`` metadata record when the bag has one (so a lost head or tail
counts too); without it (bags of other recorders, killed recorders) from the stamps themselves:
successive odometry stamps more than 1.5 tick periods apart (the period is their median step)
are a gap. Scoring never fills a gap; the callers refuse or flag such a run. A bag of the
project's recorder without the record (killed, or repaired) whose ``sim/status`` messages give
the simulator's ``tick_period`` and ``end_time`` is checked against those from tick 0, so a
lost tail is a gap too.

Out of line: in a bag of the project's recorder (its ``auv_bag/recorder`` record), a
one-per-tick message is logged at its own stamp when that stamp was in line with the
simulator's ticks, and at the recorder's clock when it was not (one ``/odom_ned`` stamped 1e6 s,
from whatever published it). Odometry logged at another time than its stamp is therefore not
part of the run: it is left out and counted (:attr:`RunData.out_of_line`).

How the run ended: :attr:`RunData.verdict` is the worst of the bag's own ``auv_bag/verdict``
record and the launcher's verdict file next to it (:mod:`auv_contract.verdict`); ``None`` when
there is neither (how the run ended is unknown). A bag rewritten by ``auv_bag.repair`` (its
``auv_bag/repaired`` record) is truncated, with what it lost in :attr:`RunData.repaired`.

Integrity (:attr:`RunData.integrity`): an MCAP file's chunks carry CRC-32s, which the reader
checks (a damaged chunk is an error, never a different fitness). rosbag2's sqlite3 storage has
no checksum: a changed byte inside a message cannot be detected. For such a bag the reader
checks what it can (the tables and their columns, each topic's count against the stored
metadata, odometry stamps that never go back in receive order) and the integrity line says
that the rest is unverified.

Speed: only the fields scoring needs are decoded, straight from the CDR bytes and for all
messages of a topic at once (:meth:`auv_bag.BagReader.tables`,
:func:`~auv_bag.columns.odometry_columns`, :func:`~auv_bag.columns.joint_columns`; layouts from
:mod:`auv_contract.cdr`), after checking once per channel that the schema flattens to the layout
those decoders read (:func:`auv_bag.schema.flat_fields`). A channel whose schema differs is
decoded with the bag's own schema (mcap-ros2-support's dynamic decoder), as is every channel with
``generic=True``; both paths give bit-identical arrays.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from auv_bag import BagError, open_bag
from auv_bag.columns import MessageTable, joint_columns, odometry_columns
from auv_bag.schema import flat_fields
from auv_contract.cdr import JOINT_STATE_FIELDS, ODOMETRY_FIELDS, decode_odometry_frames
from auv_contract.frames import quat_mul
from auv_contract.interface import REF_DEPTH, REF_YAW
from auv_contract.verdict import VERDICT_METADATA, Verdict, combine, read_sidecar
from auv_score.frames import FrameDecision, odometry_frame
from guidance_node.profiles import GuidanceConfig, SpiralReference

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from auv_bag import BagReader
    from auv_score.fitness import ScoringOptions

ODOMETRY = "nav_msgs/msg/Odometry"
JOINT_STATE = "sensor_msgs/msg/JointState"

_S = math.sqrt(0.5)
_Q_NED_ENU = (-_S, -_S, 0.0, 0.0)  # inverse of the ENU<-NED rotation (its own inverse up to sign)
_Q_FLU_FSD = (1.0, 0.0, 0.0, 0.0)
_LAYOUTS = {ODOMETRY: ODOMETRY_FIELDS, JOINT_STATE: JOINT_STATE_FIELDS}
EXPECTED_RECORD = "auv_bag/expected"
"""The recorder's metadata record of what the bag should hold (``auv_bag.ros.recorder_node``)."""
RECORDER_RECORD = "auv_bag/recorder"
"""The recorder's metadata record written when the bag was opened (its log-time rule)."""
REPAIRED_RECORD = "auv_bag/repaired"
"""The metadata record of a bag written by ``auv_bag.repair`` (what was lost)."""
STATUS_TOPIC = "/sim/status"
TRUTH_SUFFIX = "/truth"
"""The truth twin of an odometry topic is named ``<topic>/truth``
(:data:`auv_contract.interface.ODOM_TRUTH`, :data:`~auv_contract.interface.ODOM_NED_TRUTH`)."""
GAP_FACTOR = 1.5
"""Successive stamps more than this many tick periods apart are a gap [1]."""


@dataclass(frozen=True)
class Gap:
    """Ticks of one topic that the bag lacks."""

    topic: str
    start_s: float
    """Stamp of the first missing tick [s, the bag's clock]."""
    end_s: float
    """Stamp of the last missing tick [s, the bag's clock]."""
    ticks: int
    """Missing ticks [1]."""

    def __str__(self) -> str:
        return f"{self.topic} missing {self.start_s:.2f} .. {self.end_s:.2f} s ({self.ticks} ticks)"

    def as_dict(self) -> dict[str, object]:
        return {"topic": self.topic, "start_s": self.start_s, "end_s": self.end_s,
                "ticks": self.ticks}  # fmt: skip


def _int(record: dict[str, str] | None, key: str) -> int | None:
    try:
        return int(record[key]) if record is not None and key in record else None
    except ValueError:
        return None


def find_gaps(
    stamps_ns: np.ndarray,
    topic: str,
    *,
    tick_ns: int | None = None,
    start_ns: int | None = None,
    end_ns: int | None = None,
) -> tuple[Gap, ...]:
    """The missing ticks of a topic with one message per tick.

    Args:
        stamps_ns: Sorted distinct stamps [ns].
        topic: Named in the gaps.
        tick_ns: Tick period [ns]; ``None``: the median step of the stamps.
        start_ns: First tick the run had [ns]; ``None``: the first stamp.
        end_ns: Last tick the run had [ns]; ``None``: the last stamp.
    """
    stamps = np.asarray(stamps_ns, np.int64)
    if not len(stamps):
        return ()
    steps = np.diff(stamps)
    tick = tick_ns if tick_ns else int(np.median(steps)) if len(steps) else 0
    if tick <= 0:
        return ()
    edges = [
        *([(start_ns - tick, int(stamps[0]))] if start_ns is not None else []),
        *((int(stamps[k]), int(stamps[k + 1])) for k in np.flatnonzero(steps > GAP_FACTOR * tick)),
        *([(int(stamps[-1]), end_ns + tick)] if end_ns is not None else []),
    ]
    gaps = []
    for before, after in edges:
        missing = round((after - before) / tick) - 1
        if after - before > GAP_FACTOR * tick and missing > 0:
            first, last = before + tick, after - tick
            gaps.append(Gap(topic, first / 1e9, last / 1e9, missing))
    return tuple(gaps)


@dataclass
class RunData:
    """One run on the odometry ticks: NED state, references, applied fins."""

    path: Path
    t: np.ndarray
    """Time of each odometry message [s] from its header stamp, from the first one
    (``t_origin_ns``)."""
    state: np.ndarray
    """(N, 12): x, y, z, phi, theta, psi (psi unwrapped), u, v, w, p, q, r [m, rad, m/s, rad/s]."""
    depth_ref: np.ndarray
    yaw_ref: np.ndarray
    rudder: np.ndarray
    """Applied rudder [rad] over the interval starting at each tick (NaN where not recorded)."""
    stern: np.ndarray
    truncated: bool
    reference_source: str
    """``"profile"``, the reference topic, or ``"<topic> (resampled)"``."""
    reference_note: str = ""
    """How the references were obtained, in a sentence (rates, interpolation, profile)."""
    t_origin_ns: int = 0
    """Header stamp of the first odometry message [ns]: the bag time of ``t = 0``."""
    gaps: tuple[Gap, ...] = ()
    """Odometry ticks the bag lacks (see the module docstring); empty for a complete run."""
    odom_topic: str = ""
    """The odometry topic the state was read from (the truth twin when the bag has it)."""
    verdict: Verdict | None = None
    """How the run ended (:mod:`auv_contract.verdict`); ``None``: the bag does not say."""
    out_of_line: tuple[int, int] = (0, -1)
    """Odometry messages left out because the recorder logged them off their stamps (out of
    line with the ticks), and the first such stamp [ns] (-1: none)."""
    repaired: str = ""
    """What ``auv_bag.repair`` lost when it rewrote this bag (empty: not a repaired bag)."""
    integrity: str = ""
    """How far the bag's bytes were verified (per storage format, see the module docstring)."""
    frame: FrameDecision | None = None
    """The odometry's frame convention and how it was decided (its frame ids, ``frame``)."""

    @property
    def speed(self) -> np.ndarray:
        """Speed over ground |(u, v, w)| [m/s]: the odometry's body velocity is relative to the
        ground, so this is the speed through the water only in still water."""
        return np.linalg.norm(self.state[:, 6:9], axis=1)


def _state(pose: np.ndarray, twist: np.ndarray, frame: str) -> np.ndarray:
    """(N, 12) NED/FSD state from odometry pose (x, y, z, qx, qy, qz, qw) and twist columns."""
    x, y, z = pose[:, 0], pose[:, 1], pose[:, 2]
    q = (pose[:, 3], pose[:, 4], pose[:, 5], pose[:, 6])
    vel = [twist[:, k] for k in range(6)]
    if frame == "enu":  # ENU/FLU -> NED/FSD
        x, y, z = y, x, -z
        q = quat_mul(quat_mul(_Q_NED_ENU, q), _Q_FLU_FSD)  # element-wise on arrays
        vel = [vel[0], -vel[1], -vel[2], vel[3], -vel[4], -vel[5]]
    qx, qy, qz, qw = q  # ZYX Euler angles, as auv_contract.frames.euler_from_quat
    phi = np.arctan2(2.0 * (qw * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy))
    theta = np.arcsin(np.clip(2.0 * (qw * qy - qz * qx), -1.0, 1.0))
    psi = np.unwrap(np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)))
    return np.column_stack([x, y, z, phi, theta, psi, *vel])


def _stamp(obj: Any) -> int:
    st = obj.header.stamp
    return int(st.sec) * 1_000_000_000 + int(st.nanosec)


def _generic_odometry(bag: BagReader, table: MessageTable) -> tuple[np.ndarray, ...]:
    decode = bag.decoder(table.topic)
    stamps, pose, twist = [], [], []
    for k in range(len(table)):
        obj = decode(bytes(table.data(k)))
        p, o = obj.pose.pose.position, obj.pose.pose.orientation
        lin, ang = obj.twist.twist.linear, obj.twist.twist.angular
        stamps.append(_stamp(obj))
        pose.append((p.x, p.y, p.z, o.x, o.y, o.z, o.w))
        twist.append((lin.x, lin.y, lin.z, ang.x, ang.y, ang.z))
    return (
        np.array(stamps, np.int64),
        np.array(pose, float).reshape(-1, 7),
        np.array(twist, float).reshape(-1, 6),
    )


def _generic_joints(
    bag: BagReader, table: MessageTable, keys: Sequence[str]
) -> tuple[np.ndarray, np.ndarray]:
    decode = bag.decoder(table.topic)
    stamps, rows = [], []
    for k in range(len(table)):
        obj = decode(bytes(table.data(k)))
        found = dict(zip(obj.name, obj.position, strict=False))
        stamps.append(_stamp(obj))
        rows.append([found.get(key, math.nan) for key in keys])
    return np.array(stamps, np.int64), np.array(rows, float).reshape(-1, len(keys))


def uses_fixed_layout(bag: BagReader, topic: str) -> bool:
    """Whether a topic's messages can be read with the fixed-layout decoders: its schema
    flattens to the layout they read (a bag without schema text: its type name decides).

    Raises:
        BagError: The topic is neither Odometry nor JointState, or is not CDR.
    """
    info = bag.topic(topic)
    if info.msg_type not in _LAYOUTS:
        raise BagError(
            f"{bag.path}: {topic} is {info.msg_type}, expected {ODOMETRY} or {JOINT_STATE}"
        )
    if info.serialization_format != "cdr":
        raise BagError(f"{bag.path}: {topic} is {info.serialization_format!r}, expected 'cdr'")
    text = bag.definition(topic)
    return not text or flat_fields(text, info.msg_type) == _LAYOUTS[info.msg_type]


def _frame_ids(bag: BagReader, table: MessageTable, *, generic: bool) -> tuple[str, str]:
    """``(frame_id, child_frame_id)`` of the first odometry message of ``table``."""
    data = bytes(table.data(0))
    try:
        if not generic and uses_fixed_layout(bag, table.topic):
            return decode_odometry_frames(data)
        obj = bag.decoder(table.topic)(data)
    except (ValueError, struct.error) as err:
        raise BagError(f"{bag.path}: cannot decode {table.topic!r}: {err}") from err
    return str(obj.header.frame_id), str(obj.child_frame_id)


def _columns(
    bag: BagReader,
    table: MessageTable,
    keys: Sequence[str] | None,
    *,
    generic: bool,
    keep: Callable[[np.ndarray], np.ndarray] | None = None,
) -> tuple[np.ndarray, ...]:
    """Odometry ``(stamps, pose, twist)`` or, with ``keys``, JointState ``(stamps, values)``, one
    row per distinct stamp (the first message in reading order), sorted by stamp; ``keep`` maps
    the stamps in reading order to a mask of the messages to use."""
    fixed = not generic and uses_fixed_layout(bag, table.topic)
    try:
        if keys is None:
            cols = odometry_columns(table) if fixed else _generic_odometry(bag, table)
        else:
            cols = joint_columns(table, keys) if fixed else _generic_joints(bag, table, keys)
    except (ValueError, struct.error) as err:
        raise BagError(f"{bag.path}: cannot decode {table.topic!r}: {err}") from err
    if keep is not None:
        mask = keep(cols[0])
        cols = tuple(c[mask] for c in cols)
    _, first = np.unique(cols[0], return_index=True)  # sorted stamps, first occurrence of each
    return tuple(c[first] for c in cols)


def _status_span(bag: BagReader) -> tuple[int | None, int | None]:
    """``(tick_ns, end_ns)`` from the simulator's ``sim/status`` values in the bag (its
    ``tick_period`` and ``end_time``, the largest given), or ``None`` where not given."""
    if STATUS_TOPIC not in {t.name for t in bag.topics}:
        return None, None
    tick = end = None
    for message in bag.messages(STATUS_TOPIC):
        try:
            values = {kv.key: kv.value for kv in bag.decode(message).values}
            period, until = float(values.get("tick_period", "nan")), float(values["end_time"])
        except (BagError, KeyError, ValueError, AttributeError):
            continue
        if math.isfinite(period) and period > 0:
            tick = round(period * 1e9)
        if math.isfinite(until) and until > 0:
            end = max(end or 0, round(until * 1e9))
    return tick, end


def _verdict(bag: BagReader, path: str | Path) -> Verdict | None:
    """The worst of the bag's own verdict record and the launcher's verdict file beside it."""
    record = bag.metadata_record(VERDICT_METADATA)
    own = Verdict.from_mapping(record, where=f"{path}: {VERDICT_METADATA}") if record else None
    return combine(own, read_sidecar(path))


def _integrity(bag: BagReader, stamps: np.ndarray, topic: str) -> str:
    """The integrity line of a bag; for sqlite3 storage also the checks it allows.

    Raises:
        BagError: A sqlite3 bag whose odometry stamps go back in receive order, or whose stored
            metadata counts another number of messages on a topic than its table holds.
    """
    if bag.storage != "sqlite3":
        return bag.integrity
    back = np.flatnonzero(np.diff(stamps) < 0)
    if len(back):
        k = int(back[0])
        raise BagError(
            f"{bag.path}: {topic} stamps go back at message {k + 1} ({stamps[k] / 1e9:.9f} s, "
            f"then {stamps[k + 1] / 1e9:.9f} s): a sqlite3 bag has no checksum, so this is read "
            "as damage (or more than one run in one bag)"
        )
    stored = {
        t["topic_metadata"]["name"]: t.get("message_count")
        for t in (bag.metadata or {}).get("topics_with_message_count", [])
        if isinstance(t, dict) and isinstance(t.get("topic_metadata"), dict)
    }
    for info in bag.topics:
        n = stored.get(info.name)
        if isinstance(n, int) and n != info.message_count:
            raise BagError(
                f"{bag.path}: its metadata counts {n} messages on {info.name}, the messages "
                f"table holds {info.message_count}: the bag is damaged"
            )
    return bag.integrity + f"; {len(stamps)} {topic} stamps in order"


def _seconds(stamps_ns: np.ndarray, origin_ns: int) -> np.ndarray:
    return (stamps_ns - np.int64(origin_ns)) / 1e9


def _topic_references(
    ref_stamps: np.ndarray, values: np.ndarray, stamps: np.ndarray, origin: int, topic: str
) -> tuple[np.ndarray, str, str]:
    """References on the odometry stamps: picked where every stamp has one, else interpolated."""
    pos = np.searchsorted(ref_stamps, stamps)
    exact = pos < len(ref_stamps)
    exact[exact] = ref_stamps[pos[exact]] == stamps[exact]
    if exact.all():
        note = f"{topic}: a message at every odometry stamp ({len(ref_stamps)} messages)"
        return values[pos], topic, note
    t, tr = _seconds(stamps, origin), _seconds(ref_stamps, origin)
    yaw = values[:, 1].copy()
    finite = np.isfinite(yaw)
    yaw[finite] = np.unwrap(yaw[finite])  # a wrapped heading reference must not jump by 2 pi
    ref = np.column_stack([np.interp(t, tr, values[:, 0]), np.interp(t, tr, yaw)])
    held = int(np.count_nonzero((t < tr[0]) | (t > tr[-1])))
    rate = f"{(len(tr) - 1) / (tr[-1] - tr[0]):.4g} Hz" if len(tr) > 1 else "a single message"
    odom_rate = (len(t) - 1) / (t[-1] - t[0]) if len(t) > 1 and t[-1] > t[0] else math.nan
    note = (
        f"{topic}: {len(tr)} messages ({rate}) linearly interpolated onto {len(t)} odometry "
        f"stamps ({odom_rate:.4g} Hz)"
        + (f"; held at the first/last value for {held} stamps outside them" if held else "")
    )
    return ref, f"{topic} (resampled)", note


def load_run(
    path: str | Path,
    *,
    odom_topic: str = "/odom_ned",
    frame: str | None = None,
    reference_topic: str | None = "/guidance/reference",
    profile: GuidanceConfig | None = None,
    fins_topic: str | None = "/fins/state",
    absolute_time: bool = False,
    generic: bool = False,
    truth: bool = True,
) -> RunData:
    """Read a run from a bag.

    Args:
        path: Bag file or rosbag2 directory (MCAP or sqlite3).
        odom_topic: Odometry topic (``nav_msgs/msg/Odometry``).
        frame: ``ned`` (NED/FSD, e.g. ``/odom_ned``) or ``enu`` (REP-105 ENU/FLU), checked
            against the odometry's frame ids (:func:`auv_score.frames.odometry_frame`);
            ``None``: the convention the frame ids say.
        reference_topic: Reference topic (``sensor_msgs/msg/JointState`` with names depth, yaw) at
            any rate; ``None``, absent from the bag or without messages: use ``profile``.
        profile: Reference profile used when the bag has no references (default: the paper's),
            evaluated at ``t`` (from the first odometry stamp), or with ``absolute_time`` at the
            stamps themselves.
        fins_topic: Applied fins (``sensor_msgs/msg/JointState``), optional.
        absolute_time: Evaluate the profile on the bag's clock (stamps [s]).
        generic: Decode every message with the bag's schema (the slow path; for checks).
        truth: Read ``<odom_topic>/truth`` instead when the bag has messages on it (the true
            state of a run whose odometry came from the simulator's sensor model); ``False``:
            ``odom_topic`` as given (what the controllers saw).

    Raises:
        BagError: missing topic, wrong type, no odometry, undecodable message, bad frame name.
        ScoreError: ``frame`` contradicts the frame ids, or neither says the convention.
    """
    if frame not in (None, "ned", "enu"):
        raise BagError(f"frame = {frame!r}: expected 'ned' or 'enu'")
    bag = open_bag(path)
    names = {t.name: t for t in bag.topics}
    twin = names.get(f"{odom_topic}{TRUTH_SUFFIX}")
    if truth and twin is not None and twin.message_count:
        odom_topic = twin.name
    info = names.get(odom_topic)
    if info is None:
        raise BagError(f"{path}: no topic {odom_topic!r}; topics: {', '.join(sorted(names))}")
    if info.msg_type != ODOMETRY:
        raise BagError(f"{path}: {odom_topic} is {info.msg_type}, expected {ODOMETRY}")
    wanted = [odom_topic]
    for topic in (reference_topic, fins_topic):
        if topic is not None and topic in names and names[topic].message_count:
            if names[topic].msg_type != JOINT_STATE:
                raise BagError(
                    f"{path}: {topic} is {names[topic].msg_type}, expected {JOINT_STATE}"
                )
            wanted.append(topic)
    tables = bag.tables(wanted)
    odometry = tables[odom_topic]
    ours = bag.metadata_record(RECORDER_RECORD) is not None
    rows: list[np.ndarray] = []  # the odometry stamps in reading order

    def in_line(row_stamps: np.ndarray) -> np.ndarray:
        rows.append(row_stamps)
        if not ours:
            return np.ones(len(row_stamps), bool)
        return row_stamps == odometry.log_times  # the recorder logs out-of-line ones elsewhere

    stamps, pose, twist = _columns(bag, odometry, None, generic=generic, keep=in_line)
    off = rows[0][rows[0] != odometry.log_times] if ours else rows[0][:0]
    if not len(stamps):
        raise BagError(f"{path}: {odom_topic} has no messages")
    integrity = _integrity(bag, rows[0], odom_topic)
    decision = odometry_frame(
        *_frame_ids(bag, odometry, generic=generic),
        frame,
        topic=odom_topic,
        where=f"{path}: ",
    )
    origin = int(stamps[0])
    expected = bag.metadata_record(EXPECTED_RECORD)
    tick_ns, end_ns = _int(expected, "tick_ns"), _int(expected, "end_ns")
    start_ns = _int(expected, "start_ns")
    if expected is None:  # a killed recorder's bag: the simulator's status may say the span
        tick_ns, end_ns = _status_span(bag)
        start_ns = 0 if end_ns is not None and ours else None
        end_ns = end_ns if ours else None
    gaps = find_gaps(stamps, odom_topic, tick_ns=tick_ns, start_ns=start_ns, end_ns=end_ns)
    repaired = bag.metadata_record(REPAIRED_RECORD)
    t = _seconds(stamps, origin)
    state = _state(pose, twist, decision.frame)
    if reference_topic in tables:
        ref_stamps, values = _columns(
            bag, tables[reference_topic], (REF_DEPTH, REF_YAW), generic=generic
        )
        ref, source, note = _topic_references(ref_stamps, values, stamps, origin, reference_topic)
    else:
        guide = SpiralReference(profile or GuidanceConfig())
        clock = stamps / 1e9 if absolute_time else t
        ref = np.array([(r.depth, r.yaw) for r in (guide.at(x) for x in clock)])
        why = "not requested" if reference_topic is None else f"no {reference_topic} messages"
        clock = "bag time" if absolute_time else "time from the first odometry stamp"
        source, note = "profile", f"profile ({why}), evaluated at the {clock}"
    fin = np.full((len(stamps), 2), math.nan)
    if fins_topic in tables:
        fin_stamps, values = _columns(
            bag, tables[fins_topic], ("rudder", "stern_plane"), generic=generic
        )
        pos = np.searchsorted(fin_stamps, stamps)
        hit = pos < len(fin_stamps)
        hit[hit] = fin_stamps[pos[hit]] == stamps[hit]
        fin[hit] = values[pos[hit]]
    return RunData(
        Path(path), t, state, ref[:, 0], ref[:, 1], fin[:, 0], fin[:, 1],
        bag.truncated or repaired is not None, source, note, origin, gaps, odom_topic,
        verdict=_verdict(bag, path), out_of_line=(len(off), int(off[0]) if len(off) else -1),
        repaired=(repaired or {}).get("lost", "nothing") if repaired is not None else "",
        integrity=integrity, frame=decision,
    )  # fmt: skip


def window_options(
    run: RunData, options: ScoringOptions, *, absolute: bool = False
) -> ScoringOptions:
    """``options`` with its window on ``run.t``.

    With ``absolute``, ``t0``/``t_end`` are on the bag's clock (stamps [s]) and are shifted by
    ``run.t_origin_ns`` (0 still means the first stamp / the end of the record). An edge within
    half a sample interval of the first or last sample is set to it, so ``t0`` equal to the first
    stamp is inside the window whatever the float rounding of a 1.7e9 s stamp.
    """
    t = run.t
    shift = run.t_origin_ns / 1e9 if absolute else 0.0
    t0 = options.t0 - shift if options.t0 else 0.0
    t_end = options.t_end - shift if options.t_end else 0.0
    if len(t) > 1:
        if abs(t0 - t[0]) <= 0.5 * (t[1] - t[0]):
            t0 = float(t[0])
        if t_end and abs(t_end - t[-1]) <= 0.5 * (t[-1] - t[-2]):
            t_end = float(t[-1])
    if (t0, t_end) == (options.t0, options.t_end):
        return options
    return replace(options, t0=t0, t_end=t_end)
