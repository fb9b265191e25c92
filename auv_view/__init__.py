"""Live view for Foxglove: the vehicles, their paths, tracking errors and fins over the Foxglove
WebSocket protocol (pure cores: :mod:`.scene` geometry, :mod:`.live` server and channels; the
node: ``.ros.node``, ``auv-view`` / ``python -m auv_view``)."""

from auv_view.config import ViewConfig
from auv_view.errors import ServerError, ViewError
from auv_view.live import CHANNELS, LiveView, app_url, channels, check_port, websocket_url
from auv_view.scene import HullGeometry, PathTracker, Transform, tracking, vehicle_transforms

__all__ = [
    "CHANNELS",
    "HullGeometry",
    "LiveView",
    "PathTracker",
    "ServerError",
    "Transform",
    "ViewConfig",
    "ViewError",
    "app_url",
    "channels",
    "check_port",
    "tracking",
    "vehicle_transforms",
    "websocket_url",
]
