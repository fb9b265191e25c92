"""Frame conversions between the model's NED/FSD state and REP-103/105 ENU/FLU (pure math).

The vehicle state is ``(x, y, z, phi, theta, psi, u, v, w, p, q, r)``: NED position [m], ZYX Euler
angles of the FSD body frame in NED [rad], body linear [m/s] and angular [rad/s] velocities in FSD.

ENU/FLU is obtained by two fixed rotations: the world swap NED -> ENU (x_e = y_n, y_e = x_n,
z_e = -z_n) and the body flip FSD -> FLU (rotation of pi about the forward axis: y and z negate).
Quaternions are ``(x, y, z, w)`` as in ``geometry_msgs/Quaternion``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Quat = tuple[float, float, float, float]

_S = math.sqrt(0.5)
# Orientation of NED in ENU: x_ned = north = y_enu, z_ned = down = -z_enu (rotation of pi about the
# axis (1, 1, 0)/sqrt(2)).
Q_ENU_NED: Quat = (_S, _S, 0.0, 0.0)
# Orientation of FLU in FSD: rotation of pi about x.
Q_FSD_FLU: Quat = (1.0, 0.0, 0.0, 0.0)


def quat_from_euler(phi: float, theta: float, psi: float) -> Quat:
    """Quaternion ``(x, y, z, w)`` of the ZYX Euler angles roll, pitch, yaw [rad]."""
    cr, sr = math.cos(0.5 * phi), math.sin(0.5 * phi)
    cp, sp = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cy, sy = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def euler_from_quat(q: Quat) -> tuple[float, float, float]:
    """ZYX Euler angles roll, pitch, yaw [rad] of a unit quaternion ``(x, y, z, w)``."""
    x, y, z, w = q
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = max(-1.0, min(1.0, 2.0 * (w * y - z * x)))
    theta = math.asin(s)
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return phi, theta, psi


def quat_mul(a: Quat, b: Quat) -> Quat:
    """Hamilton product ``a * b`` of quaternions ``(x, y, z, w)``."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def ned_to_enu_position(x: float, y: float, z: float) -> tuple[float, float, float]:
    """NED position [m] as ENU position [m] (same origin)."""
    return y, x, -z


def fsd_to_flu(a: float, b: float, c: float) -> tuple[float, float, float]:
    """A body vector in forward-starboard-down as forward-left-up (linear or angular)."""
    return a, -b, -c


def ned_to_enu_orientation(q_ned_fsd: Quat) -> Quat:
    """Orientation of FLU in ENU from the orientation of FSD in NED."""
    return quat_mul(quat_mul(Q_ENU_NED, q_ned_fsd), Q_FSD_FLU)


def state_to_enu(
    state: Sequence[float], q_ned_fsd: Quat | None = None
) -> tuple[tuple[float, ...], Quat, tuple[float, ...]]:
    """ENU position, FLU-in-ENU quaternion and FLU twist (vx, vy, vz, wx, wy, wz) of a state
    (``q_ned_fsd``: its NED quaternion if already computed)."""
    x, y, z, phi, theta, psi, u, v, w, p, q, r = state
    pos = ned_to_enu_position(x, y, z)
    quat = ned_to_enu_orientation(q_ned_fsd or quat_from_euler(phi, theta, psi))
    twist = (*fsd_to_flu(u, v, w), *fsd_to_flu(p, q, r))
    return pos, quat, twist
