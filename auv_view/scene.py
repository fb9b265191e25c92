"""What the live view shows, as plain numbers: frames, hull and fins, paths, tracking errors.

Pure math on the samples the graph publishes (no rclpy, no Foxglove types; :mod:`auv_view.live`
turns these records into Foxglove messages).

* Frames: the pose of ``base_link`` (FLU) in ``odom`` (ENU, REP-105), of ``base_link_fsd`` in
  ``odom_ned`` (the model's own NED/FSD state, REP-156 draft), and the fixed ``odom -> odom_ned``
  rotation, so that the tree ``odom -> {base_link, odom_ned -> base_link_fsd}`` puts both body
  frames at the same place whichever display frame is chosen. A vehicle with a frame prefix
  (``remus1/``) has the same tree in its prefixed frames (``remus1/odom -> remus1/base_link``, the
  names the simulator's ``/tf`` gives them) hung from the shared world frame ``odom`` by an
  identity (the simulator puts every vehicle's odometry in one world with one origin), so one
  display frame shows every vehicle.
* Hull: a cylinder of the vehicle's length and diameter along the body x axis, ending in a nose
  sphere and a tail cone, and the four fins at the fin post, turned by the applied fin angles.
* Desired path: the path the vehicle would trace if it held the yaw and depth references exactly
  at its own measured horizontal speed (as in :mod:`auv_score.plots`, the paper's Fig. 13):
  each tick's horizontal advance ``hypot(dx, dy)`` is laid out along the yaw reference, and the
  depth is the depth reference.
* Tracking errors: ``e_z = z_ref - z`` [m] and ``e_psi = wrap(psi_ref - psi)`` [rad], the signs of
  the run summary.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

from auv_contract.frames import (
    Q_ENU_NED,
    Q_FSD_FLU,
    Quat,
    euler_from_quat,
    ned_to_enu_orientation,
    ned_to_enu_position,
    quat_from_euler,
    quat_mul,
)
from auv_contract.interface import FRAME_BASE, FRAME_BASE_FSD, FRAME_ODOM, FRAME_ODOM_NED

Vec3 = tuple[float, float, float]
IDENTITY: Quat = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class Transform:
    """Pose of ``child`` in ``parent``: a point p in ``child`` is ``R(rotation) p + translation``
    in ``parent`` (the convention of ``tf2`` and ``foxglove.FrameTransform``)."""

    parent: str
    child: str
    translation: Vec3
    rotation: Quat


ODOM_TO_ODOM_NED = Transform(FRAME_ODOM, FRAME_ODOM_NED, (0.0, 0.0, 0.0), Q_ENU_NED)
"""The fixed rotation of the NED world frame in the ENU one (same origin)."""


def vehicle_transforms(
    position_ned: Sequence[float], q_ned_fsd: Quat, prefix: str = ""
) -> tuple[Transform, ...]:
    """``odom -> base_link`` (ENU/FLU), ``odom_ned -> base_link_fsd`` (NED/FSD) and the fixed
    ``odom -> odom_ned``, from one ``odom_ned`` odometry pose [m, quaternion (x, y, z, w)].

    With a frame ``prefix`` (``"remus1/"``) every frame id carries it, and a fourth transform,
    the identity ``odom -> remus1/odom``, joins the vehicle's tree to the shared world frame.
    """
    x, y, z = position_ned[0], position_ned[1], position_ned[2]
    odom, odom_ned = prefix + FRAME_ODOM, prefix + FRAME_ODOM_NED
    enu = Transform(
        odom, prefix + FRAME_BASE, ned_to_enu_position(x, y, z), ned_to_enu_orientation(q_ned_fsd)
    )
    ned = Transform(odom_ned, prefix + FRAME_BASE_FSD, (x, y, z), tuple(q_ned_fsd))  # type: ignore[arg-type]
    if not prefix:
        return enu, ned, ODOM_TO_ODOM_NED
    fixed = Transform(odom, odom_ned, ODOM_TO_ODOM_NED.translation, ODOM_TO_ODOM_NED.rotation)
    return enu, ned, fixed, Transform(FRAME_ODOM, odom, (0.0, 0.0, 0.0), IDENTITY)


def rotate(q: Quat, v: Sequence[float]) -> Vec3:
    """The vector ``v`` rotated by the unit quaternion ``q`` (x, y, z, w)."""
    qv = quat_mul(quat_mul(q, (v[0], v[1], v[2], 0.0)), (-q[0], -q[1], -q[2], q[3]))
    return qv[0], qv[1], qv[2]


def compose(a: Transform, b: Transform) -> Transform:
    """``a.parent -> b.child`` from ``a`` and ``b`` with ``b.parent == a.child``."""
    if b.parent != a.child:
        raise ValueError(f"cannot compose {a.parent}->{a.child} with {b.parent}->{b.child}")
    t = rotate(a.rotation, b.translation)
    return Transform(
        a.parent,
        b.child,
        (a.translation[0] + t[0], a.translation[1] + t[1], a.translation[2] + t[2]),
        quat_mul(a.rotation, b.rotation),
    )


BASE_FSD_TO_BASE = Transform(FRAME_BASE_FSD, FRAME_BASE, (0.0, 0.0, 0.0), Q_FSD_FLU)
"""``base_link`` in ``base_link_fsd``: the same origin, y and z flipped (pi about x)."""


# -- hull and fins -----------------------------------------------------------------------------
@dataclass(frozen=True)
class Solid:
    """One primitive of the vehicle model in ``base_link`` (FLU) [m].

    ``kind`` is ``cylinder`` (axis along the solid's own z; ``bottom_scale``/``top_scale`` scale
    the -z/+z ends: both 1 is a cylinder, one less a truncated cone), ``sphere`` or ``cube``;
    ``size`` is the extent along the solid's own axes, ``position``/``rotation`` its centre and
    orientation in ``base_link``.
    """

    name: str
    kind: str
    position: Vec3
    rotation: Quat
    size: Vec3
    bottom_scale: float = 1.0
    top_scale: float = 1.0


@dataclass(frozen=True, kw_only=True)
class HullGeometry:
    """The drawn vehicle [m, m^2]: a body origin at the centre of buoyancy, x forward."""

    length: float
    diameter: float
    nose_x: float
    fin_x: float
    fin_area: float

    @property
    def nose_length(self) -> float:
        """Length of the nose half-ellipsoid (one diameter)."""
        return min(self.diameter, 0.25 * self.length)

    @property
    def tail_length(self) -> float:
        """Length of the tail cone (a quarter of the hull)."""
        return 0.25 * self.length


_ALONG_X = quat_from_euler(0.0, math.pi / 2, 0.0)  # a solid's +z axis onto the body +x axis
TAIL_END_SCALE = 0.25
"""Diameter of the tail cone's aft end as a fraction of the hull diameter."""


def hull_solids(g: HullGeometry) -> list[Solid]:
    """Nose, cylindrical body and tail cone, laid out from ``nose_x`` aft over ``length``."""
    r, nose, tail = 0.5 * g.diameter, g.nose_length, g.tail_length
    body = g.length - 0.5 * nose - tail  # the nose ellipsoid overlaps the body by half its length
    x_body_front = g.nose_x - 0.5 * nose
    x_tail_front = x_body_front - body
    return [
        Solid("nose", "sphere", (g.nose_x - 0.5 * nose, 0.0, 0.0), IDENTITY, (nose, 2 * r, 2 * r)),
        Solid(
            "body",
            "cylinder",
            (x_body_front - 0.5 * body, 0.0, 0.0),
            _ALONG_X,
            (2 * r, 2 * r, body),
        ),
        Solid(  # the cone's bottom (-z) end points aft
            "tail",
            "cylinder",
            (x_tail_front - 0.5 * tail, 0.0, 0.0),
            _ALONG_X,
            (2 * r, 2 * r, tail),
            bottom_scale=TAIL_END_SCALE,
        ),
    ]


def fin_solids(g: HullGeometry, rudder: float, stern: float) -> list[Solid]:
    """The four fins as thin plates hinged at the fin post, turned by the fin angles [rad].

    Prestero's signs: a positive rudder moves the trailing edge to port (+y in FLU), a positive
    stern plane moves it down (-z in FLU), so in ``base_link`` the rudder turns by ``-rudder``
    about z and the stern planes by ``-stern`` about y.
    """
    side = math.sqrt(g.fin_area)  # chord = span
    thick = 0.05 * side
    r = 0.5 * g.diameter
    out = []
    for name, angle, axis, span_dir in (
        ("rudder_top", rudder, "z", (0.0, 0.0, 1.0)),
        ("rudder_bottom", rudder, "z", (0.0, 0.0, -1.0)),
        ("stern_port", stern, "y", (0.0, 1.0, 0.0)),
        ("stern_starboard", stern, "y", (0.0, -1.0, 0.0)),
    ):
        q = quat_from_euler(0.0, 0.0, -angle) if axis == "z" else quat_from_euler(0.0, -angle, 0.0)
        centre_local = (-0.5 * side, 0.0, 0.0)  # the plate extends aft of its post
        c = rotate(q, centre_local)
        reach = r + 0.5 * side
        pos = (
            g.fin_x + c[0],
            c[1] + span_dir[1] * reach,
            c[2] + span_dir[2] * reach,
        )
        size = (side, thick, side) if axis == "z" else (side, side, thick)
        out.append(Solid(name, "cube", pos, q, size))
    return out


# -- references, errors, paths -----------------------------------------------------------------
def wrap_angle(a: float) -> float:
    """``a`` wrapped to [-pi, pi) [rad]."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class Tracking:
    """One tick's actual values, references and errors [s, m, rad]."""

    t: float
    depth: float
    depth_ref: float
    depth_error: float
    yaw: float
    yaw_ref: float
    yaw_error: float


def tracking(t: float, depth: float, yaw: float, depth_ref: float, yaw_ref: float) -> Tracking:
    """Errors ``z_ref - z`` and ``wrap(psi_ref - psi)``; ``yaw`` is the NED heading [rad]."""
    return Tracking(t, depth, depth_ref, depth_ref - depth, yaw, yaw_ref, wrap_angle(yaw_ref - yaw))


class ReferenceBuffer:
    """The latest references by stamp: guidance sends tick k+1's ahead of tick k's odometry."""

    def __init__(self, keep: int = 8) -> None:
        self._items: deque[tuple[int, float, float]] = deque(maxlen=keep)

    def add(self, t_ns: int, depth: float, yaw: float) -> None:
        """Store the references for stamp ``t_ns`` [ns] (depth [m], NED yaw [rad])."""
        if self._items and t_ns <= self._items[-1][0]:
            self._items = deque(
                sorted([*(i for i in self._items if i[0] != t_ns), (t_ns, depth, yaw)]),
                maxlen=self._items.maxlen,
            )
        else:
            self._items.append((t_ns, depth, yaw))

    def at(self, t_ns: int) -> tuple[float, float] | None:
        """(depth, yaw) with the largest stamp <= ``t_ns``, or ``None`` if there is none."""
        for stamp, depth, yaw in reversed(self._items):
            if stamp <= t_ns:
                return depth, yaw
        return None


class PathTracker:
    """The actual and desired paths in ``odom_ned`` [m], one point per ``spacing`` of sim time.

    Args:
        spacing: Sim time between stored points [s] (0: every sample).
        max_points: Points kept per path; older ones are dropped.
    """

    def __init__(self, spacing: float, max_points: int) -> None:
        self.spacing = spacing
        self.actual: deque[Vec3] = deque(maxlen=max_points)
        self.desired: deque[Vec3] = deque(maxlen=max_points)
        self._last: Vec3 | None = None
        self._desired_xy = (0.0, 0.0)
        self._desired: Vec3 = (0.0, 0.0, 0.0)
        self._t_point = -math.inf

    def add(self, t: float, position: Sequence[float], refs: tuple[float, float] | None) -> bool:
        """Advance with one odometry sample (t [s], NED position [m], (depth_ref, yaw_ref) or
        ``None``); ``True`` if a point was stored."""
        p = (float(position[0]), float(position[1]), float(position[2]))
        if self._last is None:
            self._desired_xy = (p[0], p[1])
            self._desired = p
        elif refs is not None:
            step = math.hypot(p[0] - self._last[0], p[1] - self._last[1])
            x, y = self._desired_xy
            self._desired_xy = (x + step * math.cos(refs[1]), y + step * math.sin(refs[1]))
        if refs is not None:
            self._desired = (*self._desired_xy, refs[0])
        self._last = p
        if t - self._t_point < self.spacing:
            return False
        self._t_point = t
        self.actual.append(p)
        self.desired.append(self._desired)
        return True

    def resize(self, spacing: float, max_points: int) -> None:
        """New spacing and capacity (the newest points are kept)."""
        self.spacing = spacing
        self.actual = deque(self.actual, maxlen=max_points)
        self.desired = deque(self.desired, maxlen=max_points)


def ned_yaw(q_ned_fsd: Quat) -> float:
    """NED heading psi [rad] of an ``odom_ned`` orientation."""
    return euler_from_quat(q_ned_fsd)[2]
