"""Process groups (``auv_launch.groups``): nodes sharing a process in process mode.

A grouped graph must record the same bag as the composed graph (the lockstep makes the run
independent of where the nodes live), report every node's exit, and stop cleanly.
"""

from __future__ import annotations

import threading
from pathlib import Path

import pytest
from test_bus import _bag

from auv_launch import GraphError, GraphStatus, launch, load_description
from auv_launch.groups import (
    TUNER_GROUPING,
    TUNER_OVERRIDES,
    group_payload,
    load_payload,
    parse_group_option,
    process_units,
    spec_from_json,
    spec_to_json,
    with_groups,
)

pytestmark = pytest.mark.graph

ROOT = Path(__file__).resolve().parents[2]
GRAPH = ROOT / "auv_launch" / "graphs" / "spiral_dive.yaml"
FOREIGN = ROOT / "examples" / "foreign_stack.yaml"
END = 6.0


def test_units_keep_the_start_order_and_specs_survive_json():
    desc = with_groups(load_description(GRAPH), TUNER_GROUPING)
    units = process_units(desc)
    assert [(name, [m.name for m in members]) for name, members in units] == [
        ("simulation", ["auv_sim", "recorder"]),
        ("control", ["guidance", "heading_controller", "depth_controller"]),
    ]
    for spec in desc.nodes:
        assert spec_from_json(spec_to_json(spec)) == spec
    payload_desc, members = load_payload(group_payload(desc, units[1][1]))
    assert payload_desc.nodes == desc.nodes
    assert members == ("guidance", "heading_controller", "depth_controller")


def test_bad_groups_are_refused_with_the_reason():
    desc = load_description(GRAPH)
    with pytest.raises(GraphError, match="no node 'nobody'"):
        with_groups(desc, {"nobody": "g"})
    with pytest.raises(GraphError, match="has the name of a node"):
        with_groups(desc, {"guidance": "recorder"})
    with pytest.raises(GraphError, match="external 'cmd'"):
        with_groups(load_description(FOREIGN), {"heading_controller": "g"})
    with pytest.raises(GraphError, match="expected NAME=node1,node2"):
        parse_group_option("simulation")
    with pytest.raises(GraphError, match="not a group payload"):
        load_payload("{}")


def test_a_grouped_graph_records_the_composed_graphs_bag(ros_domain, tmp_path: Path):
    composed = launch(
        GRAPH, mode="composed", run_dir=tmp_path / "composed",
        overrides={"auv_sim.end_time": END}, timeout=120,
    )  # fmt: skip
    assert composed.status is GraphStatus.FINISHED, composed.message
    grouped = launch(
        GRAPH, mode="process", groups=TUNER_GROUPING, run_dir=tmp_path / "grouped",
        overrides={"auv_sim.end_time": END, **TUNER_OVERRIDES}, timeout=120,
    )  # fmt: skip
    assert grouped.status is GraphStatus.FINISHED, grouped.message
    assert {n.name: n.exit_code for n in grouped.nodes} == dict.fromkeys(TUNER_GROUPING, 0)
    assert {p.name for p in (tmp_path / "grouped").glob("*.log")} >= {
        "simulation.log", "control.log",
    }  # fmt: skip
    a, b = _bag(tmp_path / "composed"), _bag(tmp_path / "grouped")
    assert a.keys() == b.keys()
    for topic in a:
        if topic not in ("/sim/status", "/diagnostics"):  # the status: on a wall-clock timer
            assert a[topic] == b[topic], topic


def test_a_stop_ends_every_group_and_finishes_the_bag(ros_domain, tmp_path: Path):
    stop = threading.Event()
    threading.Timer(3.0, stop.set).start()
    result = launch(
        GRAPH, mode="process", groups=TUNER_GROUPING, run_dir=tmp_path, stop=stop,
        overrides={"auv_sim.end_time": 3000.0, **TUNER_OVERRIDES}, timeout=60,
    )  # fmt: skip
    assert result.status is GraphStatus.INTERRUPTED, result.message
    assert all(n.exit_code == 0 for n in result.nodes), result.nodes
    ticks = len(_bag(tmp_path)["/odom"])  # a finished, readable bag
    assert ticks > 10
