"""``auv-tuner run --live``: the spiral-dive graph with the live-view node added (pure)."""

from __future__ import annotations

import dataclasses

import pytest

from auv_launch import GraphError
from auv_sim_node.vehicle import load_vehicle
from tuner.cli import _parser
from tuner.commands import default_param_file
from tuner.spiral_graph import LIVE_VIEW, spiral_dive_graph, with_live_view


def _graph():
    return spiral_dive_graph("sifoflc", default_param_file("sifoflc", paper=False), 60.0)


def test_live_view_is_added_and_waited_for():
    desc, overrides = _graph()
    live, live_overrides = with_live_view(desc, overrides, port=9001)
    assert [n.name for n in live.nodes] == [*(n.name for n in desc.nodes), LIVE_VIEW]
    view = live.node(LIVE_VIEW)
    assert view.cls == "auv_view.ros.node:ViewNode" and view.module == "auv_view"
    assert view.required and not view.ends_graph
    v = load_vehicle()
    assert dict(view.parameters) == {
        "host": "127.0.0.1", "port": 9001, "hull_length": v.L, "hull_diameter": v.d,
        "fin_x": v.x_fin, "fin_area": v.fin_area,
    }  # fmt: skip
    waited = desc.node("auv_sim").parameters["min_subscribers"]
    assert live_overrides == {**overrides, "auv_sim.min_subscribers": waited + 1}
    assert "-p" in view.ros_args() and "port:=9001" in view.ros_args()


def test_with_node_keeps_the_graph_valid():
    desc, _ = _graph()
    with pytest.raises(GraphError, match="duplicate node name"):
        desc.with_node(desc.node("guidance"))
    second_end = dataclasses.replace(desc.node("guidance"), name="other", ends_graph=True)
    with pytest.raises(GraphError, match="exactly one node must have 'ends_graph: true'"):
        desc.with_node(second_end)


@pytest.mark.parametrize(
    ("argv", "port"), [([], None), (["--live"], 8765), (["--live", "9000"], 9000)]
)
def test_live_option(argv, port):
    assert _parser().parse_args(["run", *argv]).live == port


@pytest.mark.parametrize("bad", ["0", "70000", "http"])
def test_live_option_refuses_a_bad_port(bad, capsys):
    with pytest.raises(SystemExit):
        _parser().parse_args(["run", "--live", bad])
    assert "is not a TCP port (1-65535)" in capsys.readouterr().err
