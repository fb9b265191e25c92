"""Process grouping: which nodes of a graph share a process in process mode.

One process per node is what a real stack looks like and stays the default. A node with
``group: <name>`` (in the description, or :func:`with_groups` / ``--group NAME=a,b``) shares its
process with the other nodes of that group: they are composed there, as in composed mode, on one
in-process bus (:mod:`auv_contract.ros.bus`), and only the topics that cross processes go through
DDS. A group process is ``python -m auv_launch.ros.group <json>`` (:func:`group_argv`); its exit
code follows the node processes' (0 finished or stopped, 3 the simulator's fault, else the code of
the member that failed).

:data:`TUNER_GROUPING` is the grouping the tuner uses in process mode: the simulator with the
recorder (every recorded message of the simulator goes to the bag without DDS, and the recorder's
acknowledgement costs no cross-process hop) and the three controllers' nodes with guidance (the
references go to the controllers on the bus): one DDS round trip per tick. A process reads
each topic from another process once (:meth:`auv_contract.ros.bus.LocalBus.bridge`), so the
simulator's ``min_subscribers`` (matched odometry readers) is 3 with it: the recorder's two
(on the bus) and the control process's one (:data:`TUNER_OVERRIDES`).
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType
from typing import Any

from auv_launch.description import GraphDescription, NodeSpec
from auv_launch.errors import GraphError

TUNER_GROUPING: Mapping[str, str] = MappingProxyType(
    {
        "auv_sim": "simulation",
        "recorder": "simulation",
        "guidance": "control",
        "heading_controller": "control",
        "depth_controller": "control",
    }
)
"""Node -> group of the spiral-dive graph that the tuner uses in process mode (see above)."""
TUNER_OVERRIDES: Mapping[str, int] = MappingProxyType({"auv_sim.min_subscribers": 3})
"""The parameter overrides that go with :data:`TUNER_GROUPING`."""


def with_groups(desc: GraphDescription, groups: Mapping[str, str]) -> GraphDescription:
    """A copy with ``groups`` (node -> group name) set on those nodes (others unchanged).

    Raises:
        GraphError: unknown node, a ``cmd`` node, or a group named like a node.
    """
    for name, group in groups.items():
        if desc.node(name).cmd:
            raise GraphError(f"node '{name}' runs an external 'cmd': it cannot join a group")
        if not group.isidentifier():
            raise GraphError(f"group name {group!r}: letters, digits and '_'")
    nodes = tuple(
        dataclasses.replace(n, group=groups[n.name]) if n.name in groups else n for n in desc.nodes
    )
    out = dataclasses.replace(desc, nodes=nodes)
    process_units(out)  # validates the names
    return out


def parse_group_option(text: str) -> dict[str, str]:
    """``NAME=node1,node2`` (the ``--group`` option) as ``{node: NAME}``."""
    name, sep, members = text.partition("=")
    if not sep or not name or not members:
        raise GraphError(f"--group {text!r}: expected NAME=node1,node2")
    return {m.strip(): name.strip() for m in members.split(",") if m.strip()}


def process_units(desc: GraphDescription) -> list[tuple[str, tuple[NodeSpec, ...]]]:
    """``(process name, its nodes)`` in start order: a group starts where its first node is.

    Raises:
        GraphError: a group named like a node of the graph.
    """
    names = {n.name for n in desc.nodes}
    units: dict[str, list[NodeSpec]] = {}
    for spec in desc.nodes:
        key = spec.group or spec.name
        if spec.group is not None and spec.group in names:
            raise GraphError(f"group '{spec.group}' has the name of a node; name it otherwise")
        units.setdefault(key, []).append(spec)
    return [(key, tuple(members)) for key, members in units.items()]


def is_group(members: tuple[NodeSpec, ...]) -> bool:
    """Whether a process unit is a group (runs the group runner, not the node's own entry)."""
    return members[0].group is not None


def unit_spec(name: str, members: tuple[NodeSpec, ...]) -> NodeSpec:
    """A stand-in spec for a group's process: its name, and the end/required/drains flags of its
    members (any of them)."""
    return NodeSpec(
        name=name,
        cls=members[0].cls,
        ends_graph=any(m.ends_graph for m in members),
        required=any(m.required for m in members),
        drains=any(m.drains for m in members),
        group=name,
    )


def spec_to_json(spec: NodeSpec) -> dict[str, Any]:
    """A node spec as JSON-able data (:func:`spec_from_json` reverses it)."""
    data = {f.name: getattr(spec, f.name) for f in dataclasses.fields(spec)}
    data["cmd"], data["args"] = list(spec.cmd), list(spec.args)
    data["script"] = str(spec.script) if spec.script is not None else None
    data["param_files"] = [str(p) for p in spec.param_files]
    data["parameters"] = {k: list(v) if isinstance(v, tuple) else v
                          for k, v in spec.parameters.items()}  # fmt: skip
    data["remap"] = dict(spec.remap)
    return data


def spec_from_json(data: Mapping[str, Any]) -> NodeSpec:
    """The node spec of :func:`spec_to_json` data."""
    return NodeSpec(
        name=data["name"],
        cls=data["cls"],
        cmd=tuple(data["cmd"]),
        module=data["module"],
        script=Path(data["script"]) if data["script"] is not None else None,
        args=tuple(data["args"]),
        param_files=tuple(Path(p) for p in data["param_files"]),
        parameters=MappingProxyType(
            {k: tuple(v) if isinstance(v, list) else v for k, v in data["parameters"].items()}
        ),
        remap=MappingProxyType(dict(data["remap"])),
        namespace=data.get("namespace", ""),
        ends_graph=data["ends_graph"],
        required=data["required"],
        drains=data["drains"],
        group=data["group"],
    )


def group_payload(desc: GraphDescription, members: tuple[NodeSpec, ...]) -> str:
    """The group runner's one argument: the whole graph (so that the end node is known) and the
    names of the nodes to build in this process."""
    return json.dumps(
        {
            "graph": desc.name,
            "local_only": desc.local_only,
            "nodes": [spec_to_json(n) for n in desc.nodes],
            "members": [m.name for m in members],
        }
    )


def group_argv(python: str, desc: GraphDescription, members: tuple[NodeSpec, ...]) -> list[str]:
    """The argv of a group's process."""
    return [python, "-m", "auv_launch.ros.group", group_payload(desc, members)]


def load_payload(text: str) -> tuple[GraphDescription, tuple[str, ...]]:
    """The graph and member names of a :func:`group_payload` text.

    Raises:
        GraphError: not a payload.
    """
    try:
        data = json.loads(text)
        nodes = tuple(spec_from_json(d) for d in data["nodes"])
        desc = GraphDescription(name=data["graph"], nodes=nodes, local_only=data["local_only"])
        members = tuple(data["members"])
    except (ValueError, KeyError, TypeError) as err:
        raise GraphError(f"not a group payload: {err}") from err
    unknown = [m for m in members if m not in {n.name for n in nodes}]
    if unknown or not members:
        raise GraphError(f"group payload: members {unknown or 'none'} not in the graph")
    return desc, members
