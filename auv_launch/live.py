"""The live view for Foxglove in any graph (``python -m auv_launch GRAPH --live [PORT]``; pure).

:func:`with_live_view` adds the view node (:mod:`auv_view`, started by its class name: the
launcher never imports it) and shows the end node's vehicles: the simulator's ``vehicles`` list
and each one's ``<vehicle>.namespace`` and ``<vehicle>.frame_prefix`` (inline parameters and
overrides; :mod:`auv_contract.vehicles` names them) become the view's own, so the view subscribes
to each vehicle's topics and draws it in the frames the simulator's ``/tf`` gives it. The
simulator waits for the view's odometry subscriptions too (``min_subscribers`` + one per
vehicle), so the view sees tick 0.
"""

from __future__ import annotations

from pathlib import Path
from types import MappingProxyType

from auv_contract.paramspec import fields_of
from auv_contract.vehicles import VEHICLES_PARAM, VehicleNaming
from auv_launch.description import GraphDescription, NodeSpec
from auv_launch.params import ParamValue

LIVE_VIEW = "live_view"
"""Node name of the live view in the graph."""
VIEW_CLASS = "auv_view.ros.node:ViewNode"
DEFAULT_PORT = 8765
"""The view's TCP port when ``--live`` names none."""


def view_vehicles(sim: NodeSpec) -> dict[str, ParamValue]:
    """The view parameters that show the vehicles of ``sim`` (none for a single vehicle)."""
    names = vehicle_list(sim)
    if not names:
        return {}
    keys = [f"{n}.{info.name}" for n in names for info in fields_of(VehicleNaming)]
    return {VEHICLES_PARAM: names, **{k: sim.parameters[k] for k in keys if k in sim.parameters}}


def vehicle_list(sim: NodeSpec) -> tuple[str, ...]:
    """The simulator's ``vehicles`` parameter (empty: the single vehicle)."""
    value = sim.parameters.get(VEHICLES_PARAM) or ()
    return tuple(str(n) for n in value) if isinstance(value, tuple | list) else ()


def with_live_view(
    desc: GraphDescription,
    *,
    port: int = DEFAULT_PORT,
    host: str | None = None,
    layout: Path | None = None,
) -> GraphDescription:
    """``desc`` (overrides applied) with the live view of its end node's vehicles.

    Args:
        desc: The graph; its end node is the simulator.
        port: The view's TCP port (0: any free one).
        host: The address it binds; ``None``: the view's default (127.0.0.1).
        layout: Where the view writes its Foxglove layout; ``None``: nowhere.
    """
    sim = desc.end_node
    shown = view_vehicles(sim)
    params: dict[str, ParamValue] = {"port": int(port), **shown}
    if host is not None:
        params["host"] = host
    if layout is not None:
        params["layout_file"] = str(layout)
    view = NodeSpec(
        name=LIVE_VIEW, cls=VIEW_CLASS, module="auv_view", parameters=MappingProxyType(params)
    )
    waited = sim.parameters.get("min_subscribers", 1)
    more = len(vehicle_list(sim)) or 1
    waiting = {f"{sim.name}.min_subscribers": int(waited) + more}  # type: ignore[arg-type]
    return desc.with_overrides(waiting).with_node(view)
