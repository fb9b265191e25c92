"""Fast CDR coding of ``nav_msgs/Odometry``, ``sensor_msgs/JointState`` and ``tf2_msgs/TFMessage``
(no rclpy).

rclpy's generic conversion costs about 50 us to build and serialize an Odometry and 50 us to
deserialize one; the lockstep graph moves one Odometry per tick to four subscribers, so this module
packs and unpacks the fixed layout directly (XCDR1, little endian, as rmw_fastrtps writes it; the
decoders also read big endian). The scorer reads bags with the same decoders. Tests check them
against ``rclpy.serialization`` both ways.

:data:`ODOMETRY_FIELDS` and :data:`JOINT_STATE_FIELDS` are the flattened field types the decoders
assume (what :func:`auv_bag.schema.flat_fields` makes of a schema), so a reader can check a bag's
schema once per channel before trusting the fixed layout.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

_HEAD = b"\x00\x01\x00\x00"  # CDR little endian encapsulation
_F64 = ("float64",)

ODOMETRY_FIELDS: tuple[str, ...] = (
    ("int32", "uint32", "string", "string")  # header.stamp, header.frame_id, child_frame_id
    + _F64 * 7  # pose.pose: position x, y, z; orientation x, y, z, w
    + ("float64[36]",)  # pose.covariance
    + _F64 * 6  # twist.twist: linear, angular
    + ("float64[36]",)  # twist.covariance
)
"""``nav_msgs/msg/Odometry`` flattened (leaf field types in CDR order)."""
JOINT_STATE_FIELDS: tuple[str, ...] = (
    "int32", "uint32", "string", "string[]", "float64[]", "float64[]", "float64[]"
)  # fmt: skip
"""``sensor_msgs/msg/JointState`` flattened: stamp, frame_id, name, position, velocity, effort."""


def diagonal_covariance(variance: float) -> tuple[float, ...]:
    """A row-major 6x6 covariance with ``variance`` on the diagonal (36 values)."""
    return tuple(variance if i % 7 == 0 else 0.0 for i in range(36))


def _string(text: str, offset: int) -> tuple[bytes, int]:
    """CDR string (uint32 length incl. NUL, bytes, NUL) at ``offset`` (payload-relative)."""
    raw = text.encode() + b"\x00"
    pad = (-offset) % 4
    out = b"\x00" * pad + struct.pack("<I", len(raw)) + raw
    return out, offset + len(out)


class OdometryCodec:
    """Encoder for Odometry messages with fixed frame ids and a fixed diagonal covariance.

    Args:
        frame_id: ``header.frame_id``.
        child_frame_id: ``child_frame_id``.
        variance: Diagonal of the pose and twist covariances [m^2, rad^2, (m/s)^2, (rad/s)^2].
    """

    def __init__(self, frame_id: str, child_frame_id: str, variance: float = 0.0) -> None:
        off = 8  # stamp
        s1, off = _string(frame_id, off)
        s2, off = _string(child_frame_id, off)
        pad = (-off) % 8
        self._strings = s1 + s2 + b"\x00" * pad
        self._cov = struct.pack("<36d", *diagonal_covariance(variance))  # packed once
        self._pose = struct.Struct("<7d")
        self._twist = struct.Struct("<6d")
        self._stamp = struct.Struct("<iI")

    def encode(
        self,
        sec: int,
        nanosec: int,
        pos: Sequence[float],
        quat: Sequence[float],
        twist: Sequence[float],
    ) -> bytes:
        """Serialized Odometry: stamp, position [m], quaternion (x, y, z, w), twist (6)."""
        return b"".join(
            (
                _HEAD,
                self._stamp.pack(sec, nanosec),
                self._strings,
                self._pose.pack(*pos, *quat),
                self._cov,
                self._twist.pack(*twist),
                self._cov,
            )
        )


class JointStateCodec:
    """Encoder for ``sensor_msgs/JointState`` messages with fixed joint names and frame id.

    Every array (``position``, ``velocity``, ``effort``) has one value per name, as the project
    publishes them (an empty trailing array is serialized with alignment bytes that some readers
    reject). The bytes equal ``rclpy.serialization.serialize_message`` of the same message
    (tests check it).

    Args:
        names: The joint names, e.g. ``("rudder",)``.
        frame_id: ``header.frame_id``.
    """

    def __init__(self, names: Sequence[str], frame_id: str = "") -> None:
        n = len(names)
        if not n:
            raise ValueError("JointStateCodec needs at least one joint name")
        fixed, off = _string(frame_id, 8)  # after the stamp
        pad = (-off) % 4
        fixed += b"\x00" * pad + struct.pack("<I", n)
        off += pad + 4
        for name in names:
            text, off = _string(name, off)
            fixed += text
        self._fixed, self.size = fixed, n
        fmt = f"<iI{len(fixed)}s"
        for _ in range(3):  # position, velocity, effort: uint32 length, then 8-aligned doubles
            pad = (-off) % 4
            fmt += f"{pad}xI"
            off += pad + 4
            pad = (-off) % 8
            fmt += f"{pad}x{n}d"
            off += pad + 8 * n
        self._struct = struct.Struct(fmt)
        self._reader = struct.Struct(fmt.replace(f"{len(fixed)}s", f"{len(fixed)}x", 1))
        self._zeros = (0.0,) * n

    def encode(
        self,
        t_ns: int,
        position: Sequence[float],
        velocity: Sequence[float] | None = None,
        effort: Sequence[float] | None = None,
    ) -> bytes:
        """Serialized JointState stamped ``t_ns`` [ns >= 0]; ``velocity``/``effort`` default to
        zeros (one per name)."""
        sec, nanosec = divmod(t_ns, 1_000_000_000)
        n = self.size
        return _HEAD + self._struct.pack(
            sec, nanosec, self._fixed,
            n, *position, n, *(velocity or self._zeros), n, *(effort or self._zeros),
        )  # fmt: skip

    def decode(
        self, data: bytes
    ) -> tuple[int, tuple[float, ...], tuple[float, ...], tuple[float, ...]] | None:
        """``(stamp [ns], position, velocity, effort)`` of bytes laid out exactly as this codec
        writes them (little endian, these names and frame id, one value per name in each
        array), else ``None`` (decode those with :func:`decode_joint_state`)."""
        if (
            len(data) != self._struct.size + 4
            or not data.startswith(_HEAD)
            or not data.startswith(self._fixed, 12)
        ):
            return None
        values = self._reader.unpack_from(data, 4)
        n = self.size
        if values[2] != n or values[3 + n] != n or values[4 + 2 * n] != n:
            return None
        stamp = values[0] * 1_000_000_000 + values[1]
        return stamp, values[3 : 3 + n], values[4 + n : 4 + 2 * n], values[5 + 2 * n :]


class TfMessageCodec:
    """Encoder for ``tf2_msgs/msg/TFMessage`` with a fixed list of (parent, child) frame pairs.

    The message is a sequence of ``geometry_msgs/TransformStamped`` (header: stamp, frame_id;
    child_frame_id; translation x, y, z [m]; rotation x, y, z, w). The frame ids are fixed, so
    the layout (string lengths, alignment) is worked out once and each message is one
    ``struct.pack``; the bytes equal ``rclpy.serialization.serialize_message`` of the same
    message (tests check it). No ``tf2_msgs`` import: the bytes are what the wire carries.

    Args:
        frames: ``(frame_id, child_frame_id)`` of each transform, in message order.
    """

    def __init__(self, frames: Sequence[tuple[str, str]]) -> None:
        self.frames = tuple((str(a), str(b)) for a, b in frames)
        fmt, off = "<I", 4
        self._strings: list[bytes] = []
        for parent, child in self.frames:
            pad = (-off) % 4
            fmt += f"{pad}xiI"  # header.stamp
            off += pad + 8
            for text in (parent, child):
                raw = text.encode() + b"\x00"
                pad = (-off) % 4
                fmt += f"{pad}xI{len(raw)}s"
                off += pad + 4 + len(raw)
                self._strings.append(raw)
            pad = (-off) % 8
            fmt += f"{pad}x7d"  # translation, rotation
            off += pad + 56
        self._struct = struct.Struct(fmt)

    def encode(self, t_ns: int, poses: Sequence[tuple[Sequence[float], Sequence[float]]]) -> bytes:
        """Serialized TFMessage, every transform stamped ``t_ns`` [ns >= 0]; ``poses``: one
        ``(translation [m], quaternion (x, y, z, w))`` per frame pair."""
        if len(poses) != len(self.frames):
            raise ValueError(f"{len(poses)} poses for {len(self.frames)} frame pairs")
        sec, nanosec = divmod(t_ns, 1_000_000_000)
        args: list[object] = [len(self.frames)]
        strings = iter(self._strings)
        for pos, quat in poses:
            a, b = next(strings), next(strings)
            args += [sec, nanosec, len(a), a, len(b), b, *pos, *quat]
        return _HEAD + self._struct.pack(*args)


_TIME = struct.Struct("<iI")


def time_bytes(t_ns: int) -> bytes:
    """A serialized ``builtin_interfaces/Time`` (or ``rosgraph_msgs/Clock``, the same bytes) for
    ``t_ns`` [ns >= 0]."""
    return _HEAD + _TIME.pack(*divmod(t_ns, 1_000_000_000))


def decode_time(data: bytes | memoryview, offset: int = 4) -> int | None:
    """The leading ``builtin_interfaces/Time`` of a CDR message [ns] (a ``Time``, a ``Clock``,
    or any message that starts with a ``std_msgs/Header``), or ``None``.

    After the 4-byte encapsulation header (``00 00`` big endian, ``00 01`` little endian, then
    two option bytes) such a message holds ``int32 sec`` at offset 4 and ``uint32 nanosec`` at
    offset 8 (``offset``: a stamp elsewhere, e.g. 8 for the first transform of a
    ``tf2_msgs/TFMessage``). ``None`` for another encapsulation, a short buffer or a negative or
    malformed stamp.
    """
    try:
        e = _endian(data)
        sec, nanosec = struct.unpack_from(e + "iI", data, offset)
    except (ValueError, struct.error):
        return None
    return sec * 1_000_000_000 + nanosec if sec >= 0 and nanosec < 1_000_000_000 else None


def _endian(data: bytes | memoryview) -> str:
    """``"<"`` or ``">"`` from the encapsulation header (plain CDR only; XCDR2 aligns differently).

    Raises:
        ValueError: Another encapsulation (parameter lists, XCDR2) or too few bytes.
    """
    if len(data) < 4 or data[0] != 0 or data[1] > 1:
        raise ValueError(f"not plain CDR (encapsulation {bytes(data[:2]).hex() or 'missing'})")
    return "<" if data[1] == 1 else ">"


def _skip_string(e: str, data: bytes | memoryview, off: int) -> int:
    """Offset after the CDR string at the 4-aligned position from ``off`` (offsets incl. the
    4-byte encapsulation header, which keeps payload alignment)."""
    off += (-off) % 4
    (n,) = struct.unpack_from(e + "I", data, off)
    return off + 4 + n


def _read_string(e: str, data: bytes | memoryview, off: int) -> tuple[str, int]:
    """The CDR string at the 4-aligned position from ``off`` and the offset after it."""
    off += (-off) % 4
    (n,) = struct.unpack_from(e + "I", data, off)
    if off + 4 + n > len(data):
        raise struct.error(f"string of {n} bytes past the end of a {len(data)}-byte message")
    return bytes(data[off + 4 : off + 4 + n]).rstrip(b"\x00").decode(), off + 4 + n


def decode_odometry_frames(data: bytes | memoryview) -> tuple[str, str]:
    """``(header.frame_id, child_frame_id)`` of a serialized Odometry.

    Raises:
        ValueError: Not plain CDR or not UTF-8. struct.error: The bytes are too short.
    """
    e = _endian(data)
    frame_id, off = _read_string(e, data, 12)
    return frame_id, _read_string(e, data, off)[0]


def _align8(off: int) -> int:
    """``off`` (from the start of the bytes) moved to the next 8-byte boundary of the payload,
    which starts after the 4-byte encapsulation header."""
    return off + (4 - off) % 8


_LAST_ODOMETRY: list = [
    b"",
    0,
]  # (bytes between stamp and pose, pose offset) of the last LE odometry
_POSE, _TWIST = struct.Struct("<7d"), struct.Struct("<6d")

Layout = tuple[str, int, tuple[str, ...], int]
"""Byte order, offset of the first value read, joint names, length of ``position``."""


def odometry_layout(data: bytes | memoryview) -> Layout:
    """Layout of a serialized Odometry: byte order, offset of ``pose.pose.position.x`` (after
    frame_id and child_frame_id), no names, 0.

    Raises:
        ValueError: Not plain CDR. struct.error: The bytes are too short.
    """
    e = _endian(data)
    off = _skip_string(e, data, _skip_string(e, data, 12))
    return e, _align8(off), (), 0


def joint_state_layout(data: bytes | memoryview) -> Layout:
    """Layout of a serialized JointState: byte order, offset of the first ``position`` value
    (after its length field), the names, the length of ``position``.

    Raises:
        ValueError: Not plain CDR or a name not UTF-8. struct.error: The bytes are too short.
    """
    e = _endian(data)
    off = _skip_string(e, data, 12)  # header.frame_id
    off += (-off) % 4
    (count,) = struct.unpack_from(e + "I", data, off)
    off += 4
    names = []
    for _ in range(count):
        end = _skip_string(e, data, off)
        off += (-off) % 4
        names.append(str(data[off + 4 : end - 1], "utf-8") if end - off > 4 else "")
        off = end
    off += (-off) % 4
    (count,) = struct.unpack_from(e + "I", data, off)
    off += 4
    return e, _align8(off) if count else off, tuple(names), count


def decode_odometry(
    data: bytes | memoryview,
) -> tuple[int, tuple[float, ...], tuple[float, ...]]:
    """``(stamp [ns], (x, y, z, qx, qy, qz, qw), (vx, vy, vz, wx, wy, wz))`` of serialized
    Odometry (any frame ids; little- or big-endian CDR).

    Raises:
        ValueError: Not plain CDR. struct.error: The bytes are too short.
    """
    strings, at = _LAST_ODOMETRY  # a stream repeats its frame ids: reuse the last layout
    if not (at and data[:4] == _HEAD and data[12:at] == strings):
        e, at, _, _ = odometry_layout(data)
        if e != "<":
            sec, nanosec = struct.unpack_from(">iI", data, 4)
            pose = struct.unpack_from(">7d", data, at)
            return sec * 1_000_000_000 + nanosec, pose, struct.unpack_from(">6d", data, at + 344)
        _LAST_ODOMETRY[:] = bytes(data[12:at]), at
    sec, nanosec = _TIME.unpack_from(data, 4)
    return (
        sec * 1_000_000_000 + nanosec,
        _POSE.unpack_from(data, at),
        _TWIST.unpack_from(data, at + 344),
    )


def decode_joint_state(
    data: bytes | memoryview,
) -> tuple[int, tuple[str, ...], tuple[float, ...]]:
    """``(stamp [ns], names, positions)`` of a serialized ``sensor_msgs/JointState`` (little- or
    big-endian CDR; velocity and effort are not read).

    Raises:
        ValueError: Not plain CDR, or a name is not UTF-8. struct.error: The bytes are too short.
    """
    e, at, names, count = joint_state_layout(data)
    sec, nanosec = struct.unpack_from(e + "iI", data, 4)
    return sec * 1_000_000_000 + nanosec, names, struct.unpack_from(f"{e}{count}d", data, at)


def decode_joint_state_rates(
    data: bytes | memoryview,
) -> tuple[int, tuple[str, ...], tuple[float, ...], tuple[float, ...]]:
    """``(stamp [ns], names, positions, velocities)`` of a serialized ``JointState`` (as
    :func:`decode_joint_state`, plus the ``velocity`` array).

    Raises:
        ValueError: Not plain CDR, or a name is not UTF-8. struct.error: The bytes are too short.
    """
    e, at, names, count = joint_state_layout(data)
    sec, nanosec = struct.unpack_from(e + "iI", data, 4)
    positions = struct.unpack_from(f"{e}{count}d", data, at)
    off = at + 8 * count
    off += (-off) % 4
    (n,) = struct.unpack_from(e + "I", data, off)
    off += 4
    velocities = struct.unpack_from(f"{e}{n}d", data, _align8(off) if n else off)
    return sec * 1_000_000_000 + nanosec, names, positions, velocities
