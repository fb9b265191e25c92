"""Bags written by another tool (the ``rosbags`` writer) for the player's and replay's tests.

:func:`write_foreign_bag` writes a rosbag2 bag (MCAP or sqlite3) stamped on a wall-clock epoch:
``/sonar/range`` (``sensor_msgs/Range``, reliable, keep_last 5, irregular intervals),
``/note`` (``std_msgs/String``, transient local) and ``/heartbeat`` (``std_msgs/String``, best
effort) serialized by rosbags' own CDR serializer, and ``/acme/ping``, a type that is installed
nowhere (the player lists and skips it).
"""

from __future__ import annotations

from pathlib import Path

EPOCH_NS = 1_700_000_000_000_000_000
"""First log time of the bags [ns] (a wall-clock epoch, as a sea trial's logger writes)."""
PING_DEF = "uint32 seq\nstring text\n"


def _qos(reliability: str, durability: str, depth: int):
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    forever = QosTime(sec=9223372036, nsec=854775807)
    return Qos(
        history=QosHistory.KEEP_LAST,
        depth=depth,
        reliability=QosReliability[reliability.upper()],
        durability=QosDurability[durability.upper()],
        deadline=forever,
        lifespan=forever,
        liveliness=QosLiveliness.AUTOMATIC,
        liveliness_lease_duration=forever,
        avoid_ros_namespace_conventions=False,
    )


def foreign_log_times(n: int = 40) -> list[int]:
    """Log times of the range readings [ns]: irregular steps of 20 to 70 ms."""
    times, t = [], EPOCH_NS
    for k in range(n):
        times.append(t)
        t += (20 + (k * 37) % 51) * 1_000_000
    return times


def write_foreign_bag(path: Path, *, storage: str = "mcap", n: int = 40) -> dict[str, list]:
    """Write the bag; returns ``{topic: [(log time [ns], CDR bytes), ...]}`` as written."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    Range = ts.types["sensor_msgs/msg/Range"]
    Header = ts.types["std_msgs/msg/Header"]
    Time = ts.types["builtin_interfaces/msg/Time"]
    String = ts.types["std_msgs/msg/String"]
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    names = ("/sonar/range", "/note", "/heartbeat", "/acme/ping")
    written: dict[str, list] = {t: [] for t in names}
    with Writer(path, version=9, storage_plugin=plugin) as writer:
        sonar = writer.add_connection(
            "/sonar/range", Range.__msgtype__, typestore=ts,
            offered_qos_profiles=[_qos("reliable", "volatile", 5)],
        )  # fmt: skip
        beat = writer.add_connection(
            "/heartbeat", String.__msgtype__, typestore=ts,
            offered_qos_profiles=[_qos("best_effort", "volatile", 1)],
        )  # fmt: skip
        note = writer.add_connection(
            "/note", String.__msgtype__, typestore=ts,
            offered_qos_profiles=[_qos("reliable", "transient_local", 3)],
        )  # fmt: skip
        ping = writer.add_connection(
            "/acme/ping", "acme_msgs/msg/Ping", msgdef=PING_DEF, rihs01="RIHS01_" + "0" * 64
        )
        for k, t in enumerate(foreign_log_times(n)):
            sec, nanosec = divmod(t, 1_000_000_000)
            msg = Range(
                header=Header(stamp=Time(sec=sec, nanosec=nanosec), frame_id="sonar"),
                radiation_type=0, field_of_view=0.1, min_range=0.2, max_range=50.0,
                range=10.0 + 0.25 * k, variance=0.01,
            )  # fmt: skip
            data = bytes(ts.serialize_cdr(msg, Range.__msgtype__))
            writer.write(sonar, t, data)
            written["/sonar/range"].append((t, data))
            if k % 5 == 0:
                pulse = bytes(ts.serialize_cdr(String(data=f"beat {k}"), String.__msgtype__))
                writer.write(beat, t, pulse)
                written["/heartbeat"].append((t, pulse))
            if k % 10 == 0:
                text = bytes(ts.serialize_cdr(String(data=f"leg {k // 10}"), String.__msgtype__))
                writer.write(note, t, text)
                written["/note"].append((t, text))
                raw = b"\x00\x01\x00\x00" + k.to_bytes(4, "little") + b"\x02\x00\x00\x00x\x00"
                writer.write(ping, t, raw)
                written["/acme/ping"].append((t, raw))
    return written
