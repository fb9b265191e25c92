"""The Foxglove layout plots fields the live view sends, and shows its scene topics."""

from __future__ import annotations

import json

from auv_view.layout import live_layout
from auv_view.live import CHANNELS, FINS_SCHEMA, TRACKING_SCHEMA


def _panels(node):
    if node.get("type") == "panel":
        yield node
    for item in node.get("items", []):
        yield from _panels(item["content"])


def test_layout_references_only_what_the_view_sends():
    layout = json.loads(live_layout().to_json())
    assert layout["version"] == 1
    panels = list(_panels(layout["content"]))
    assert [p["panelType"] for p in panels] == ["ThreeDee", "Plot", "Plot", "Plot"]
    three_d = panels[0]["config"]
    assert (three_d["followTf"], three_d["fixedFrame"]) == ("base_link", "odom")
    assert set(three_d["topics"]) <= set(CHANNELS)
    fields = {
        "/tracking": set(TRACKING_SCHEMA["properties"]),
        "/fins": set(FINS_SCHEMA["properties"]),
    }
    plotted = [s["value"] for p in panels[1:] for s in p["config"]["paths"]]
    assert plotted == [
        "/tracking.depth_error_m", "/tracking.yaw_error_deg", "/fins.rudder_deg",
        "/fins.stern_plane_deg",
    ]  # fmt: skip
    for value in plotted:
        topic, field = value.split(".", 1)
        assert field in fields[topic]
