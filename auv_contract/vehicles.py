"""Several vehicles in one world: how each vehicle's topics and frames are named (pure).

A node that serves several vehicles (the simulator hosts them, the live view shows them) lists
them in its ``vehicles`` parameter (:data:`VEHICLES_PARAM`) and reads each one's naming from the
parameters ``<vehicle>.namespace`` and ``<vehicle>.frame_prefix`` (:class:`VehicleNaming`). With
the defaults, vehicle ``remus1`` lives in namespace ``/remus1`` (its contract topics are
``/remus1/odom_ned``, ``/remus1/fins/state``, ...) and puts ``remus1/`` before its frame ids
(``remus1/odom``, ``remus1/base_link``, ...; :data:`auv_contract.interface.FRAME_ODOM` etc.). An
empty ``vehicles`` list means one unnamed vehicle in the node's own namespace
(:data:`SINGLE_VEHICLE`: relative topic names, frame ids without a prefix).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from auv_contract.errors import ConfigError
from auv_contract.paramspec import check_ranges, param

VEHICLES_PARAM = "vehicles"
"""The parameter listing the vehicles of a node that serves several."""
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")


@dataclass(frozen=True, kw_only=True)
class VehicleNaming:
    """The naming parameters of one listed vehicle (``<vehicle>.<field>``)."""

    namespace: str = param(
        "", "Namespace of the vehicle's topics; empty = /<vehicle>", read_only=True
    )
    frame_prefix: str = param(
        "", "Put before the vehicle's frame ids; empty = '<vehicle>/'", read_only=True
    )

    def __post_init__(self) -> None:
        check_ranges(self)


def in_namespace(namespace: str, name: str) -> str:
    """A relative contract topic ``name`` under ``namespace`` (``""``: ``name`` unchanged)."""
    return f"{namespace}/{name}" if namespace else name


@dataclass(frozen=True)
class VehicleNames:
    """One vehicle's resolved names."""

    name: str
    """Vehicle name (``""``: the single vehicle of the node's namespace)."""
    namespace: str
    """Absolute namespace of its topics (``"/remus1"``; ``""``: the node's own)."""
    frame_prefix: str
    """Put before its frame ids (``"remus1/"``; ``""``: none)."""

    def topic(self, name: str) -> str:
        """A relative contract topic name under the vehicle's namespace."""
        return in_namespace(self.namespace, name)

    def frame(self, frame_id: str) -> str:
        """A contract frame id with the vehicle's prefix (``remus1/base_link``)."""
        return self.frame_prefix + frame_id


SINGLE_VEHICLE = VehicleNames("", "", "")
"""The one vehicle of an empty ``vehicles`` list: the node's namespace, no frame prefix."""


def check_vehicle_names(names: Sequence[str]) -> tuple[str, ...]:
    """The ``vehicles`` parameter as names: letters, digits and ``_``, unique.

    Raises:
        ConfigError: a malformed or repeated name.
    """
    out = tuple(names)
    for name in out:
        if not isinstance(name, str) or not _NAME.match(name):
            raise ConfigError(
                f"{VEHICLES_PARAM}: {name!r} is not a vehicle name (a letter, then letters, "
                "digits and '_')"
            )
    dup = sorted({n for n in out if out.count(n) > 1})
    if dup:
        raise ConfigError(f"{VEHICLES_PARAM}: repeated name(s) {', '.join(dup)}")
    return out


def vehicle_names(name: str, naming: VehicleNaming) -> VehicleNames:
    """Vehicle ``name``'s names, the empty settings of ``naming`` filled from its name.

    Raises:
        ConfigError: a namespace that is only ``/``.
    """
    namespace = naming.namespace or f"/{name}"
    if not namespace.startswith("/"):
        namespace = f"/{namespace}"
    namespace = namespace.rstrip("/")
    if not namespace:
        raise ConfigError(f"{name}.namespace: a hosted vehicle needs a namespace other than '/'")
    return VehicleNames(name, namespace, naming.frame_prefix or f"{name}/")


def check_distinct(vehicles: Sequence[Any]) -> None:
    """Two vehicles of one world never share a namespace or a frame prefix.

    Args:
        vehicles: Records with ``namespace`` and ``frame_prefix`` attributes.

    Raises:
        ConfigError: naming the shared namespace(s) or prefix(es).
    """
    for what in ("namespace", "frame_prefix"):
        values = [getattr(v, what) for v in vehicles]
        dup = sorted({x for x in values if values.count(x) > 1})
        if dup:
            raise ConfigError(f"vehicles share a {what}: {', '.join(dup)}")
