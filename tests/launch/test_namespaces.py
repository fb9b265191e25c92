"""Namespaces: a graph node's entry, auv-score's --namespace, a recorded vehicle's topics."""

from __future__ import annotations

from pathlib import Path

import pytest

from auv_bag.recorder_config import contract_topic_of, select_topics
from auv_contract.errors import ConfigError
from auv_contract.interface import CLOCK, FIN_STATE, ODOM_NED
from auv_launch import GraphError, load_description
from auv_launch.description import parse_description
from auv_launch.groups import spec_from_json, spec_to_json
from auv_score.cli import namespaced

GRAPH = Path(__file__).resolve().parents[2] / "auv_launch" / "graphs" / "two_spirals.yaml"


def _entry(**extra):
    return {"nodes": {"n": {"class": "a.b:C", "ends_graph": True, **extra}}}


def test_a_namespace_pushes_the_node_into_it_in_both_modes():
    (spec,) = parse_description(_entry(namespace="/remus1/")).nodes
    assert spec.namespace == "/remus1"
    assert spec.ros_args()[:5] == ["--ros-args", "-r", "__node:=n", "-r", "__ns:=/remus1"]
    assert spec_from_json(spec_to_json(spec)) == spec  # a process group passes it on
    (plain,) = parse_description(_entry()).nodes
    assert "__ns:=" not in " ".join(plain.ros_args())


@pytest.mark.parametrize("bad", ["remus1", "/1x", "/a b", 3])
def test_a_namespace_must_be_absolute_and_well_formed(bad):
    with pytest.raises(GraphError, match="namespace"):
        parse_description(_entry(namespace=bad))


def test_the_shipped_pair_has_one_simulator_and_a_stack_per_namespace():
    desc = load_description(GRAPH)
    spaces = sorted(n.namespace for n in desc.nodes if n.namespace)
    assert spaces == ["/remus1"] * 3 + ["/remus2"] * 3
    assert [n.name for n in desc.nodes if "SimNode" in n.cls] == ["auv_sim"]
    assert desc.end_node.parameters["vehicles"] == ("remus1", "remus2")


def test_score_namespace_prefixes_default_topics():
    assert namespaced("", "/odom_ned") == "/odom_ned"
    assert namespaced("/remus2", "/odom_ned") == "/remus2/odom_ned"
    assert namespaced("fleet/remus2/", "/fins/state") == "/fleet/remus2/fins/state"
    with pytest.raises(ConfigError, match="namespace"):
        namespaced("/re mus", "/odom_ned")


def test_a_vehicles_topic_records_as_its_contract_topic():
    assert contract_topic_of("/remus2/odom_ned") is ODOM_NED
    assert contract_topic_of("/a/b/fins/state") is FIN_STATE
    assert contract_topic_of("/remus2/clock") is None and contract_topic_of("odom") is None
    (topic,), foreign = select_topics(["/remus2/odom_ned", "/remus2/sonar"])
    assert (topic.name, topic.msg_type) == ("/remus2/odom_ned", ODOM_NED.msg_type)
    assert [f.name for f in foreign] == ["/remus2/sonar"] and CLOCK.name == "/clock"
