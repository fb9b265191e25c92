"""The default spiral-dive graph with a chosen controller and parameter file (pure)."""

from __future__ import annotations

import importlib.resources
from pathlib import Path
from typing import Any

from auv_launch.description import GraphDescription, load_description

GRAPH = importlib.resources.files("auv_launch") / "graphs" / "spiral_dive.yaml"
"""The default graph description (simulator, guidance, two controllers, recorder)."""


def spiral_dive_graph(
    controller: str, param_file: Path, end_time: float
) -> tuple[GraphDescription, dict[str, Any]]:
    """The default graph with both controllers on ``param_file`` running ``controller``, and the
    overrides that end the mission at ``end_time`` [s]."""
    desc = load_description(Path(str(GRAPH)))
    for node in ("heading_controller", "depth_controller"):
        desc = desc.with_param_files(node, [param_file])
    overrides = {
        "auv_sim.end_time": float(end_time),
        "heading_controller.controller_type": controller,
        "depth_controller.controller_type": controller,
    }
    return desc, overrides
