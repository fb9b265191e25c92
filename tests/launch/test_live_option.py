"""``--live``: the launcher adds the live view of the simulator's vehicles to any graph."""

from __future__ import annotations

from pathlib import Path

import pytest

from auv_launch import load_description
from auv_launch.launch import build_parser
from auv_launch.live import DEFAULT_PORT, LIVE_VIEW, VIEW_CLASS, with_live_view

GRAPHS = Path(__file__).resolve().parents[2] / "auv_launch" / "graphs"


def test_the_single_vehicle_graph_gets_the_view_of_its_one_vehicle(tmp_path: Path):
    desc = load_description(GRAPHS / "spiral_dive.yaml")
    layout = tmp_path / "layout.json"
    live = with_live_view(desc, port=9000, host="0.0.0.0", layout=layout)
    view = live.node(LIVE_VIEW)
    assert (view.cls, view.module) == (VIEW_CLASS, "auv_view")
    assert dict(view.parameters) == {
        "port": 9000, "host": "0.0.0.0", "layout_file": str(layout),
    }  # fmt: skip
    waited = desc.end_node.parameters.get("min_subscribers", 1)
    assert live.end_node.parameters["min_subscribers"] == waited + 1
    assert [n.name for n in live.nodes] == [*(n.name for n in desc.nodes), LIVE_VIEW]


def test_the_two_vehicle_graph_hands_its_vehicles_and_their_naming_to_the_view():
    desc = load_description(GRAPHS / "two_spirals.yaml").with_overrides(
        {"auv_sim.remus2.frame_prefix": "b_", "auv_sim.remus2.namespace": "/fleet/b"}
    )
    live = with_live_view(desc)
    assert dict(live.node(LIVE_VIEW).parameters) == {
        "port": DEFAULT_PORT,
        "vehicles": ("remus1", "remus2"),
        "remus2.namespace": "/fleet/b",
        "remus2.frame_prefix": "b_",
    }
    assert live.end_node.parameters["min_subscribers"] == 12  # 10 + one odom_ned per vehicle


def test_live_takes_an_optional_port():
    parse = build_parser().parse_args
    assert parse(["g.yaml"]).live is None
    assert parse(["g.yaml", "--live"]).live == DEFAULT_PORT
    assert parse(["g.yaml", "--live", "9001"]).live == 9001
    with pytest.raises(SystemExit):
        parse(["g.yaml", "--live", "70000"])
