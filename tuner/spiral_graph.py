"""The default spiral-dive graph with a chosen controller and parameter file, optionally with the
live view for Foxglove (pure)."""

from __future__ import annotations

import importlib.resources
from pathlib import Path
from typing import Any

from auv_launch.description import GraphDescription, NodeSpec, load_description
from auv_sim_node.vehicle import load_vehicle

GRAPH = importlib.resources.files("auv_launch") / "graphs" / "spiral_dive.yaml"
LIVE_VIEW = "live_view"
"""Node name of the live view in the graph."""
"""The default graph description (simulator, guidance, two controllers, recorder)."""


def spiral_dive_graph(
    controller: str, param_file: Path, end_time: float, *, over_graph_files: bool = False
) -> tuple[GraphDescription, dict[str, Any]]:
    """The default graph with both controllers on ``param_file`` running ``controller``, and the
    overrides that end the mission at ``end_time`` [s].

    ``over_graph_files``: load ``param_file`` after the graph's own controller files (the working
    cascade sets) instead of alone: a tuner results file holds only the tuned fields, and the
    tuning took every other field from those files.
    """
    desc = load_description(Path(str(GRAPH)))
    for node in ("heading_controller", "depth_controller"):
        files = [*desc.node(node).param_files, param_file] if over_graph_files else [param_file]
        desc = desc.with_param_files(node, files)
    overrides = {
        "auv_sim.end_time": float(end_time),
        "heading_controller.controller_type": controller,
        "depth_controller.controller_type": controller,
    }
    return desc, overrides


def with_live_view(
    desc: GraphDescription, overrides: dict[str, Any], *, port: int, host: str | None = None
) -> tuple[GraphDescription, dict[str, Any]]:
    """The graph with the live-view node (:mod:`auv_view`) serving Foxglove on ``host:port``
    (``host`` default: the view's own, 127.0.0.1).

    The view draws the packaged vehicle's hull and fins, and the simulator waits for its odometry
    subscription too (``min_subscribers`` + 1), so it sees the run from tick 0.
    """
    from auv_view.config import ViewConfig  # auv_view loads foxglove-sdk: only when asked for

    host = ViewConfig().host if host is None else host
    v = load_vehicle()
    view = NodeSpec(
        name=LIVE_VIEW,
        cls="auv_view.ros.node:ViewNode",
        module="auv_view",
        parameters={
            "host": host, "port": int(port), "hull_length": v.L, "hull_diameter": v.d,
            "fin_x": v.x_fin, "fin_area": v.fin_area,
        },
    )  # fmt: skip
    sim = desc.end_node
    waited = overrides.get(f"{sim.name}.min_subscribers", sim.parameters.get("min_subscribers", 1))
    return desc.with_node(view), {**overrides, f"{sim.name}.min_subscribers": int(waited) + 1}
