"""Fast CDR encoding and decoding of ``nav_msgs/Odometry`` (the per-tick hot path, no rclpy).

rclpy's generic conversion costs about 50 us to build and serialize an Odometry and 50 us to
deserialize one; the lockstep graph moves one Odometry per tick to four subscribers, so this module
packs and unpacks the fixed layout directly (XCDR1, little endian, as rmw_fastrtps writes it).
Tests check it against ``rclpy.serialization`` both ways.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

_HEAD = b"\x00\x01\x00\x00"  # CDR little endian encapsulation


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
        self._cov = diagonal_covariance(variance)
        self._pose = struct.Struct("<7d36d")
        self._twist = struct.Struct("<6d36d")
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
                self._pose.pack(*pos, *quat, *self._cov),
                self._twist.pack(*twist, *self._cov),
            )
        )


def decode_odometry(data: bytes) -> tuple[int, tuple[float, ...], tuple[float, ...]]:
    """``(stamp [ns], (x, y, z, qx, qy, qz, qw), (vx, vy, vz, wx, wy, wz))`` of serialized
    Odometry (any frame ids; little- or big-endian CDR)."""
    little = data[1] == 1
    e = "<" if little else ">"
    body = memoryview(data)[4:]
    sec, nanosec = struct.unpack_from(e + "iI", body, 0)
    off = 8
    for _ in range(2):  # frame_id, child_frame_id
        off += (-off) % 4
        (n,) = struct.unpack_from(e + "I", body, off)
        off += 4 + n
    off += (-off) % 8
    pose = struct.unpack_from(e + "7d", body, off)
    off += 8 * (7 + 36)
    twist = struct.unpack_from(e + "6d", body, off)
    return sec * 1_000_000_000 + nanosec, pose, twist
