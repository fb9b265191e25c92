"""``auv-tuner replay``: a recorded bag through real controller nodes, open loop, into a new bag.

:func:`replay_graph` builds the graph: the controllers (the project's heading and depth nodes on a
parameter file, or the nodes of any graph description) and the replay node
(:mod:`auv_bag.ros.replay_node`) as its end node, which feeds them the bag's odometry and
references in lockstep and writes the new bag. :func:`replay` launches it
(:func:`auv_launch.launch`, composed or process mode) and prints the replayed-against-recorded
command figures (:mod:`auv_score.replay`) and the Eq. 12 score of the source run.
"""

from __future__ import annotations

import dataclasses
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from auv_contract.errors import AuvError
from auv_launch.description import GraphDescription, NodeSpec, load_description
from auv_launch.errors import GraphError
from auv_launch.launch import launch
from auv_score.bagdata import load_run
from auv_score.command import strict_json
from auv_score.errors import MetricsError, SignalError
from auv_score.replay import DEFAULT_THRESHOLD_DEG, compare_replay, format_comparison
from auv_score.summary import summarize
from tuner.spiral_graph import spiral_dive_graph

__all__ = ["REPLAY_NODE", "replay", "replay_graph"]

REPLAY_NODE = "replay"
"""Node name of the replay node in the graph."""
NOT_CONTROLLERS = frozenset({"auv_sim_node", "guidance_node", "auv_bag", "auv_view"})
"""Packages whose nodes a graph's controllers are not: the simulator, guidance, the recorder
and the live view stay out of a replay graph."""
FINS = {"both": ("rudder", "stern"), "rudder": ("rudder",), "stern": ("stern",)}
_AXES = {"rudder": "heading_controller", "stern": "depth_controller"}


def _controller(node: NodeSpec) -> bool:
    """Whether a graph's node may be a controller (a foreign command, or not one of ours that
    is not)."""
    return bool(node.cmd) or node.class_module.split(".")[0] not in NOT_CONTROLLERS


def replay_graph(
    bag: str | Path,
    output: str | Path,
    *,
    controller: str = "sifoflc",
    param_file: Path | None = None,
    graph: str | Path | None = None,
    nodes: Sequence[str] = (),
    fins: Sequence[str] = ("rudder", "stern"),
    overwrite: bool = False,
) -> tuple[GraphDescription, dict[str, Any]]:
    """The replay graph and its overrides.

    Without ``graph``: the default graph's heading and depth controllers (those of ``fins``) on
    ``param_file`` running ``controller``. With ``graph``: the nodes named in ``nodes``, or by
    default every node that is not its end node nor of :data:`NOT_CONTROLLERS`.

    Raises:
        GraphError: An unknown node name, or no controller node left.
    """
    overrides: dict[str, Any] = {}
    if graph is None:
        if param_file is None:
            raise GraphError("a parameter file is needed without a graph description")
        desc, _ = spiral_dive_graph(controller, param_file, 0.0)
        keep = [desc.node(_AXES[f]) for f in fins]
        overrides = {f"{n.name}.controller_type": controller for n in keep}
    else:
        desc = load_description(graph)
        if nodes:
            keep = [desc.node(n) for n in nodes]
        else:
            keep = [
                n
                for n in desc.nodes
                if not n.ends_graph
                and (n.cmd or n.class_module.split(".")[0] not in NOT_CONTROLLERS)
            ]
        if not keep:
            raise GraphError(f"{graph}: no controller node (name them with --node)")
    node = NodeSpec(
        name=REPLAY_NODE,
        cls="auv_bag.ros.replay_node:ReplayNode",
        module="auv_bag.ros.replay_node",
        parameters={
            "bag": str(Path(bag).resolve()), "output": str(Path(output).resolve()),
            "overwrite": overwrite, "min_subscribers": len(keep),
            "wait_rudder": "rudder" in fins, "wait_stern": "stern" in fins,
        },
        ends_graph=True,
    )  # fmt: skip
    members = tuple(dataclasses.replace(n, ends_graph=False, drains=False) for n in keep)
    out = GraphDescription(
        name=f"replay_{desc.name}",
        nodes=(*members, node),
        source=desc.source,
        text=f"open-loop replay of {bag}",
        local_only=desc.local_only,
    )
    return out, overrides


def _fitness_line(output: Path) -> str:
    try:
        summary = summarize(load_run(output))
    except (AuvError, SignalError, MetricsError) as err:
        return f"  source run: not scored ({err})"
    return (
        f"  source run: fitness (Eq. 12) {summary.fitness:.4g}, final depth error "
        f"{summary.final_depth_error_m:.3g} m, final yaw error {summary.final_yaw_error_deg:.3g} "
        f"deg (auv-score {output} for the table)"
    )


def replay(
    *,
    bag: str,
    controller: str = "sifoflc",
    params: str | None = None,
    paper: bool = False,
    graph: str | None = None,
    nodes: Sequence[str] = (),
    fins: str = "both",
    output: str | None = None,
    overwrite: bool = False,
    mode: str = "composed",
    timeout: float | None = None,
    domain_id: int | None = None,
    threshold_deg: float = DEFAULT_THRESHOLD_DEG,
    as_json: bool = False,
) -> int:
    """Replay ``bag`` through the controllers and write ``output`` (default: next to the bag,
    ``<stem>.replay_<controller or graph>.mcap``); print what they commanded against the
    recorded commands. Exit code: 0 replayed, the graph's code (3 fault, 4 node died, 5
    timeout) otherwise; bad input raises :class:`~auv_contract.errors.AuvError`."""
    from tuner.commands import default_param_file

    if not Path(bag).exists():
        raise GraphError(f"{bag}: no such bag file or directory")
    label = Path(graph).stem if graph else controller
    src = Path(bag)
    out = Path(output) if output else src.with_name(f"{src.stem}.replay_{label}.mcap")
    if out.exists() and not overwrite:
        raise GraphError(f"{out}: exists (--overwrite to replace it)")
    param_file = None
    if graph is None:
        param_file = Path(params) if params else default_param_file(controller, paper=paper)
    desc, overrides = replay_graph(
        src, out, controller=controller, param_file=param_file, graph=graph, nodes=nodes,
        fins=FINS[fins], overwrite=overwrite,
    )  # fmt: skip
    what = f"{controller} ({param_file})" if graph is None else f"the nodes of {graph}"
    if not as_json:
        names = ", ".join(n.name for n in desc.nodes if n.name != REPLAY_NODE)
        print(f"replaying {src} through {what}: {names}, {mode} mode -> {out}", file=sys.stderr)
    result = launch(desc, mode=mode, overrides=overrides, timeout=timeout, domain_id=domain_id)
    if not result.ok:
        print(f"error: {result.summary}", file=sys.stderr)
        for line in result.cause():
            print(f"  {line}", file=sys.stderr)
        if not out.is_file():
            return result.exit_code or 1
    comparison = compare_replay(out, threshold_deg=threshold_deg)
    if as_json:
        record = {
            "bag": str(src), "output": str(out), "controllers": what,
            "graph_status": result.status.value, "graph_message": result.summary,
            "wall_time_s": result.wall_time,
            "replay": comparison.as_dict() if comparison is not None else None,
        }  # fmt: skip
        print(strict_json(record, indent=2))
    else:
        print(f"{result.summary}")
        if comparison is not None:
            print("\n".join(format_comparison(comparison, str(out))))
        print(_fitness_line(out))
    return 0 if result.ok else result.exit_code or 1
