"""The Foxglove side of the live view: a WebSocket server and its channels (foxglove-sdk, no rclpy).

:class:`LiveView` takes the graph's samples (odometry, references, applied fins) as plain numbers,
turns them into Foxglove messages with :mod:`auv_view.scene` and logs them with the sim time of
their tick as log time (the server also advertises the ``time`` capability and broadcasts the sim
time, so Foxglove's clock follows the simulation). Each channel is sent at most at its configured
wall-clock rate and only while a client subscribes to it. Channels of the single vehicle (see
:data:`CHANNELS`):

============== =========================== ====================================================
topic          schema                      content
============== =========================== ====================================================
/tf            foxglove.FrameTransforms    odom->base_link, odom_ned->base_link_fsd, odom->odom_ned
/vehicle/model foxglove.SceneUpdate        hull (nose, body, tail cone) and the four fins at their
                                           applied angles, in base_link
/paths         foxglove.SceneUpdate        actual (blue) and desired (red) paths, in odom_ned
/tracking      JSON auv_view.Tracking      depth, depth_ref, depth_error [m]; yaw, yaw_ref,
                                           yaw_error [deg]
/fins          JSON auv_view.Fins          rudder and stern-plane angles [deg]
============== =========================== ====================================================

Several vehicles (``vehicles``, :class:`auv_contract.vehicles.VehicleNames`) share ``/tf``,
``/vehicle/model`` and ``/paths``: each vehicle's frame ids carry its frame prefix
(``remus1/base_link``, :func:`auv_view.scene.vehicle_transforms`) and its entity ids the same
prefix (``remus1/remus100``, ``remus1/actual_path``); its plots go to channels under its
namespace (``/remus1/tracking``, ``/remus1/fins``; :func:`channels`). Each vehicle's messages are
rate-limited on their own.
"""

from __future__ import annotations

import math
import socket
import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any
from urllib.parse import quote

import foxglove
from foxglove.channels import FrameTransformsChannel, SceneUpdateChannel
from foxglove.messages import (
    Color,
    CubePrimitive,
    CylinderPrimitive,
    FrameTransform,
    FrameTransforms,
    LinePrimitive,
    Point3,
    Pose,
    Quaternion,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    Timestamp,
    Vector3,
)
from foxglove.websocket import Capability

from auv_contract.interface import FRAME_BASE, FRAME_ODOM_NED, ns_to_stamp
from auv_contract.vehicles import SINGLE_VEHICLE, VehicleNames, check_distinct
from auv_view.config import ViewConfig
from auv_view.errors import ServerError
from auv_view.scene import (
    HullGeometry,
    PathTracker,
    ReferenceBuffer,
    Solid,
    Transform,
    Vec3,
    fin_solids,
    hull_solids,
    ned_yaw,
    tracking,
    vehicle_transforms,
)

TF, MODEL, PATHS, TRACKING, FINS = "/tf", "/vehicle/model", "/paths", "/tracking", "/fins"
SCHEMAS: dict[str, str] = {
    TF: "foxglove.FrameTransforms",
    MODEL: "foxglove.SceneUpdate",
    PATHS: "foxglove.SceneUpdate",
    TRACKING: "auv_view.Tracking",
    FINS: "auv_view.Fins",
}
"""The schema name of each kind of channel."""
PER_VEHICLE = (TRACKING, FINS)
"""The kinds of channel each vehicle has its own of (under its namespace)."""
MODEL_ID, ACTUAL_ID, DESIRED_ID = "remus100", "actual_path", "desired_path"
"""Scene entity ids of the single vehicle (a prefixed vehicle's carry its frame prefix)."""


def vehicle_topic(vehicle: VehicleNames, kind: str) -> str:
    """The channel of ``vehicle`` for one kind of channel: the plots under its namespace
    (``/remus1/tracking``), the scene channels shared (``/tf``)."""
    return vehicle.namespace + kind if kind in PER_VEHICLE else kind


def channels(vehicles: Sequence[VehicleNames] = (SINGLE_VEHICLE,)) -> dict[str, str]:
    """Every channel of a live view of ``vehicles`` and its schema name."""
    return {vehicle_topic(v, kind): schema for v in vehicles for kind, schema in SCHEMAS.items()}


CHANNELS: dict[str, str] = channels()
"""Every channel of the live view of the single vehicle and its schema name."""


def _number(description: str) -> dict[str, str]:
    return {"type": "number", "description": description}


TRACKING_SCHEMA = {
    "title": "auv_view.Tracking",
    "description": "Actual values, references and tracking errors of one odometry tick",
    "type": "object",
    "properties": {
        "t": _number("Sim time of the tick [s]"),
        "depth_m": _number("Depth (NED z) [m], positive down"),
        "depth_ref_m": _number("Depth reference [m], positive down"),
        "depth_error_m": _number("Depth error z_ref - z [m]"),
        "yaw_deg": _number("NED heading psi [deg], wrapped to [-180, 180)"),
        "yaw_ref_deg": _number("Yaw reference [deg], unwrapped (720 = two turns)"),
        "yaw_error_deg": _number("Yaw error wrap(psi_ref - psi) [deg]"),
    },
}
FINS_SCHEMA = {
    "title": "auv_view.Fins",
    "description": "Fin angles applied by the simulator during the tick (Prestero's signs)",
    "type": "object",
    "properties": {
        "t": _number("Sim time of the tick [s]"),
        "rudder_deg": _number("Rudder [deg], positive = trailing edge to port"),
        "stern_plane_deg": _number("Stern plane [deg], positive = trailing edge down"),
    },
}

HULL_COLOR = Color(r=0.95, g=0.8, b=0.1, a=1.0)  # REMUS yellow
FIN_COLOR = Color(r=0.15, g=0.15, b=0.15, a=1.0)
ACTUAL_COLOR = Color(r=0.1, g=0.4, b=1.0, a=1.0)
DESIRED_COLOR = Color(r=1.0, g=0.2, b=0.2, a=0.8)


def websocket_url(host: str, port: int) -> str:
    """``ws://host:port`` of a server (0.0.0.0 is reached as 127.0.0.1 on this machine)."""
    return f"ws://{'127.0.0.1' if host in ('0.0.0.0', '') else host}:{port}"


def app_url(host: str, port: int) -> str:
    """The Foxglove web-app link that opens the server as a data source (as the SDK builds it)."""
    url = quote(websocket_url(host, port), safe="")
    return f"https://app.foxglove.dev?ds=foxglove-websocket&ds.url={url}"


def check_port(host: str, port: int) -> None:
    """Raise :class:`ServerError` if ``host:port`` cannot be bound now (in use, not this machine's
    address): a launcher's check before it starts a graph whose view would die at start-up."""
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server binds
        try:
            sock.bind((host, port))
        except OSError as err:
            raise ServerError(
                f"cannot serve the live view on {host}:{port}: {err.strerror or err}"
            ) from err


class _Gate:
    """At most ``rate`` openings per second of ``clock`` (0: always open).

    The next opening is one period after the last one was due, not after it was used, so ticks
    arriving a little late do not lower the rate; after a pause longer than a period it restarts
    from the present (no burst to catch up).
    """

    def __init__(self, rate: float) -> None:
        self.period = 1.0 / rate if rate > 0 else 0.0
        self._next = -math.inf

    def due(self, now: float) -> bool:
        return now >= self._next

    def sent(self, now: float) -> None:
        late = now - self._next
        self._next = (now if late > self.period else self._next) + self.period


def _timestamp(t_ns: int) -> Timestamp:
    sec, nsec = ns_to_stamp(t_ns)
    return Timestamp(sec, nsec)


def _frame(tr: Transform, stamp: Timestamp) -> FrameTransform:
    x, y, z = tr.translation
    qx, qy, qz, qw = tr.rotation
    return FrameTransform(
        timestamp=stamp, parent_frame_id=tr.parent, child_frame_id=tr.child,
        translation=Vector3(x=x, y=y, z=z), rotation=Quaternion(x=qx, y=qy, z=qz, w=qw),
    )  # fmt: skip


def _pose(s: Solid) -> Pose:
    qx, qy, qz, qw = s.rotation
    return Pose(
        position=Vector3(x=s.position[0], y=s.position[1], z=s.position[2]),
        orientation=Quaternion(x=qx, y=qy, z=qz, w=qw),
    )


def _size(s: Solid) -> Vector3:
    return Vector3(x=s.size[0], y=s.size[1], z=s.size[2])


def _line(points: Iterable[Vec3], color: Color, thickness: float) -> LinePrimitive:
    return LinePrimitive(
        thickness=thickness, scale_invariant=True, color=color,
        points=[Point3(x=p[0], y=p[1], z=p[2]) for p in points],
    )  # fmt: skip


class _Shown:
    """One vehicle as the view shows it: its names, samples, path, rate gates and channels."""

    def __init__(self, names: VehicleNames, cfg: ViewConfig) -> None:
        self.names = names
        self.prefix = names.frame_prefix
        self.topics = {kind: vehicle_topic(names, kind) for kind in SCHEMAS}
        self.refs = ReferenceBuffer()
        self.fin_angles = (0.0, 0.0)
        self.last_t_ns = -1
        self.path = PathTracker(cfg.path_spacing, cfg.path_max_points)
        self.gates: dict[str, _Gate] = {}

    def reconfigure(self, cfg: ViewConfig) -> None:
        self.gates = {
            TF: _Gate(cfg.transform_rate),
            MODEL: _Gate(cfg.transform_rate),
            PATHS: _Gate(cfg.path_rate),
            TRACKING: _Gate(cfg.plot_rate),
            FINS: _Gate(cfg.plot_rate),
        }
        self.path.resize(cfg.path_spacing, cfg.path_max_points)


class LiveView:
    """A Foxglove WebSocket server showing the vehicles, their paths, errors and fins.

    Args:
        cfg: Server address, per-channel rates, path and hull settings.
        vehicles: The vehicles shown (default: the single vehicle, no namespace or prefix); the
            samples name theirs by :attr:`VehicleNames.name`.
        clock: Wall clock for the rate limits [s] (tests pass a fake one).

    Raises:
        ServerError: The server cannot bind ``cfg.host:cfg.port``.
        ConfigError: Two vehicles share a namespace or a frame prefix.
    """

    def __init__(
        self,
        cfg: ViewConfig,
        vehicles: Sequence[VehicleNames] = (SINGLE_VEHICLE,),
        *,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        check_distinct(vehicles)
        self._clock = clock
        self._vehicles = {v.name: _Shown(v, cfg) for v in vehicles}
        self._ctx = foxglove.Context()
        try:
            self._server = foxglove.start_server(
                name="remus-spiral-autopilot live view", host=cfg.host, port=cfg.port,
                context=self._ctx, capabilities=[Capability.Time],
            )  # fmt: skip
        except (RuntimeError, OverflowError, ValueError) as err:
            raise ServerError(
                f"cannot serve the live view on {cfg.host}:{cfg.port}: {err}"
            ) from err
        self.host = cfg.host
        self.port: int = self._server.port
        self._tf = FrameTransformsChannel(TF, context=self._ctx)
        self._model = SceneUpdateChannel(MODEL, context=self._ctx)
        self._paths = SceneUpdateChannel(PATHS, context=self._ctx)
        self._channels: dict[str, Any] = {TF: self._tf, MODEL: self._model, PATHS: self._paths}
        for v in self._vehicles.values():
            for kind, schema in ((TRACKING, TRACKING_SCHEMA), (FINS, FINS_SCHEMA)):
                topic = v.topics[kind]
                self._channels[topic] = foxglove.Channel(topic, schema=schema, context=self._ctx)
        self.channels = channels([v.names for v in self._vehicles.values()])
        """Every channel of this view and its schema name (:func:`channels`)."""
        self.sent: dict[str, int] = dict.fromkeys(self.channels, 0)
        """Messages logged per channel (while a client was subscribed)."""
        self.reconfigure(cfg)

    @property
    def url(self) -> str:
        """``ws://host:port`` to give Foxglove's *Foxglove WebSocket* connection."""
        return websocket_url(self.host, self.port)

    @property
    def app_url(self) -> str:
        """The Foxglove web-app link opening this server."""
        return app_url(self.host, self.port)

    def subscribed(self) -> set[str]:
        """The topics a client currently subscribes to."""
        return {topic for topic, channel in self._channels.items() if channel.has_sinks()}

    def reconfigure(self, cfg: ViewConfig) -> None:
        """Apply new rates, path and hull settings (host and port stay)."""
        for v in self._vehicles.values():
            v.reconfigure(cfg)
        self._hull = HullGeometry(
            length=cfg.hull_length, diameter=cfg.hull_diameter, nose_x=cfg.nose_x,
            fin_x=cfg.fin_x, fin_area=cfg.fin_area,
        )  # fmt: skip
        self._hull_solids = hull_solids(self._hull)

    # -- samples in ----------------------------------------------------------------------------
    def reference(self, t_ns: int, depth: float, yaw: float, *, vehicle: str = "") -> None:
        """The guidance references of ``vehicle`` for stamp ``t_ns`` [ns]: depth [m], NED yaw
        [rad]."""
        self._vehicles[vehicle].refs.add(t_ns, depth, yaw)

    def fins(self, t_ns: int, rudder: float, stern: float, *, vehicle: str = "") -> None:
        """The fin angles ``vehicle`` applies from stamp ``t_ns`` [ns] on [rad]."""
        v = self._vehicles[vehicle]
        v.fin_angles = (rudder, stern)
        now = self._clock()
        if self._open(v, FINS, now):
            msg = {
                "t": t_ns * 1e-9,
                "rudder_deg": math.degrees(rudder),
                "stern_plane_deg": math.degrees(stern),
            }
            self._channels[v.topics[FINS]].log(msg, log_time=t_ns)
            self._sent(v, FINS, now)

    def odometry(
        self,
        t_ns: int,
        position_ned: tuple[float, ...],
        q_ned_fsd: tuple[float, ...],
        *,
        vehicle: str = "",
    ) -> None:
        """One ``odom_ned`` tick of ``vehicle``: stamp [ns], NED position [m], FSD-in-NED
        quaternion (x, y, z, w)."""
        v = self._vehicles[vehicle]
        refs = v.refs.at(t_ns)
        v.path.add(t_ns * 1e-9, position_ned, refs)
        v.last_t_ns = t_ns
        now = self._clock()
        q = (q_ned_fsd[0], q_ned_fsd[1], q_ned_fsd[2], q_ned_fsd[3])
        if self._open(v, TF, now):
            self._log_transforms(t_ns, position_ned, q, v.prefix)
            self._sent(v, TF, now)
        if self._open(v, MODEL, now):
            self._model.log(self._model_update(t_ns, v), log_time=t_ns)
            self._sent(v, MODEL, now)
        if refs is not None and self._open(v, TRACKING, now):
            tr = tracking(t_ns * 1e-9, position_ned[2], ned_yaw(q), *refs)
            self._channels[v.topics[TRACKING]].log(
                {
                    "t": tr.t,
                    "depth_m": tr.depth,
                    "depth_ref_m": tr.depth_ref,
                    "depth_error_m": tr.depth_error,
                    "yaw_deg": math.degrees(tr.yaw),
                    "yaw_ref_deg": math.degrees(tr.yaw_ref),
                    "yaw_error_deg": math.degrees(tr.yaw_error),
                },
                log_time=t_ns,
            )
            self._sent(v, TRACKING, now)
        if self._open(v, PATHS, now):
            self._paths.log(self._paths_update(t_ns, v), log_time=t_ns)
            self._sent(v, PATHS, now)

    def close(self) -> None:
        """Send each vehicle's final paths (the whole run) and stop the server."""
        for v in self._vehicles.values():
            if v.last_t_ns >= 0 and self._paths.has_sinks():
                self._paths.log(self._paths_update(v.last_t_ns, v), log_time=v.last_t_ns)
                self.sent[PATHS] += 1
        self._server.stop()

    # -- messages out --------------------------------------------------------------------------
    def _open(self, v: _Shown, kind: str, now: float) -> bool:
        return v.gates[kind].due(now) and self._channels[v.topics[kind]].has_sinks()

    def _sent(self, v: _Shown, kind: str, now: float) -> None:
        v.gates[kind].sent(now)
        self.sent[v.topics[kind]] += 1

    def _log_transforms(self, t_ns: int, position_ned: Any, q: Any, prefix: str) -> None:
        stamp = _timestamp(t_ns)
        frames = [_frame(tr, stamp) for tr in vehicle_transforms(position_ned, q, prefix)]
        self._tf.log(FrameTransforms(transforms=frames), log_time=t_ns)
        self._server.broadcast_time(t_ns)

    def _model_update(self, t_ns: int, v: _Shown) -> SceneUpdate:
        solids = self._hull_solids + fin_solids(self._hull, *v.fin_angles)
        cylinders = [
            CylinderPrimitive(
                pose=_pose(s),
                size=_size(s),
                bottom_scale=s.bottom_scale,
                top_scale=s.top_scale,
                color=HULL_COLOR,
            )
            for s in solids
            if s.kind == "cylinder"
        ]
        spheres = [
            SpherePrimitive(pose=_pose(s), size=_size(s), color=HULL_COLOR)
            for s in solids
            if s.kind == "sphere"
        ]
        cubes = [
            CubePrimitive(pose=_pose(s), size=_size(s), color=FIN_COLOR)
            for s in solids
            if s.kind == "cube"
        ]
        entity = SceneEntity(
            timestamp=_timestamp(t_ns), frame_id=v.prefix + FRAME_BASE, id=v.prefix + MODEL_ID,
            frame_locked=True, cylinders=cylinders, spheres=spheres, cubes=cubes,
        )  # fmt: skip
        return SceneUpdate(entities=[entity])

    def _paths_update(self, t_ns: int, v: _Shown) -> SceneUpdate:
        stamp = _timestamp(t_ns)
        return SceneUpdate(
            entities=[
                SceneEntity(
                    timestamp=stamp,
                    frame_id=v.prefix + FRAME_ODOM_NED,
                    id=v.prefix + name,
                    lines=[_line(points, color, 2.0)],
                )
                for name, points, color in (
                    (ACTUAL_ID, v.path.actual, ACTUAL_COLOR),
                    (DESIRED_ID, v.path.desired, DESIRED_COLOR),
                )
            ]
        )
